// UltReader: round trips, the index path, scanning, truncation at every byte
// and a flipped bit in every bit of a file.
#include <gtest/gtest.h>

#include <algorithm>

#include "ult_test_util.h"

namespace ultron {
namespace {

using test::make_file;
using test::TestFile;

std::unique_ptr<UltReader> open_ok(std::vector<uint8_t> bytes, OpenMode mode = OpenMode::kFast) {
  auto r = UltReader::open_bytes(std::move(bytes), {}, mode);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.ok() ? std::move(r).value() : nullptr;
}

void expect_same_packet(const SegmentPacket& a, const SegmentPacket& b) {
  EXPECT_EQ(a.info.number, b.info.number);
  EXPECT_EQ(a.info.first_frame, b.info.first_frame);
  EXPECT_EQ(a.info.timestamps, b.info.timestamps);
  EXPECT_EQ(a.payload, b.payload);
}

std::string problems_text(const UltReader& r) {
  std::string s;
  for (const ChunkProblem& p : r.problems()) s += "[" + std::to_string(p.offset) + "] " + p.message + "\n";
  return s;
}

TEST(UltReader, RoundTripThroughTheIndex) {
  const TestFile f = make_file();
  for (OpenMode mode : {OpenMode::kFast, OpenMode::kVerify}) {
    auto r = open_ok(f.bytes, mode);
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->has_footer());
    EXPECT_TRUE(r->problems().empty()) << problems_text(*r);
    EXPECT_EQ(r->header(), test::test_header());
    EXPECT_EQ(r->metadata(), (std::vector<std::string>{R"({"source":"test","licence":"CC0"})", "{}"}));
    EXPECT_EQ(r->segments(), f.index);
    EXPECT_EQ(r->total_frames(), 3u + 1 + 5 + 2);
    EXPECT_EQ(r->size(), f.bytes.size());
    EXPECT_EQ(r->data_end(), f.data_end);
    for (size_t i = 0; i < f.segments.size(); ++i) {
      auto p = r->read_segment(i);
      ASSERT_TRUE(p.ok()) << p.status().message();
      expect_same_packet(*p, f.segments[i]);
      auto raw = r->read_segment_chunk(i);
      ASSERT_TRUE(raw.ok());
      EXPECT_EQ(*raw, test::slice(f.bytes, f.index[i].offset, f.index[i].size));
    }
    EXPECT_FALSE(r->read_segment(f.segments.size()).ok());
  }
}

TEST(UltReader, OpenFileMatchesOpenBytes) {
  const TestFile f = make_file();
  const std::string path = test::temp_path("open_file.ult");
  test::write_file(path, f.bytes);
  auto r = UltReader::open_file(path);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE((*r)->has_footer());
  EXPECT_EQ((*r)->segments(), f.index);
  auto p = (*r)->read_segment(2);
  ASSERT_TRUE(p.ok());
  expect_same_packet(*p, f.segments[2]);
  std::remove(path.c_str());
  EXPECT_FALSE(UltReader::open_file(path).ok());
}

// With a footer, open reads the header, the footer, the index and two segment
// headers: a damaged payload in between goes unnoticed until that segment is
// read (kVerify finds it at once).
TEST(UltReader, FastOpenDoesNotReadPayloads) {
  TestFile f = make_file();
  const IndexEntry& e = f.index[2];
  f.bytes[e.offset + e.size - 12] ^= 0x10;  // inside the payload of segment 2
  auto fast = open_ok(f.bytes);
  ASSERT_TRUE(fast);
  EXPECT_TRUE(fast->problems().empty()) << problems_text(*fast);
  EXPECT_EQ(fast->segments().size(), 4u);
  auto bad = fast->read_segment(2);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), ErrorCode::kCorrupt);
  EXPECT_EQ(bad.status().message(), "segment 2 at byte " + std::to_string(e.offset) + ": checksum mismatch");
  EXPECT_TRUE(fast->read_segment(1).ok());
  EXPECT_TRUE(fast->read_segment(3).ok());

  auto full = open_ok(f.bytes, OpenMode::kVerify);
  ASSERT_TRUE(full);
  ASSERT_EQ(full->segments().size(), 3u);
  EXPECT_EQ(full->segments()[2].number, 3u);
  ASSERT_FALSE(full->problems().empty());
  EXPECT_EQ(full->problems()[0].offset, e.offset);
  EXPECT_NE(full->problems()[0].message.find("segment 2 at byte " + std::to_string(e.offset) + ": checksum mismatch"),
            std::string::npos)
      << problems_text(*full);
}

