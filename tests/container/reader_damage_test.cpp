// UltReader on files that are wrong on purpose: unknown chunks, lying
// footers and indexes, huge counts, concatenations, garbage, a live tail.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <random>

#include "ult_test_util.h"

namespace ultron {
namespace {

using test::make_file;
using test::TestFile;

std::string problems_text(const UltReader& r) {
  std::string s;
  for (const ChunkProblem& p : r.problems()) s += "[" + std::to_string(p.offset) + "] " + p.message + "\n";
  return s;
}

bool any_problem_contains(const UltReader& r, const std::string& text) {
  for (const ChunkProblem& p : r.problems())
    if (p.message.find(text) != std::string::npos) return true;
  return false;
}

// An unclosed file with `extra` inserted before segment `before`.
std::vector<uint8_t> with_chunk_before(const TestFile& f, size_t before, const std::vector<uint8_t>& extra) {
  std::vector<uint8_t> b(f.bytes.begin(), f.bytes.begin() + static_cast<ptrdiff_t>(f.data_end));
  b.insert(b.begin() + static_cast<ptrdiff_t>(f.index[before].offset), extra.begin(), extra.end());
  return b;
}

TEST(UltReaderDamage, UnknownAncillaryChunksAreSkipped) {
  const TestFile f = make_file();
  const std::vector<uint8_t> extra = test::chunk("xtRa", {1, 2, 3});
  for (size_t before : {0, 2}) {
    const std::vector<uint8_t> b = with_chunk_before(f, before, extra);
    for (OpenMode mode : {OpenMode::kFast, OpenMode::kVerify}) {
      auto r = UltReader::open_bytes(b, {}, mode);
      ASSERT_TRUE(r.ok()) << r.status().message();
      EXPECT_TRUE((*r)->problems().empty()) << problems_text(**r);
      ASSERT_EQ((*r)->segments().size(), 4u);
      for (size_t i = 0; i < 4; ++i) EXPECT_TRUE((*r)->read_segment(i).ok());
      // In the prefix it belongs to the stream and every splice keeps it.
      auto prefix = (*r)->read_prefix();
      ASSERT_TRUE(prefix.ok());
      EXPECT_EQ(prefix->size(), f.index[0].offset + (before == 0 ? extra.size() : 0));
    }
    const auto events = test::demux_events(b, {7});
    EXPECT_EQ(events.back(), "status ok ");
    for (const std::string& e : events) EXPECT_EQ(e.find("error"), std::string::npos) << e;
  }
}

// A flipped frame count in the first segment is that segment's damage: named
// once, as such, not as the next segment's place in the sequence nor as the
// index's fault. With the index the segment's own read says it.
TEST(UltReaderDamage, ADamagedFirstSegmentIsNamedNotTheNextOne) {
  const TestFile f = make_file();
  const std::string at = std::to_string(f.index[0].offset);
  constexpr size_t kFrameCount = 8 + 16;  // chunk header, then number and first_frame
  for (bool closed : {true, false}) {
    SCOPED_TRACE(closed ? "closed" : "without index and footer");
    std::vector<uint8_t> b = closed ? f.bytes : test::slice(f.bytes, 0, f.data_end);
    b[f.index[0].offset + kFrameCount] ^= 0x01;
    auto r = UltReader::open_bytes(b, {}, OpenMode::kFast);
    ASSERT_TRUE(r.ok()) << r.status().message();
    const UltReader& reader = **r;
    if (closed) {
      EXPECT_TRUE(reader.problems().empty()) << problems_text(reader);
      EXPECT_TRUE(reader.has_footer());
      ASSERT_EQ(reader.segments().size(), 4u);
      auto first = reader.read_segment(0);
      ASSERT_FALSE(first.ok());
      EXPECT_EQ(first.status().message(), "segment 0 at byte " + at + ": checksum mismatch");
    } else {
      ASSERT_EQ(reader.problems().size(), 1u) << problems_text(reader);
      EXPECT_EQ(reader.problems()[0].message,
                "segment 0 at byte " + at + ": checksum mismatch; bytes " + at + "-" +
                    std::to_string(f.index[1].offset - 1) + " skipped");
      ASSERT_EQ(reader.segments().size(), 3u);
      EXPECT_EQ(reader.segments()[0].number, 1u);
    }
    for (size_t i = closed ? 1 : 0; i < reader.segments().size(); ++i) EXPECT_TRUE(reader.read_segment(i).ok()) << i;
  }
}

// The checksum does not cover a chunk's length: a flipped one in a closed
// file leaves the index right, and reading the segment names the length.
TEST(UltReaderDamage, AFlippedLengthUnderAValidIndexIsTheSegments) {
  const TestFile f = make_file();
  std::vector<uint8_t> b = f.bytes;
  b[f.index[0].offset] ^= 0x01;  // the low byte of the length
  auto r = UltReader::open_bytes(b, {}, OpenMode::kFast);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE((*r)->problems().empty()) << problems_text(**r);
  ASSERT_EQ((*r)->segments().size(), 4u);
  auto first = (*r)->read_segment(0);
  ASSERT_FALSE(first.ok());
  EXPECT_NE(first.status().message().find("the index says a segment of " + std::to_string(f.index[0].size)),
            std::string::npos)
      << first.status().message();
  for (size_t i = 1; i < 4; ++i) EXPECT_TRUE((*r)->read_segment(i).ok()) << i;
}

// A valid index that is wrong about intact chunks is not taken for their
// damage: the chunk's own checksum holds, so the file is walked instead.
TEST(UltReaderDamage, AWrongIndexOverIntactChunksIsReplacedByAScan) {
  const TestFile f = make_file();
  for (int variant = 0; variant < 2; ++variant) {
    SCOPED_TRACE(variant == 0 ? "last size 8 short" : "first frame of the first entry off by 1");
    std::vector<IndexEntry> entries = f.index;
    if (variant == 0) entries.back().size -= 8;
    else entries.front().first_frame += 1;
    std::vector<uint8_t> b = test::slice(f.bytes, 0, f.data_end);
    const std::vector<uint8_t> tail = index_and_footer(entries, f.data_end);
    b.insert(b.end(), tail.begin(), tail.end());
    auto r = UltReader::open_bytes(b, {}, OpenMode::kFast);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_TRUE(any_problem_contains(**r, "index at byte " + std::to_string(f.data_end) + " disagrees")) << problems_text(**r);
    ASSERT_EQ((*r)->segments().size(), 4u);
    for (size_t i = 0; i < 4; ++i) EXPECT_TRUE((*r)->read_segment(i).ok()) << i;
  }
}

TEST(UltReaderDamage, UnknownCriticalChunkIsAnError) {
  const TestFile f = make_file();
  const std::vector<uint8_t> b = with_chunk_before(f, 1, test::chunk("XTRA", {9}));
  for (OpenMode mode : {OpenMode::kFast, OpenMode::kVerify}) {
    auto r = UltReader::open_bytes(b, {}, mode);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), ErrorCode::kUnsupported);
    EXPECT_EQ(r.status().message(),
              "chunk 'XTRA' at byte " + std::to_string(f.index[1].offset) +
                  ": unknown critical chunk (a later version of the format; it cannot be skipped)");
  }
  const auto events = test::demux_events(b, {});
  EXPECT_NE(events.back().find("status unsupported chunk 'XTRA'"), std::string::npos) << events.back();
}

