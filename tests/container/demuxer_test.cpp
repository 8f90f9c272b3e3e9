// Demuxer: the same events whatever the chunking, segments as soon as their
// last byte arrives, and recovery from damage.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "ult_test_util.h"

namespace ultron {
namespace {

using test::demux_events;
using test::make_file;
using test::TestFile;

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

// Streams worth splitting: clean, damaged, torn, garbage-laden, chained.
std::vector<std::pair<std::string, std::vector<uint8_t>>> streams() {
  const TestFile f = make_file();
  std::vector<std::pair<std::string, std::vector<uint8_t>>> out;
  out.emplace_back("clean", f.bytes);
  std::vector<uint8_t> b = f.bytes;
  b[f.index[1].offset + 30] ^= 0x04;
  out.emplace_back("flipped payload", b);
  b = f.bytes;
  b[f.index[2].offset + 1] ^= 0x02;
  out.emplace_back("flipped length", b);
  b = f.bytes;
  b.resize(f.index[3].offset + 20);
  out.emplace_back("torn", b);
  out.emplace_back("garbage between chunks", test::with_garbage(f.bytes, f.index[1].offset, 123));
  b = f.bytes;
  b.insert(b.end(), f.bytes.begin(), f.bytes.end());
  out.emplace_back("chained", b);
  b = f.bytes;
  b.push_back('x');
  out.emplace_back("trailing", b);
  b = test::slice(f.bytes, 0, f.index[2].offset + 30);  // a crashed writer's file, then a new stream
  b.insert(b.end(), f.bytes.begin(), f.bytes.end());
  out.emplace_back("torn then chained", b);
  b = test::slice(f.bytes, 0, f.index[2].offset);  // crashed between chunks, then a new stream
  b.insert(b.end(), f.bytes.begin(), f.bytes.end());
  out.emplace_back("unclosed then chained", b);
  return out;
}

TEST(Demuxer, SameEventsWhateverTheChunking) {
  std::mt19937 rng(1234);
  for (const auto& [name, bytes] : streams()) {
    const auto whole = demux_events(bytes, {});
    EXPECT_EQ(demux_events(bytes, {1}), whole) << name;
    EXPECT_EQ(demux_events(bytes, {2, 3, 5, 7, 11}), whole) << name;
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<size_t> pieces(13);
      for (size_t& p : pieces) p = 1 + rng() % 97;
      ASSERT_EQ(demux_events(bytes, pieces), whole) << name << " trial " << trial;
    }
  }
}

// A stream without its footer followed by another (a writer that crashed
// between chunks, then restarted): said as an error where the new stream
// begins, the frames of both streams given (QA: decoded with exit 0).
TEST(Demuxer, AStreamWithoutFooterBeforeAnotherIsReported) {
  const TestFile f = make_file();
  std::vector<uint8_t> b = test::slice(f.bytes, 0, f.index[2].offset);
  b.insert(b.end(), f.bytes.begin(), f.bytes.end());
  const auto events = demux_events(b, {7});
  const std::string at = std::to_string(f.index[2].offset);
  std::vector<std::string> errors;
  size_t segments = 0, headers = 0;
  for (const std::string& e : events) {
    if (e.find(" error ") != std::string::npos) errors.push_back(e);
    else segments += e.find(" segment ") != std::string::npos;
    headers += e.find(" header ") != std::string::npos;
  }
  ASSERT_EQ(errors.size(), 1u) << join(events);
  EXPECT_EQ(errors[0], "@" + at + " error the stream from byte 0 has no footer: it was not closed (its writer crashed "
                       "or stopped, or it was cut between chunks) before another stream begins at byte " + at +
                       "; the frames of its complete segments were decoded");
  EXPECT_EQ(segments, 2 + 4u);
  EXPECT_EQ(headers, 2u);
  EXPECT_EQ(events.back(), "status ok ");
  // Closed streams chained, and a torn one whose chunk is reported already: no such error.
  for (const auto& [name, bytes] : streams()) {
    if (name != "chained" && name != "torn then chained") continue;
    for (const std::string& e : demux_events(bytes, {}))
      EXPECT_EQ(e.find("has no footer"), std::string::npos) << name << ": " << e;
  }
}

TEST(Demuxer, CleanStreamGivesEverythingInOrder) {
  const TestFile f = make_file();
  const auto events = demux_events(f.bytes, {1});
  ASSERT_EQ(events.size(), 1 + 2 + 4 + 2 + 1u) << join(events);
  EXPECT_EQ(events[0], "@8 header TEST");
  EXPECT_EQ(events[1], R"(@59 metadata {"source":"test","licence":"CC0"})");
  EXPECT_EQ(events[2], "@108 metadata {}");
  for (size_t i = 0; i < 4; ++i)
    EXPECT_EQ(events[3 + i].rfind("@" + std::to_string(f.index[i].offset) + " segment " + std::to_string(i), 0), 0u)
        << events[3 + i];
  EXPECT_EQ(events[7], "@" + std::to_string(f.data_end) + " index of 4");
  EXPECT_EQ(events[8], "@" + std::to_string(f.bytes.size() - 32) + " end");
  EXPECT_EQ(events[9], "status ok ");
}

TEST(Demuxer, EachSegmentArrivesWithItsLastByte) {
  const TestFile f = make_file();
  Demuxer d;
  size_t next = 0;
  for (size_t i = 0; i < f.bytes.size(); ++i) {
    ASSERT_TRUE(d.feed(&f.bytes[i], 1).ok());
    while (auto e = d.next()) {
      if (e->kind != Demuxer::Event::Kind::kSegment) continue;
      ASSERT_LT(next, f.index.size());
      EXPECT_EQ(i + 1, f.index[next].offset + f.index[next].size) << "segment " << next;
      EXPECT_EQ(e->segment.info, f.segments[next].info);
      EXPECT_EQ(e->segment.payload, f.segments[next].payload);
      ++next;
    }
  }
  EXPECT_EQ(next, 4u);
  EXPECT_EQ(d.bytes_fed(), f.bytes.size());
  EXPECT_TRUE(d.finish().ok());
}

TEST(Demuxer, ACorruptSegmentIsReportedAndSkipped) {
  const TestFile f = make_file();
  std::vector<uint8_t> b = f.bytes;
  b[f.index[2].offset + 50] ^= 0x80;
  const auto events = demux_events(b, {3});
  const std::string at = std::to_string(f.index[2].offset);
  const std::string end = std::to_string(f.index[2].offset + f.index[2].size - 1);
  EXPECT_EQ(events[5],
            "@" + at + " error segment 2 at byte " + at + ": checksum mismatch; bytes " + at + "-" + end + " skipped")
      << join(events);
  size_t segments = 0;
  for (const std::string& e : events)
    segments += e.find(" segment ") != std::string::npos && e.find("error") == std::string::npos;
  EXPECT_EQ(segments, 3u);
  EXPECT_EQ(events.back(), "status ok ");  // the index still lists segment 2, which is right
}

// QA: bytes that overlap (segments 0-1, then 1 again and on, as a careless
// splice makes) gave segment 1's frames twice, numbered backwards. A segment
// numbered no higher than the one before it is reported and skipped, by the
// demuxer and by a reader's walk alike.
TEST(Demuxer, ARepeatedSegmentIsReportedAndSkipped) {
  const TestFile f = make_file();
  std::vector<uint8_t> b = test::slice(f.bytes, 0, f.index[2].offset);
  const std::vector<uint8_t> rest = test::slice(f.bytes, f.index[1].offset, f.bytes.size() - f.index[1].offset);
  b.insert(b.end(), rest.begin(), rest.end());
  const auto events = demux_events(b, {5});
  std::vector<std::string> segments;
  bool reported = false;
  for (const std::string& e : events) {
    if (e.find(" segment ") != std::string::npos && e.find("error") == std::string::npos) segments.push_back(e);
    reported |= e.find("segment 1 follows segment 1: a repeat (segment skipped)") != std::string::npos;
  }
  EXPECT_EQ(segments.size(), 4u) << join(events);
  EXPECT_TRUE(reported) << join(events);
  auto reader = UltReader::open_bytes(b);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  ASSERT_EQ((*reader)->segments().size(), 4u);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ((*reader)->segments()[i].number, i);
  bool walk_reported = false;
  for (const ChunkProblem& p : (*reader)->problems()) walk_reported |= p.message.find("a repeat") != std::string::npos;
  EXPECT_TRUE(walk_reported);
  // A repeat is not a bad range: a gap after it is still said (review).
  std::vector<uint8_t> gap = test::slice(f.bytes, 0, f.index[2].offset);
  const std::vector<uint8_t> again = test::slice(f.bytes, f.index[1].offset, f.index[1].size);
  const std::vector<uint8_t> last = test::slice(f.bytes, f.index[3].offset, f.data_end - f.index[3].offset);
  gap.insert(gap.end(), again.begin(), again.end());
  gap.insert(gap.end(), last.begin(), last.end());
  auto gapped = UltReader::open_bytes(gap);
  ASSERT_TRUE(gapped.ok()) << gapped.status().message();
  std::string said;
  for (const ChunkProblem& p : (*gapped)->problems()) said += p.message + "\n";
  EXPECT_NE(said.find("a repeat (segment skipped)"), std::string::npos) << said;
  EXPECT_NE(said.find("segment 3 follows segment 1"), std::string::npos) << said;
}

// A client that fetched the prefix and then segments 2.. by range requests:
// the damaged segment is named at its offset in the file, the events keep
// counting the bytes fed.
TEST(Demuxer, MessagesNameTheSourcesOffsetsAfterAGap) {
  const TestFile f = make_file();
  std::vector<uint8_t> b = f.bytes;
  b[f.index[2].offset + 50] ^= 0x80;
  const uint64_t prefix = f.index[0].offset, from = f.index[2].offset, to = f.data_end;
  Demuxer d;
  ASSERT_TRUE(d.feed(b.data(), prefix).ok());
  d.set_source_offset(prefix);  // no gap yet: changes nothing
  d.set_source_offset(from);
  ASSERT_TRUE(d.feed(b.data() + from, to - from).ok());
  ASSERT_TRUE(d.finish().ok());
  std::vector<std::string> errors;
  std::vector<uint64_t> segments;
  while (auto e = d.next()) {
    if (e->kind == Demuxer::Event::Kind::kError) errors.push_back(e->error.message());
    if (e->kind == Demuxer::Event::Kind::kSegment) segments.push_back(e->offset);
  }
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0], "segment 2 at byte " + std::to_string(from) + ": checksum mismatch; bytes " +
                           std::to_string(from) + "-" + std::to_string(f.index[3].offset - 1) + " skipped");
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_EQ(segments[0], prefix + (f.index[3].offset - from));
}