TEST(UltReader, ScansAFileWithoutFooter) {
  test::FileSpec spec;
  spec.close = false;
  const TestFile f = make_file(spec);
  EXPECT_EQ(f.bytes.size(), f.data_end);
  for (OpenMode mode : {OpenMode::kFast, OpenMode::kVerify}) {
    auto r = open_ok(f.bytes, mode);
    ASSERT_TRUE(r);
    EXPECT_FALSE(r->has_footer());
    EXPECT_TRUE(r->problems().empty()) << problems_text(*r);
    EXPECT_EQ(r->segments(), f.index);
    EXPECT_EQ(r->metadata().size(), 2u);
    for (size_t i = 0; i < f.segments.size(); ++i) EXPECT_TRUE(r->read_segment(i).ok());
  }
}

TEST(UltReader, PrefixIsSignatureHeaderAndMetadata) {
  const TestFile f = make_file();
  auto r = open_ok(f.bytes);
  ASSERT_TRUE(r);
  auto prefix = r->read_prefix();
  ASSERT_TRUE(prefix.ok());
  EXPECT_EQ(*prefix, test::slice(f.bytes, 0, f.index[0].offset));
}

TEST(UltReader, StartsAtAnySegmentNumber) {
  test::FileSpec spec;
  spec.first_number = 5;
  const TestFile f = make_file(spec);
  auto r = open_ok(f.bytes, OpenMode::kVerify);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->problems().empty()) << problems_text(*r);
  EXPECT_EQ(r->segments().front().number, 5u);
  EXPECT_EQ(r->segments().back().number, 8u);
}

// Cutting a file anywhere leaves exactly the segments that were complete
// before the cut, whether it was closed or not.
TEST(UltReader, EveryTruncationReadsTheCompleteSegments) {
  for (bool closed : {true, false}) {
    test::FileSpec spec;
    spec.close = closed;
    const TestFile f = make_file(spec);
    const uint64_t shdr_end = 8 + 16 + 32 + test::test_header().codec_config.size();
    std::vector<uint64_t> boundaries = {shdr_end, shdr_end + 16 + spec.metadata[0].size(), f.index[0].offset};
    for (const IndexEntry& e : f.index) boundaries.push_back(e.offset + e.size);
    if (closed) boundaries.push_back(f.bytes.size() - 32);
    boundaries.push_back(f.bytes.size());
    for (size_t cut = 0; cut <= f.bytes.size(); ++cut) {
      std::vector<uint8_t> bytes(f.bytes.begin(), f.bytes.begin() + static_cast<ptrdiff_t>(cut));
      for (OpenMode mode : {OpenMode::kFast, OpenMode::kVerify}) {
        auto r = UltReader::open_bytes(bytes, {}, mode);
        if (cut < shdr_end) {
          ASSERT_FALSE(r.ok()) << cut;
          EXPECT_EQ(r.status().code(), ErrorCode::kTruncated) << cut << ": " << r.status().message();
          continue;
        }
        ASSERT_TRUE(r.ok()) << cut << ": " << r.status().message();
        std::vector<IndexEntry> expected;
        for (const IndexEntry& e : f.index)
          if (e.offset + e.size <= cut) expected.push_back(e);
        EXPECT_EQ((*r)->segments(), expected) << "cut at " << cut;
        EXPECT_EQ((*r)->has_footer(), closed && cut == f.bytes.size()) << cut;
        for (size_t i = 0; i < expected.size(); ++i) EXPECT_TRUE((*r)->read_segment(i).ok()) << cut;
        // Only the torn tail is a problem, and only when the cut is inside a chunk.
        uint64_t torn = 0;
        for (uint64_t start : boundaries)
          if (start < cut) torn = start;
        const bool at_boundary = std::count(boundaries.begin(), boundaries.end(), cut) > 0;
        ASSERT_EQ((*r)->problems().size(), at_boundary ? 0u : 1u) << cut << "\n" << problems_text(**r);
        if (!at_boundary) {
          EXPECT_EQ((*r)->problems()[0].offset, torn) << cut;
        }
        EXPECT_LE((*r)->data_end(), cut);
      }
    }
  }
}

