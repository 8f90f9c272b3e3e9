// The container on input crafted to be expensive (fuzz/README.md): bounded
// work whatever the bytes.
#include <gtest/gtest.h>

#include <chrono>

#include "ult_test_util.h"

namespace ultron {
namespace {

// Unbounded, these inputs cost tens of seconds (release) to minutes; bounded,
// well under a second. Sanitizer builds run several times slower.
constexpr double kSecondsBound = 10.0;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// After a bad chunk, resynchronisation hashes each candidate chunk. Here a
// candidate header ('SEGM', 512 KiB) starts every 8 bytes for 1 MiB: every
// candidate in the first half fits in the file, so each was read and hashed
// (2^16 x 512 KiB): 12 s for `ultron info`, quadratic in the size. Found by
// reading the resync loop (fuzzing builds skip checksums, so the fuzzers take
// the first candidate and never see this).
TEST(ContainerRobustness, CandidatesEveryFewBytesDoNotMakeResyncQuadratic) {
  const test::TestFile f = test::make_file();
  const uint64_t prefix_end = f.index[0].offset;  // signature, stream header, metadata
  std::vector<uint8_t> bytes(f.bytes.begin(), f.bytes.begin() + static_cast<ptrdiff_t>(prefix_end));
  bytes.insert(bytes.end(), 16, 0xff);  // a bad chunk header: resync starts here
  const uint32_t claimed = 512 * 1024;
  for (size_t i = 0; i < (1u << 20) / 8; ++i) {
    const uint8_t unit[8] = {uint8_t(claimed), uint8_t(claimed >> 8), uint8_t(claimed >> 16), uint8_t(claimed >> 24),
                             'S', 'E', 'G', 'M'};
    bytes.insert(bytes.end(), unit, unit + 8);
  }
  for (OpenMode mode : {OpenMode::kFast, OpenMode::kVerify}) {
    const auto start = std::chrono::steady_clock::now();
    auto r = UltReader::open_bytes(bytes, {}, mode);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_TRUE((*r)->segments().empty());
    EXPECT_FALSE((*r)->problems().empty());
    EXPECT_LT(seconds_since(start), kSecondsBound);
  }
  const auto start = std::chrono::steady_clock::now();
  Demuxer d;
  ASSERT_TRUE(d.feed(bytes.data(), bytes.size()).ok());
  (void)d.finish();
  size_t segments = 0, errors = 0;
  while (auto e = d.next()) {
    segments += e->kind == Demuxer::Event::Kind::kSegment;
    errors += e->kind == Demuxer::Event::Kind::kError;
  }
  EXPECT_EQ(segments, 0u);
  EXPECT_GE(errors, 1u);
  EXPECT_LT(seconds_since(start), kSecondsBound);
}

// Crafted runs of candidates, each ended by a small valid chunk and a bad
// header, start one resynchronisation after another. Bounded per resync, each
// run of 2 KiB bought another 2^30 bytes of hashing (64 runs: 64 GiB); the
// bound is for the whole stream.
TEST(ContainerRobustness, ManyResyncsShareOneBound) {
  const test::TestFile f = test::make_file();
  const uint64_t prefix_end = f.index[0].offset;
  const std::vector<uint8_t> valid = test::slice(f.bytes, f.index[0].offset, f.index[0].size);
  std::vector<uint8_t> bytes(f.bytes.begin(), f.bytes.begin() + static_cast<ptrdiff_t>(prefix_end));
  const uint32_t claimed = 4 << 20;
  for (int run = 0; run < 64; ++run) {
    bytes.insert(bytes.end(), 16, 0xff);  // a bad chunk header: a resync starts here
    for (size_t i = 0; i < 2048 / 8; ++i) {
      const uint8_t unit[8] = {uint8_t(claimed), uint8_t(claimed >> 8), uint8_t(claimed >> 16),
                               uint8_t(claimed >> 24), 'S', 'E', 'G', 'M'};
      bytes.insert(bytes.end(), unit, unit + 8);
    }
    bytes.insert(bytes.end(), valid.begin(), valid.end());  // found: the next bad header starts a new resync
  }
  bytes.resize(bytes.size() + claimed + 4096, 0);  // room for every candidate to fit
  const auto start = std::chrono::steady_clock::now();
  auto r = UltReader::open_bytes(bytes, {}, OpenMode::kFast);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_FALSE((*r)->problems().empty());
  Demuxer d;
  ASSERT_TRUE(d.feed(bytes.data(), bytes.size()).ok());
  (void)d.finish();
  while (d.next()) {
  }
  EXPECT_LT(seconds_since(start), kSecondsBound);
}

// The bound never costs a real chunk: after garbage, a large valid segment is
// found as before.
TEST(ContainerRobustness, ResyncStillFindsALargeChunkAfterGarbage) {
  test::FileSpec spec;
  spec.segments = 3;
  spec.payload = {40, 3 << 20, 40};  // a 3 MiB segment in the middle
  const test::TestFile f = test::make_file(spec);
  const std::vector<uint8_t> damaged = test::with_garbage(f.bytes, f.index[1].offset, 5000);
  auto r = UltReader::open_bytes(damaged, {}, OpenMode::kVerify);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ((*r)->segments().size(), 3u);
  EXPECT_TRUE((*r)->read_segment(1).ok());
  Demuxer d;
  ASSERT_TRUE(d.feed(damaged.data(), damaged.size()).ok());
  ASSERT_TRUE(d.finish().ok());
  size_t segments = 0;
  while (auto e = d.next()) segments += e->kind == Demuxer::Event::Kind::kSegment;
  EXPECT_EQ(segments, 3u);
}

}  // namespace
}  // namespace ultron