// QA: the prefix, then segments 2.. to the end of the file, index and footer
// included (a player seeking by ranges): the footer was said to point
// elsewhere, as the check used the bytes fed, not the file's offsets. It
// agrees now, and the index need only agree on the segments fed.
TEST(Demuxer, AFooterFetchedAfterAGapIsTheFilesOwn) {
  const TestFile f = make_file();
  const uint64_t prefix = f.index[0].offset, from = f.index[2].offset;
  for (const bool damaged_index : {false, true}) {
    std::vector<uint8_t> b = f.bytes;
    if (damaged_index) {  // the index's entry for segment 3 says another frame count, checksum resealed
      const uint64_t index_chunk = f.data_end;
      test::put_u32(b, index_chunk + 8 + 8 + 3 * 44 + 32, 99);  // chunk header, count, entries 0-2, frame_count
      test::reseal_chunk(b, index_chunk);
    }
    Demuxer d;
    ASSERT_TRUE(d.feed(b.data(), prefix).ok());
    d.set_source_offset(from);
    ASSERT_TRUE(d.feed(b.data() + from, b.size() - from).ok());
    ASSERT_TRUE(d.finish().ok());
    std::vector<std::string> errors;
    size_t segments = 0, footers = 0;
    while (auto e = d.next()) {
      if (e->kind == Demuxer::Event::Kind::kError) errors.push_back(e->error.message());
      segments += e->kind == Demuxer::Event::Kind::kSegment;
      footers += e->kind == Demuxer::Event::Kind::kEnd;
    }
    EXPECT_EQ(segments, 2u);
    EXPECT_EQ(footers, 1u);
    if (!damaged_index) {
      EXPECT_TRUE(errors.empty()) << errors.front();
    } else {
      ASSERT_EQ(errors.size(), 1u);
      EXPECT_NE(errors[0].find("index disagrees with the chunks"), std::string::npos) << errors[0];
    }
  }
}

