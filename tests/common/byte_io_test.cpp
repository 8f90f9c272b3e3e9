#include <gtest/gtest.h>

#include <limits>

#include "ultron/byte_io.h"
#include "ultron/checksum.h"

namespace ultron {
namespace {

TEST(ByteIo, RoundTripsEveryType) {
  std::vector<uint8_t> buf;
  ByteWriter w(buf);
  w.u8(0xab);
  w.u16(0xbeef);
  w.u32(0xdeadbeef);
  w.u64(0x0123456789abcdefull);
  w.i32(-5);
  w.i64(std::numeric_limits<int64_t>::min());
  w.f32(1.5f);
  w.f64(-2.25);
  w.varint(0);
  w.varint(127);
  w.varint(128);
  w.varint(std::numeric_limits<uint64_t>::max());
  w.svarint(-1);
  w.svarint(std::numeric_limits<int64_t>::min());
  w.svarint(std::numeric_limits<int64_t>::max());
  ByteReader r(buf.data(), buf.size());
  EXPECT_EQ(r.u8(), 0xab);
  EXPECT_EQ(r.u16(), 0xbeef);
  EXPECT_EQ(r.u32(), 0xdeadbeefu);
  EXPECT_EQ(r.u64(), 0x0123456789abcdefull);
  EXPECT_EQ(r.i32(), -5);
  EXPECT_EQ(r.i64(), std::numeric_limits<int64_t>::min());
  EXPECT_EQ(r.f32(), 1.5f);
  EXPECT_EQ(r.f64(), -2.25);
  EXPECT_EQ(r.varint(), 0u);
  EXPECT_EQ(r.varint(), 127u);
  EXPECT_EQ(r.varint(), 128u);
  EXPECT_EQ(r.varint(), std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(r.svarint(), -1);
  EXPECT_EQ(r.svarint(), std::numeric_limits<int64_t>::min());
  EXPECT_EQ(r.svarint(), std::numeric_limits<int64_t>::max());
  EXPECT_TRUE(r.finish().ok());
}

TEST(ByteIo, LittleEndianOnTheWire) {
  std::vector<uint8_t> buf;
  ByteWriter(buf).u32(0x04030201);
  EXPECT_EQ(buf, (std::vector<uint8_t>{1, 2, 3, 4}));
}

TEST(ByteIo, TruncationIsStickyAndReadsReturnZero) {
  const uint8_t data[3] = {1, 2, 3};
  ByteReader r(data, sizeof data, "header");
  EXPECT_EQ(r.u32(), 0u);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), ErrorCode::kTruncated);
  EXPECT_NE(r.status().message().find("header"), std::string::npos);
  EXPECT_EQ(r.u8(), 0u);  // still failed, no read past the end
  EXPECT_EQ(r.finish().code(), ErrorCode::kTruncated);
}

TEST(ByteIo, FinishRejectsTrailingBytes) {
  const uint8_t data[2] = {1, 2};
  ByteReader r(data, sizeof data);
  r.u8();
  Status s = r.finish();
  EXPECT_EQ(s.code(), ErrorCode::kTrailingBytes);
}

TEST(ByteIo, OverlongVarintIsCorrupt) {
  std::vector<uint8_t> data(11, 0xff);
  ByteReader r(data.data(), data.size());
  r.varint();
  EXPECT_EQ(r.status().code(), ErrorCode::kCorrupt);
  // Ten bytes whose last carries more than the one bit left over.
  std::vector<uint8_t> ten(9, 0xff);
  ten.push_back(0x02);
  ByteReader r2(ten.data(), ten.size());
  r2.varint();
  EXPECT_EQ(r2.status().code(), ErrorCode::kCorrupt);
}

TEST(ByteIo, CountIsBoundedByLimitAndByWhatIsLeft) {
  std::vector<uint8_t> data(100, 0);
  ByteReader r(data.data(), data.size());
  EXPECT_EQ(r.count(10, 1000, 8, "items"), 10u);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.count(13, 1000, 8, "items"), 0u);  // 104 bytes > 100 left
  EXPECT_EQ(r.status().code(), ErrorCode::kTruncated);
  ByteReader r2(data.data(), data.size());
  r2.count(2000, 1000, 0, "items");
  EXPECT_EQ(r2.status().code(), ErrorCode::kLimitExceeded);
}

TEST(Checksum, IncrementalEqualsOneShot) {
  std::vector<uint8_t> data(1000);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint8_t>(i * 7);
  Xxh3Hasher h;
  h.update(data.data(), 100);
  h.update(data.data() + 100, 900);
  EXPECT_EQ(h.digest(), xxh3_64(data.data(), data.size()));
  // XXH3-64 of the empty input, seed 0 (from the xxHash reference).
  EXPECT_EQ(xxh3_64(nullptr, 0), 0x2D06800538D394C2ull);
}

}  // namespace
}  // namespace ultron