// The footer is the last 32 bytes; its index offset is the first 8 bytes of its payload.
void point_footer_to(std::vector<uint8_t>& b, uint64_t offset) {
  const uint64_t footer = b.size() - 32;
  test::put_u64(b, footer + 8, offset);
  test::reseal_chunk(b, footer);
}

TEST(UltReaderDamage, FooterPointingAnywhereElseFallsBackToScanning) {
  const TestFile f = make_file();
  const uint64_t footer = f.bytes.size() - 32;
  for (uint64_t target : {footer + 1000, footer, footer - 1, uint64_t{0}, f.index[1].offset, ~uint64_t{0}}) {
    std::vector<uint8_t> b = f.bytes;
    point_footer_to(b, target);
    auto r = UltReader::open_bytes(b);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_FALSE((*r)->has_footer());
    EXPECT_EQ((*r)->segments(), f.index) << target;
    ASSERT_FALSE((*r)->problems().empty()) << target;
    EXPECT_NE((*r)->problems()[0].message.find("footer at byte " + std::to_string(footer) + ": points to byte " +
                                               std::to_string(target)),
              std::string::npos)
        << problems_text(**r);
  }
}

// The index chunk: u64 count, then 44-byte entries (number, offset, size, first frame, frame count, first time).
uint64_t entry_field(const TestFile& f, size_t entry, size_t field_offset) {
  return f.data_end + 8 + 8 + 44 * entry + field_offset;
}