TEST(Demuxer, ResynchronisesAfterGarbage) {
  const TestFile f = make_file();
  const uint64_t at = f.index[3].offset;
  const auto events = demux_events(test::with_garbage(f.bytes, at, 500), {});
  bool reported = false;
  size_t segments = 0;
  for (const std::string& e : events) {
    if (e.find("error chunk at byte " + std::to_string(at) + ": bad chunk header") != std::string::npos &&
        e.find("bytes " + std::to_string(at) + "-" + std::to_string(at + 499) + " skipped") != std::string::npos)
      reported = true;
    segments += e.find(" segment ") != std::string::npos && e.find("error") == std::string::npos;
  }
  EXPECT_TRUE(reported) << join(events);
  EXPECT_EQ(segments, 4u) << join(events);
}

// A writer that crashed and restarted onto the same pipe: the torn segment is
// reported, and the new stream starts at its signature.
TEST(Demuxer, AStreamAfterATornOneStartsAtItsSignature) {
  const TestFile f = make_file();
  const uint64_t torn = f.index[2].offset;
  std::vector<uint8_t> b = test::slice(f.bytes, 0, torn + 30);
  b.insert(b.end(), f.bytes.begin(), f.bytes.end());
  const auto events = demux_events(b, {64});
  const std::string second_header = "@" + std::to_string(torn + 30 + 8) + " header TEST";
  size_t headers = 0, segments = 0;
  bool reported = false;
  for (const std::string& e : events) {
    headers += e.find(" header ") != std::string::npos;
    segments += e.find(" segment ") != std::string::npos && e.find(" error ") == std::string::npos;
    reported =
        reported || e.rfind("@" + std::to_string(torn) + " error segment 2 at byte " + std::to_string(torn), 0) == 0;
  }
  EXPECT_EQ(headers, 2u) << join(events);
  EXPECT_EQ(segments, 2u + 4u) << join(events);
  EXPECT_TRUE(reported) << join(events);
  EXPECT_NE(std::find(events.begin(), events.end(), second_header), events.end()) << join(events);
  EXPECT_EQ(events.back(), "status ok ");
}

