// Splicing: the prefix and a run of segment chunks, byte for byte, with a new
// index and footer, is a valid file (what `ultron cut` and the server do).
#include <gtest/gtest.h>

#include "ult_test_util.h"

namespace ultron {
namespace {

using test::make_file;
using test::TestFile;

TEST(Splice, EveryRangeIsAValidFileWithTheSameBytes) {
  test::FileSpec spec;
  spec.segments = 6;
  const TestFile f = make_file(spec);
  auto r = UltReader::open_bytes(f.bytes);
  ASSERT_TRUE(r.ok());
  const std::vector<uint8_t> prefix = test::slice(f.bytes, 0, f.index[0].offset);
  for (size_t first = 0; first < 6; ++first) {
    for (size_t last = first; last < 6; ++last) {
      auto out = splice_segments(**r, first, last);
      ASSERT_TRUE(out.ok()) << out.status().message();
      auto s = UltReader::open_bytes(*out, {}, OpenMode::kVerify);
      ASSERT_TRUE(s.ok()) << s.status().message();
      EXPECT_TRUE((*s)->has_footer());
      EXPECT_TRUE((*s)->problems().empty()) << (*s)->problems()[0].message;
      EXPECT_EQ((*s)->header(), (*r)->header());
      EXPECT_EQ((*s)->metadata(), (*r)->metadata());
      ASSERT_EQ((*s)->segments().size(), last - first + 1);
      EXPECT_EQ(test::slice(*out, 0, prefix.size()), prefix);
      for (size_t i = first; i <= last; ++i) {
        const IndexEntry& e = (*s)->segments()[i - first];
        EXPECT_EQ(e.number, i);
        EXPECT_EQ(e.first_frame, f.index[i].first_frame);
        EXPECT_EQ(test::slice(*out, e.offset, e.size), test::slice(f.bytes, f.index[i].offset, f.index[i].size));
        auto p = (*s)->read_segment(i - first);
        ASSERT_TRUE(p.ok());
        EXPECT_EQ(p->payload, f.segments[i].payload);
      }
      // A splice of a splice is the same as splicing the original.
      if (last > first) {
        auto inner = splice_segments(**s, 1, last - first);
        auto direct = splice_segments(**r, first + 1, last);
        ASSERT_TRUE(inner.ok() && direct.ok());
        EXPECT_EQ(*inner, *direct);
      }
      // The demuxer plays it without a complaint.
      EXPECT_EQ(test::demux_events(*out, {5}).back(), "status ok ");
    }
  }
}

TEST(Splice, TheWholeRangeOfAClosedFileReproducesIt) {
  const TestFile f = make_file();
  auto r = UltReader::open_bytes(f.bytes);
  ASSERT_TRUE(r.ok());
  auto out = splice_segments(**r, 0, 3);
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(*out, f.bytes);
}

TEST(Splice, RefusesBadRangesAndGaps) {
  const TestFile f = make_file();
  auto r = UltReader::open_bytes(f.bytes);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(splice_segments(**r, 2, 1).status().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(splice_segments(**r, 0, 4).status().code(), ErrorCode::kInvalidArgument);
  // Segment 1 lost to damage: 0..2 (positions 0..1 now) cannot be one file.
  std::vector<uint8_t> b = f.bytes;
  b[f.index[1].offset + 20] ^= 1;
  auto damaged = UltReader::open_bytes(b, {}, OpenMode::kVerify);
  ASSERT_TRUE(damaged.ok());
  ASSERT_EQ((*damaged)->segments().size(), 3u);
  auto gap = splice_segments(**damaged, 0, 1);
  ASSERT_FALSE(gap.ok());
  EXPECT_EQ(gap.status().message(), "cannot splice across a gap: segment 2 follows segment 0");
  EXPECT_TRUE(splice_segments(**damaged, 1, 2).ok());
  // With the index trusted, the damaged chunk is found when it is copied.
  auto fast = UltReader::open_bytes(b);
  ASSERT_TRUE(fast.ok());
  auto bad = splice_segments(**fast, 0, 2);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), "segment 1 at byte " + std::to_string(f.index[1].offset) + ": checksum mismatch");
}

TEST(Splice, WritesToAFile) {
  const TestFile f = make_file();
  auto r = UltReader::open_bytes(f.bytes);
  ASSERT_TRUE(r.ok());
  const std::string path = test::temp_path("splice.ult");
  {
    auto sink = create_file_sink(path);
    ASSERT_TRUE(sink.ok());
    ASSERT_TRUE(splice_segments(**r, 1, 2, **sink).ok());
  }
  EXPECT_EQ(test::read_file(path), *splice_segments(**r, 1, 2));
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ultron
