// A damaged payload is an error, never a crash or a wrong-sized result.
#include <gtest/gtest.h>

#include <random>

#include "ultron/codec.h"
#include "ultron/sample.h"

namespace ultron {
namespace {

EncodedSegment sample_segment(size_t frames, double detail = 0.05) {
  SampleOptions o;
  o.detail = detail;
  std::vector<Mesh> meshes;
  for (size_t i = 0; i < frames; ++i) meshes.push_back(make_sample_frame(o, i));
  std::vector<const Mesh*> p;
  for (const Mesh& m : meshes) p.push_back(&m);
  auto e = encode_segment(p, CodecOptions{});
  EXPECT_TRUE(e.ok()) << e.status().message();
  return std::move(*e);
}

TEST(SegmentErrors, EveryTruncationFailsCleanly) {
  EncodedSegment e = sample_segment(4);
  ASSERT_TRUE(decode_segment(e.payload.data(), e.payload.size(), 4).ok());
  for (size_t n = 0; n < e.payload.size(); ++n) {
    auto d = decode_segment(e.payload.data(), n, 4);
    ASSERT_FALSE(d.ok()) << "accepted a payload cut at byte " << n << " of " << e.payload.size();
  }
}

TEST(SegmentErrors, TrailingBytesAndWrongFrameCount) {
  EncodedSegment e = sample_segment(3);
  std::vector<uint8_t> longer = e.payload;
  longer.push_back(0);
  auto d = decode_segment(longer.data(), longer.size(), 3);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), ErrorCode::kTrailingBytes);
  auto wrong = decode_segment(e.payload.data(), e.payload.size(), 4);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("the container says 4"), std::string::npos);
}

TEST(SegmentErrors, BadHeaderFields) {
  EncodedSegment e = sample_segment(2);
  std::vector<uint8_t> b = e.payload;
  for (uint8_t older : {1, 2, 3}) {  // older encoders' payloads: no longer read
    b[0] = older;
    auto d = decode_segment(b.data(), b.size(), 2);
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.status().code(), ErrorCode::kUnsupported);
  }
  b = e.payload;
  b[1] |= 0x80;  // reserved flag
  EXPECT_NE(decode_segment(b.data(), b.size(), 2).status().message().find("reserved"), std::string::npos);
  b = e.payload;
  b[4] = 40;  // grid bits
  EXPECT_NE(decode_segment(b.data(), b.size(), 2).status().message().find("grid bits"), std::string::npos);
}

// Decodes `trials` copies of the payload, each damaged by damage(trial,
// bytes): damage that decodes must still give well-formed frames. Returns
// how many copies were rejected.
template <class Damage>
int rejected_copies(const EncodedSegment& e, size_t frames, int trials, Damage&& damage) {
  int rejected = 0;
  for (int trial = 0; trial < trials; ++trial) {
    std::vector<uint8_t> b = e.payload;
    damage(trial, b);
    auto d = decode_segment(b.data(), b.size(), frames);
    if (!d.ok()) {
      ++rejected;
      continue;
    }
    EXPECT_EQ(d->size(), frames);
    for (const Mesh& m : *d) EXPECT_TRUE(validate_mesh(m).ok());
  }
  return rejected;
}

TEST(SegmentErrors, RandomDamageNeverCrashes) {
  EncodedSegment e = sample_segment(4);
  std::mt19937 rng(11);
  EXPECT_GT(rejected_copies(e, 4, 300,
                            [&](int trial, std::vector<uint8_t>& b) {
                              for (int k = 0; k < 1 + trial % 4; ++k)
                                b[rng() % b.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
                            }),
            0);
}

// From 1024 vertices a second thread follows the decoding of each frame
// (position_predictor.h). Cutting the payload fails in the parser, before
// any frame: flipped bits in the position stream are what stop a frame
// part-way (an off-grid value), with the second thread waiting on it
// (PositionPredictor's own tests stop it directly).
TEST(SegmentErrors, BitFlipsAboveTheThreadedSizeFailCleanly) {
  EncodedSegment e = sample_segment(4, 0.5);
  auto whole = decode_segment(e.payload.data(), e.payload.size(), 4);
  ASSERT_TRUE(whole.ok()) << whole.status().message();
  ASSERT_GE((*whole)[0].vertex_count(), 1024u);
  std::mt19937 rng(5);
  EXPECT_GT(rejected_copies(e, 4, 100,
                            [&](int, std::vector<uint8_t>& b) {
                              b[b.size() / 2 + rng() % (b.size() / 2)] ^= static_cast<uint8_t>(1u << (rng() % 8));
                            }),
            0);
}

}  // namespace
}  // namespace ultron