TEST(Demuxer, GarbageInsteadOfAStreamIsAnError) {
  const std::string text = "GET / HTTP/1.1\r\n\r\n";
  Demuxer d;
  Status s = d.feed(reinterpret_cast<const uint8_t*>(text.data()), text.size());
  EXPECT_EQ(s.code(), ErrorCode::kCorrupt);
  EXPECT_EQ(s.message(), "not a .ult stream (bad signature at byte 0)");
  EXPECT_EQ(d.feed(reinterpret_cast<const uint8_t*>("x"), 1).message(), s.message()) << "errors are sticky";
  EXPECT_FALSE(d.next().has_value());
  Demuxer empty;
  EXPECT_EQ(empty.finish().code(), ErrorCode::kTruncated);
}

TEST(Demuxer, EveryTruncationGivesTheCompleteSegments) {
  const TestFile f = make_file();
  const uint64_t shdr_end = 8 + 16 + 32 + 3;
  for (size_t cut = 0; cut <= f.bytes.size(); ++cut) {
    const std::vector<uint8_t> b(f.bytes.begin(), f.bytes.begin() + static_cast<ptrdiff_t>(cut));
    const auto events = demux_events(b, {});
    size_t segments = 0, errors = 0;
    for (const std::string& e : events) {
      segments += e.find(" segment ") != std::string::npos;
      errors += e.find(" error ") != std::string::npos;
    }
    size_t complete = 0;
    bool boundary = cut == shdr_end || cut == shdr_end + 16 + 33 || cut == f.bytes.size() - 32 || cut == f.bytes.size();
    for (const IndexEntry& e : f.index) {
      complete += e.offset + e.size <= cut;
      boundary = boundary || cut == e.offset || cut == e.offset + e.size;
    }
    EXPECT_EQ(segments, complete) << cut << "\n" << join(events);
    EXPECT_EQ(errors, 0u) << cut << "\n" << join(events);
    const bool ok = events.back() == "status ok ";
    EXPECT_EQ(ok, cut >= shdr_end && boundary) << cut << ": " << events.back();
  }
}

TEST(Demuxer, AHugeLengthDoesNotMakeItWaitForever) {
  // A bit flipped high in a length makes it impossible, not just long.
  const TestFile f = make_file();
  std::vector<uint8_t> b = f.bytes;
  b[f.index[1].offset + 3] ^= 0x80;  // length >= 2^31
  Demuxer d;
  ASSERT_TRUE(d.feed(b.data(), f.index[3].offset + f.index[3].size).ok());
  size_t segments = 0;
  while (auto e = d.next()) segments += e->kind == Demuxer::Event::Kind::kSegment;
  EXPECT_EQ(segments, 3u) << "segments 2 and 3 come out before the stream ends";
}

TEST(Demuxer, LimitsAreEnforced) {
  const TestFile f = make_file();
  ContainerLimits limits;
  limits.max_frames_per_segment = 2;
  const auto events = demux_events(f.bytes, {}, limits);
  size_t segments = 0, errors = 0;
  for (const std::string& e : events) {
    segments += e.find(" segment ") != std::string::npos && e.find(" error ") == std::string::npos;
    errors += e.find("frame count 5 exceeds the limit 2") != std::string::npos ||
              e.find("frame count 3 exceeds the limit 2") != std::string::npos;
  }
  EXPECT_EQ(segments, 2u) << join(events);
  EXPECT_EQ(errors, 2u) << join(events);
}

}  // namespace
}  // namespace ultron