TEST(UltReaderDamage, IndexThatDisagreesIsReportedAndReplacedByAScan) {
  const TestFile f = make_file();
  struct Edit {
    size_t entry, field;
    uint64_t value;
    int width;
  };
  const std::vector<Edit> edits = {
      {1, 32, 7, 4},                     // frame count of the middle entry (frames no longer follow on)
      {3, 8, f.index[3].offset + 1, 8},  // offset of the last segment
      {0, 0, 9, 8},                      // number of the first
      {3, 40, 1, 8},                     // first timestamp of the last one goes back in time
      {2, 16, f.index[2].size + 3, 8},   // size of a middle one: it would overlap the next
  };
  for (const Edit& e : edits) {
    std::vector<uint8_t> b = f.bytes;
    if (e.width == 8)
      test::put_u64(b, entry_field(f, e.entry, e.field), e.value);
    else
      test::put_u32(b, entry_field(f, e.entry, e.field), static_cast<uint32_t>(e.value));
    test::reseal_chunk(b, f.data_end);
    for (OpenMode mode : {OpenMode::kFast, OpenMode::kVerify}) {
      auto r = UltReader::open_bytes(b, {}, mode);
      ASSERT_TRUE(r.ok()) << r.status().message();
      EXPECT_FALSE((*r)->has_footer()) << e.entry << "/" << e.field;
      EXPECT_EQ((*r)->segments(), f.index);
      EXPECT_TRUE(any_problem_contains(**r, "index at byte " + std::to_string(f.data_end) + " disagrees"))
          << e.entry << "/" << e.field << "\n"
          << problems_text(**r);
    }
  }
}

TEST(UltReaderDamage, HugeCountsAndLengthsAreRejectedBeforeUse) {
  const TestFile f = make_file();
  {  // codec config size in the stream header
    std::vector<uint8_t> b = f.bytes;
    test::put_u32(b, 8 + 8 + 28, 0xfffffff0u);
    test::reseal_chunk(b, 8);
    auto r = UltReader::open_bytes(b);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded) << r.status().message();
    EXPECT_NE(r.status().message().find("codec config size 4294967280 exceeds the limit"), std::string::npos);
  }
  {  // index entry count
    std::vector<uint8_t> b = f.bytes;
    test::put_u64(b, f.data_end + 8, uint64_t{1} << 60);
    test::reseal_chunk(b, f.data_end);
    auto r = UltReader::open_bytes(b);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ((*r)->segments(), f.index);
    EXPECT_TRUE(any_problem_contains(**r, "entry count 1152921504606846976 exceeds the limit")) << problems_text(**r);
  }
  {  // frame count of a segment, in a file without footer
    std::vector<uint8_t> b(f.bytes.begin(), f.bytes.begin() + static_cast<ptrdiff_t>(f.data_end));
    test::put_u32(b, f.index[1].offset + 8 + 16, 0x7fffffffu);
    test::reseal_chunk(b, f.index[1].offset);
    auto r = UltReader::open_bytes(b, {}, OpenMode::kVerify);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ((*r)->segments().size(), 3u);
    EXPECT_TRUE(any_problem_contains(
        **r, "segment 1 at byte " + std::to_string(f.index[1].offset) + ": frame count 2147483647 exceeds the limit"))
        << problems_text(**r);
  }
  {  // a chunk length past every limit, and a reader with small limits
    std::vector<uint8_t> b = f.bytes;
    test::put_u32(b, f.index[2].offset, 0xfffffff0u);
    auto r = UltReader::open_bytes(b, {}, OpenMode::kVerify);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ((*r)->segments().size(), 3u);
    ContainerLimits small;
    small.max_chunk_payload = 64;
    auto s = UltReader::open_bytes(f.bytes, small, OpenMode::kVerify);
    ASSERT_TRUE(s.ok()) << s.status().message();
    // Segments 0 and 2 have payloads over 64 bytes; so has the index.
    EXPECT_EQ((*s)->segments().size(), 2u) << problems_text(**s);
    EXPECT_FALSE((*s)->has_footer());
  }
}

