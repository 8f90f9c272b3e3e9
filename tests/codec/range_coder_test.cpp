#include <gtest/gtest.h>

#include <random>

#include "range_coder.h"
#include "residual_model.h"

namespace ultron::codec {
namespace {

TEST(RangeCoder, RoundTripsSkewedAndBypassBits) {
  std::mt19937 rng(7);
  std::vector<int> bits;
  std::vector<uint32_t> raw;
  for (int i = 0; i < 20000; ++i) bits.push_back(rng() % 100 < 3);  // very skewed: exercises carries
  for (int i = 0; i < 1000; ++i) raw.push_back(rng() & 0xFFFFF);
  std::vector<uint8_t> out;
  {
    RangeEncoder enc(out);
    AdaptiveBit model;
    for (size_t i = 0; i < bits.size(); ++i) {
      enc.encode(model, bits[i]);
      if (i % 20 == 0) {
        enc.encode_bits(raw[i / 20], 20);
      }
    }
    enc.finish();
  }
  RangeDecoder dec(out.data(), out.size());
  AdaptiveBit model;
  for (size_t i = 0; i < bits.size(); ++i) {
    ASSERT_EQ(dec.decode(model), bits[i]) << i;
    if (i % 20 == 0) {
      ASSERT_EQ(dec.decode_bits(20), raw[i / 20]) << i;
    }
  }
  EXPECT_FALSE(dec.overran());
  EXPECT_EQ(dec.unread(), 0u);
  // Skewed bits cost far less than a bit each.
  EXPECT_LT(out.size(), 20000 / 8 / 2 + 1000 * 20 / 8 + 16);
}

TEST(RangeCoder, TruncationIsDetected) {
  std::vector<uint8_t> out;
  RangeEncoder enc(out);
  AdaptiveBit m;
  for (int i = 0; i < 1000; ++i) enc.encode(m, i % 3 == 0);
  enc.finish();
  RangeDecoder dec(out.data(), out.size() - 3);
  AdaptiveBit m2;
  for (int i = 0; i < 1000; ++i) dec.decode(m2);
  EXPECT_TRUE(dec.overran());
}

TEST(ResidualModel, RoundTripsEveryMagnitude) {
  std::vector<int32_t> values = {0, 1, -1, 2, -2, 17, -18, 19, -20, 1000, -100000, (1 << 29), -(1 << 29)};
  std::mt19937 rng(3);
  for (int i = 0; i < 5000; ++i) values.push_back(static_cast<int32_t>(rng() % 41) - 20);
  std::vector<uint8_t> out;
  RangeEncoder enc(out);
  ResidualModel model;
  for (size_t i = 0; i < values.size(); ++i) model.encode(enc, values[i], int(i % kActivityContexts), int(i % kFractionContexts));
  enc.finish();
  RangeDecoder dec(out.data(), out.size());
  ResidualModel back;
  for (size_t i = 0; i < values.size(); ++i) {
    int32_t r;
    ASSERT_TRUE(back.decode(dec, int(i % kActivityContexts), int(i % kFractionContexts), &r));
    ASSERT_EQ(r, values[i]) << i;
  }
  EXPECT_EQ(dec.unread(), 0u);
}

TEST(ResidualModel, ActivityContextIsMonotone) {
  int last = 0;
  EXPECT_EQ(activity_context(0), 0);
  for (uint32_t a = 1; a < 100000; a = a * 5 / 4 + 1) {
    const int c = activity_context(a);
    EXPECT_GE(c, last);
    EXPECT_LT(c, kActivityContexts);
    last = c;
  }
  EXPECT_EQ(activity_context(UINT32_MAX), kActivityContexts - 1);
}

}  // namespace
}  // namespace ultron::codec