enum class Region { kSignature, kStreamHeader, kMetadata, kSegment, kIndex, kFooter };

struct Located {
  Region region;
  size_t segment = 0;  // kSegment: position in the index
};

Located locate(const TestFile& f, size_t byte) {
  const size_t shdr_end = 8 + 16 + 32 + test::test_header().codec_config.size();
  if (byte < 8) return {Region::kSignature};
  if (byte < shdr_end) return {Region::kStreamHeader};
  if (byte < f.index[0].offset) return {Region::kMetadata};
  for (size_t i = 0; i < f.index.size(); ++i)
    if (byte < f.index[i].offset + f.index[i].size) return {Region::kSegment, i};
  if (byte < f.bytes.size() - 32) return {Region::kIndex};
  return {Region::kFooter};
}

// A flipped bit anywhere: in the signature or stream header the file is
// refused with a one-line reason; anywhere else it is detected and at most
// the one segment it hit is lost.
TEST(UltReader, EveryFlippedBitLosesAtMostTheSegmentItHit) {
  for (bool closed : {true, false}) {
    test::FileSpec spec;
    spec.close = closed;
    const TestFile f = make_file(spec);
    for (size_t byte = 0; byte < f.bytes.size(); ++byte) {
      const Located where = locate(f, byte);
      for (int bit = 0; bit < 8; ++bit) {
        std::vector<uint8_t> bytes = f.bytes;
        bytes[byte] ^= static_cast<uint8_t>(1u << bit);
        const std::string ctx = "byte " + std::to_string(byte) + " bit " + std::to_string(bit);
        for (OpenMode mode : {OpenMode::kFast, OpenMode::kVerify}) {
          auto r = UltReader::open_bytes(bytes, {}, mode);
          if (where.region == Region::kSignature || where.region == Region::kStreamHeader) {
            ASSERT_FALSE(r.ok()) << ctx;
            EXPECT_EQ(r.status().message().find('\n'), std::string::npos);
            EXPECT_FALSE(r.status().message().empty());
            continue;
          }
          ASSERT_TRUE(r.ok()) << ctx << ": " << r.status().message();
          const UltReader& reader = **r;
          // Every segment but the hit one reads back intact.
          for (size_t i = 0; i < f.index.size(); ++i) {
            size_t pos = reader.segments().size();
            for (size_t k = 0; k < reader.segments().size(); ++k)
              if (reader.segments()[k].offset == f.index[i].offset) pos = k;
            Result<SegmentPacket> p =
                pos < reader.segments().size() ? reader.read_segment(pos) : Result<SegmentPacket>(corrupt("absent"));
            if (where.region == Region::kSegment && where.segment == i) {
              EXPECT_FALSE(p.ok()) << ctx;
              continue;
            }
            ASSERT_TRUE(p.ok()) << ctx << " segment " << i << ": " << p.status().message() << "\n"
                                << problems_text(reader);
            expect_same_packet(*p, f.segments[i]);
          }
          if (where.region == Region::kMetadata) {
            EXPECT_EQ(reader.metadata().size(), 1u) << ctx;
          }
          // A full check reports the damage, wherever it is.
          if (mode == OpenMode::kVerify) {
            EXPECT_FALSE(reader.problems().empty()) << ctx;
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace ultron