TEST(UltReaderDamage, ConcatenatedFilesReadAsTheFirst) {
  const TestFile a = make_file();
  test::FileSpec spec;
  spec.segments = 2;
  const TestFile b = make_file(spec);
  std::vector<uint8_t> both = a.bytes;
  both.insert(both.end(), b.bytes.begin(), b.bytes.end());
  for (OpenMode mode : {OpenMode::kFast, OpenMode::kVerify}) {
    auto r = UltReader::open_bytes(both, {}, mode);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ((*r)->segments(), a.index);
    EXPECT_FALSE((*r)->has_footer());
    EXPECT_TRUE(any_problem_contains(**r, "another stream begins at byte " + std::to_string(a.bytes.size())))
        << problems_text(**r);
  }
  // The push demuxer plays both streams, one after the other.
  const auto events = test::demux_events(both, {5});
  size_t headers = 0, segments = 0, ends = 0;
  for (const std::string& e : events) {
    headers += e.find(" header ") != std::string::npos;
    segments += e.find(" segment ") != std::string::npos;
    ends += e.find(" end") != std::string::npos;
    EXPECT_EQ(e.find("error"), std::string::npos) << e;
  }
  EXPECT_EQ(headers, 2u);
  EXPECT_EQ(segments, 6u);
  EXPECT_EQ(ends, 2u);
  EXPECT_EQ(events.back(), "status ok ");
}

TEST(UltReaderDamage, GarbageAndEmptyInputAreClearErrors) {
  auto empty = UltReader::open_bytes({});
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.status().code(), ErrorCode::kTruncated);
  const std::string text = "ply\nformat ascii 1.0\nend_header\n";
  auto garbage = UltReader::open_bytes(std::vector<uint8_t>(text.begin(), text.end()));
  ASSERT_FALSE(garbage.ok());
  EXPECT_EQ(garbage.status().message(), "not a .ult file (bad signature at byte 0)");
  // A text-mode transfer turns \r\n into \n: the signature says so.
  TestFile f = make_file();
  f.bytes.erase(f.bytes.begin() + 4);
  auto mangled = UltReader::open_bytes(f.bytes);
  ASSERT_FALSE(mangled.ok());
  EXPECT_EQ(mangled.status().message(), "the .ult signature at byte 0 is damaged (a text-mode transfer?)");
  // The first chunk must be the stream header.
  const TestFile g = make_file();
  std::vector<uint8_t> b = test::slice(g.bytes, 0, 8);
  const std::vector<uint8_t> seg = test::slice(g.bytes, g.index[0].offset, g.index[0].size);
  b.insert(b.end(), seg.begin(), seg.end());
  auto headless = UltReader::open_bytes(b);
  ASSERT_FALSE(headless.ok());
  EXPECT_EQ(headless.status().message(), "the first chunk at byte 8 is 'SEGM', not a stream header (SHDR)");
}

TEST(UltReaderDamage, GarbageBetweenChunksIsSkippedWithItsRange) {
  const TestFile f = make_file();
  const uint64_t at = f.index[2].offset;
  auto r = UltReader::open_bytes(
      test::with_garbage(f.bytes, at, 300));  // the footer's index now points into the wrong place
  ASSERT_TRUE(r.ok());
  ASSERT_EQ((*r)->segments().size(), 4u) << problems_text(**r);
  for (size_t i = 0; i < 4; ++i) EXPECT_TRUE((*r)->read_segment(i).ok());
  EXPECT_TRUE(any_problem_contains(**r, "bytes " + std::to_string(at) + "-" + std::to_string(at + 299) + " skipped"))
      << problems_text(**r);
}

// A reader following a file that a writer is still appending to.
TEST(UltReaderDamage, RefreshFollowsAGrowingFile) {
  const std::string path = test::temp_path("live.ult");
  auto sink = create_file_sink(path);
  ASSERT_TRUE(sink.ok());
  auto w = UltWriter::create(**sink, test::test_header());
  ASSERT_TRUE(w.ok());
  auto r = UltReader::open_file(path);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE((*r)->segments().empty());
  EXPECT_FALSE((*r)->has_footer());
  uint64_t frame = 0;
  for (uint64_t n = 0; n < 3; ++n) {
    const SegmentPacket p = test::test_segment(n, frame, 2, 100);
    frame += 2;
    ASSERT_TRUE((*w)->write_segment(p).ok());
    ASSERT_TRUE((*r)->refresh().ok());
    ASSERT_EQ((*r)->segments().size(), n + 1);
    auto back = (*r)->read_segment(n);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_EQ(back->payload, p.payload);
  }
  // Half a chunk, as a reader may see it mid-write: not a segment yet.
  const std::vector<uint8_t> whole = [&] {
    MemoryByteSink m;
    auto w2 = UltWriter::create(m, test::test_header());
    uint64_t f2 = 0;
    for (uint64_t n = 0; n < 4; ++n, f2 += 2) (void)(*w2)->write_segment(test::test_segment(n, f2, 2, 100));
    return m.bytes;
  }();
  const IndexEntry fourth = (*r)->segments().back();
  const uint64_t start = fourth.offset + fourth.size;
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::write(fd, whole.data() + start, 50), 50);
  ASSERT_TRUE((*r)->refresh().ok());
  EXPECT_EQ((*r)->segments().size(), 3u);
  ASSERT_EQ((*r)->problems().size(), 1u);
  EXPECT_NE((*r)->problems()[0].message.find("incomplete chunk"), std::string::npos);
  ASSERT_EQ(::write(fd, whole.data() + start + 50, whole.size() - start - 50),
            static_cast<ssize_t>(whole.size() - start - 50));
  ::close(fd);
  ASSERT_TRUE((*r)->refresh().ok());
  EXPECT_EQ((*r)->segments().size(), 4u);
  EXPECT_TRUE((*r)->problems().empty()) << problems_text(**r);
  EXPECT_FALSE((*r)->has_footer());
  EXPECT_EQ((*r)->generation(), 0u);  // appends only: never started over
  std::remove(path.c_str());
}

// A growing file's damaged segment that an earlier walk handed out stays
// where it is (readers may hold its position); the next segment, good but
// out of sequence after it, is reported instead of the earlier one dropped.
TEST(UltReaderDamage, RefreshKeepsASegmentAnEarlierWalkFound) {
  const TestFile f = make_file();
  std::vector<uint8_t> b = f.bytes;
  b[f.index[2].offset + 8 + 16] ^= 0x01;  // segment 2's frame count: 5 -> 4
  const std::string path = test::temp_path("growing_damaged.ult");
  auto append = [&](uint64_t from, uint64_t to) {
    std::FILE* out = std::fopen(path.c_str(), from == 0 ? "wb" : "ab");
    ASSERT_TRUE(out);
    ASSERT_EQ(std::fwrite(b.data() + from, 1, to - from, out), to - from);
    std::fclose(out);
  };
  // Up into segment 3's header: segment 2 is followed by a plausible chunk
  // header, so nothing about it looks wrong yet.
  const uint64_t cut = f.index[3].offset + 20;
  append(0, cut);
  auto r = UltReader::open_file(path);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ((*r)->segments().size(), 3u) << problems_text(**r);
  append(cut, f.data_end);
  ASSERT_TRUE((*r)->refresh().ok());
  ASSERT_EQ((*r)->segments().size(), 4u) << problems_text(**r);
  EXPECT_EQ((*r)->segments()[2].number, 2u);
  EXPECT_TRUE(any_problem_contains(**r, "segment 3 at byte " + std::to_string(f.index[3].offset) + ": segment 3 starts"))
      << problems_text(**r);
  EXPECT_FALSE((*r)->read_segment(2).ok());
  EXPECT_TRUE((*r)->read_segment(3).ok());
  // A fresh walk of the same bytes names the damaged one instead.
  auto fresh = UltReader::open_file(path);
  ASSERT_TRUE(fresh.ok());
  ASSERT_EQ((*fresh)->segments().size(), 3u) << problems_text(**fresh);
  ASSERT_EQ((*fresh)->problems().size(), 1u) << problems_text(**fresh);
  EXPECT_TRUE(any_problem_contains(**fresh, "segment 2 at byte " + std::to_string(f.index[2].offset) + ": checksum mismatch"))
      << problems_text(**fresh);
  std::remove(path.c_str());
}

// `cp other.ult live.ult` over a live file: truncated and refilled in place,
// the same inode, and (between two looks) larger than before. The reader
// must not append the other file's chunks to what it knew of the first.
TEST(UltReaderDamage, RefreshSeesAFileRewrittenInPlace) {
  const std::string path = test::temp_path("rewritten.ult");
  test::FileSpec first_spec;
  first_spec.segments = 2;
  first_spec.close = false;
  test::write_file(path, make_file(first_spec).bytes);
  auto r = UltReader::open_file(path);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ((*r)->segments().size(), 2u);
  test::FileSpec other_spec;
  other_spec.segments = 9;
  other_spec.frames = {2};
  other_spec.payload = {61};
  other_spec.close = false;
  const TestFile other = make_file(other_spec);
  ASSERT_GT(other.bytes.size(), (*r)->size());
  test::write_file(path, other.bytes);
  ASSERT_TRUE((*r)->refresh().ok());
  EXPECT_EQ((*r)->generation(), 1u);
  ASSERT_EQ((*r)->segments(), other.index);
  for (size_t i = 0; i < other.segments.size(); ++i) {
    auto back = (*r)->read_segment(i);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_EQ(back->payload, other.segments[i].payload);
  }
  std::remove(path.c_str());
}

TEST(UltReaderDamage, RefreshSeesTheFooterWhenTheWriterCloses) {
  const std::string path = test::temp_path("closing.ult");
  auto sink = create_file_sink(path);
  ASSERT_TRUE(sink.ok());
  auto w = UltWriter::create(**sink, test::test_header());
  ASSERT_TRUE((*w)->write_segment(test::test_segment(0, 0, 4, 10)).ok());
  auto r = UltReader::open_file(path);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE((*r)->has_footer());
  ASSERT_TRUE((*w)->close().ok());
  ASSERT_TRUE((*r)->refresh().ok());
  EXPECT_TRUE((*r)->has_footer());
  EXPECT_EQ((*r)->segments(), (*w)->index());
  EXPECT_TRUE((*r)->problems().empty()) << problems_text(**r);
  // A file rewritten under the reader (shorter) is read again from the start.
  test::write_file(path, make_file().bytes);
  ASSERT_TRUE((*r)->refresh().ok());
  EXPECT_EQ((*r)->segments().size(), 4u);
  EXPECT_EQ((*r)->generation(), 1u);
  std::remove(path.c_str());
}

// Random damage of every kind at once (flips, overwrites, cuts, insertions):
// nothing crashes, and whatever still reads as a segment is exactly the
// segment that was written, in both readers and after a splice.
TEST(UltReaderDamage, RandomDamageNeverYieldsAWrongSegment) {
  test::FileSpec spec;
  spec.segments = 6;
  const TestFile f = make_file(spec);
  std::mt19937 rng(7);
  auto original = [&](const SegmentPacket& p) {
    return p.info.number < f.segments.size() && p.info == f.segments[p.info.number].info &&
           p.payload == f.segments[p.info.number].payload;
  };
  size_t good_reads = 0, good_demuxed = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<uint8_t> b = f.bytes;
    for (int k = 1 + static_cast<int>(rng() % 4); k > 0 && !b.empty(); --k) {
      const size_t at = rng() % b.size();
      switch (rng() % 4) {
        case 0: b[at] ^= static_cast<uint8_t>(1u << (rng() % 8)); break;
        case 1: b[at] = static_cast<uint8_t>(rng()); break;
        case 2: b.resize(at); break;
        default: b = test::with_garbage(b, at, 1 + rng() % 60); break;
      }
    }
    for (OpenMode mode : {OpenMode::kFast, OpenMode::kVerify}) {
      auto r = UltReader::open_bytes(b, {}, mode);
      if (!r.ok()) continue;
      for (size_t i = 0; i < (*r)->segments().size(); ++i) {
        auto p = (*r)->read_segment(i);
        if (!p.ok()) continue;
        EXPECT_TRUE(original(*p)) << "trial " << trial << " segment " << i;
        ++good_reads;
      }
      if (!(*r)->segments().empty()) {
        auto cut = splice_segments(**r, 0, (*r)->segments().size() - 1);
        if (cut.ok()) {
          auto s = UltReader::open_bytes(*cut, {}, OpenMode::kVerify);
          ASSERT_TRUE(s.ok()) << "trial " << trial << ": a splice must always be readable";
          EXPECT_TRUE((*s)->problems().empty()) << "trial " << trial << ": " << (*s)->problems()[0].message;
        }
      }
    }
    Demuxer d;
    if (d.feed(b.data(), b.size()).ok()) (void)d.finish();
    while (auto e = d.next()) {
      if (e->kind != Demuxer::Event::Kind::kSegment) continue;
      EXPECT_TRUE(original(e->segment)) << "trial " << trial;
      ++good_demuxed;
    }
  }
  // Most damage leaves most segments intact: the loop above checked real segments, not nothing.
  EXPECT_GT(good_reads, 400 * 2 * 2);
  EXPECT_GT(good_demuxed, 400 * 2);
}

}  // namespace
}  // namespace ultron
