// The byte-level rules of format-spec/ult.md that are easiest to check on
// hand-made chunks: the worked checksum, versions and reserved bits.
#include <gtest/gtest.h>

#include <limits>

#include "ult_test_util.h"
#include "ultron/checksum.h"

namespace ultron {
namespace {

using test::TestFile;

std::vector<uint8_t> signature() { return {0x89, 'U', 'L', 'T', '\r', '\n', 0x1a, '\n'}; }

// A stream header payload as §5 lays it out.
std::vector<uint8_t> shdr(uint16_t major, uint16_t minor, uint32_t flags, uint32_t attributes,
                          const std::vector<uint8_t>& tail = {}) {
  std::vector<uint8_t> p(32, 0);
  p[0] = static_cast<uint8_t>(major);
  p[2] = static_cast<uint8_t>(minor);
  test::put_u32(p, 4, flags);
  test::put_u32(p, 8, 1);
  test::put_u32(p, 12, 1000);
  test::put_u32(p, 16, make_fourcc('D', 'E', 'M', 'O'));
  test::put_u32(p, 24, attributes);
  p.insert(p.end(), tail.begin(), tail.end());
  return p;
}

std::vector<uint8_t> file(const std::vector<uint8_t>& shdr_payload,
                          const std::vector<std::vector<uint8_t>>& chunks = {}) {
  std::vector<uint8_t> b = signature();
  const std::vector<uint8_t> h = test::chunk("SHDR", shdr_payload);
  b.insert(b.end(), h.begin(), h.end());
  for (const auto& c : chunks) b.insert(b.end(), c.begin(), c.end());
  return b;
}

TEST(Format, ChecksumWorkedExampleOfTheSpec) {
  EXPECT_EQ(xxh3_64("", 0), 0x2d06800538d394c2ull);
  EXPECT_EQ(xxh3_64("meta{}", 6), 0xa4377a6bcc3dda50ull);
  const std::vector<uint8_t> expected = {0x02, 0,    0,    0,    'm',  'e',  't',  'a',  '{',
                                         '}',  0x50, 0xda, 0x3d, 0xcc, 0x6b, 0x7a, 0x37, 0xa4};
  EXPECT_EQ(test::chunk("meta", {'{', '}'}), expected);
  MemoryByteSink sink;
  auto w = UltWriter::create(sink, test::test_header());
  ASSERT_TRUE((*w)->write_metadata("{}").ok());
  EXPECT_EQ(test::slice(sink.bytes, sink.bytes.size() - 18, 18), expected);
}

TEST(Format, FourccNames) {
  EXPECT_EQ(make_fourcc('S', 'E', 'G', 'M'), 0x4d474553u);
  EXPECT_EQ(fourcc_name(0x4d474553u), "SEGM");
  EXPECT_EQ(fourcc_name(0), "0x00000000");
  EXPECT_EQ(fourcc_name(0x0a414141), "0x0a414141");
}

TEST(Format, AHandMadeMinimalFileReads) {
  auto r = UltReader::open_bytes(file(shdr(1, 0, 0, 0)), {}, OpenMode::kVerify);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE((*r)->segments().empty());
  EXPECT_TRUE((*r)->problems().empty());
  EXPECT_EQ((*r)->header().codec_id, make_fourcc('D', 'E', 'M', 'O'));
  EXPECT_EQ((*r)->header().timebase_den, 1000u);
}

TEST(Format, UnknownMajorVersionIsRefused) {
  auto r = UltReader::open_bytes(file(shdr(2, 3, 0, 0)));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), ErrorCode::kUnsupported);
  EXPECT_EQ(r.status().message(), "stream header at byte 8: format version 2.3 (this reader reads version 1.x)");
}

TEST(Format, ReservedBitsAreCheckedAccordingToTheMinorVersion) {
  auto corrupt_flags = UltReader::open_bytes(file(shdr(1, 0, 4, 0)));
  ASSERT_FALSE(corrupt_flags.ok());
  EXPECT_EQ(corrupt_flags.status().code(), ErrorCode::kCorrupt);
  EXPECT_EQ(corrupt_flags.status().message(), "stream header at byte 8: flags 4 uses reserved bits (must be zero)");
  auto newer_flags = UltReader::open_bytes(file(shdr(1, 1, 4, 0)));
  ASSERT_FALSE(newer_flags.ok());
  EXPECT_EQ(newer_flags.status().code(), ErrorCode::kUnsupported);
  auto attribute = UltReader::open_bytes(file(shdr(1, 0, 0, 1u << 9)));
  ASSERT_FALSE(attribute.ok());
  EXPECT_EQ(attribute.status().code(), ErrorCode::kCorrupt);
  EXPECT_NE(attribute.status().message().find("attributes 512 uses reserved bits"), std::string::npos);
}

TEST(Format, StreamHeaderExtensionsOfNewerMinorVersionsAreSkipped) {
  const std::vector<uint8_t> tail = {7, 7, 7};
  auto same = UltReader::open_bytes(file(shdr(1, 0, 0, 0, tail)));
  ASSERT_FALSE(same.ok());
  EXPECT_EQ(same.status().code(), ErrorCode::kTrailingBytes);
  EXPECT_EQ(same.status().message(), "stream header at byte 8: 3 unused byte(s) after byte 32");
  auto newer = UltReader::open_bytes(file(shdr(1, 2, 0, 0, tail)));
  ASSERT_TRUE(newer.ok()) << newer.status().message();
  EXPECT_EQ((*newer)->format_minor_version(), 2u);
}

TEST(Format, SegmentFlagsAreReserved) {
  const TestFile f = test::make_file();
  std::vector<uint8_t> b = test::slice(f.bytes, 0, f.data_end);
  test::put_u32(b, f.index[1].offset + 8 + 20, 1);
  test::reseal_chunk(b, f.index[1].offset);
  auto r = UltReader::open_bytes(b);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)->segments().size(), 3u);
  ASSERT_EQ((*r)->problems().size(), 1u);
  EXPECT_EQ((*r)->problems()[0].message, "segment 1 at byte " + std::to_string(f.index[1].offset) +
                                             ": flags 1 uses reserved bits (must be zero) (segment skipped)");
}

TEST(Format, TimestampsUseTheWholeSignedRange) {
  MemoryByteSink sink;
  auto w = UltWriter::create(sink, test::test_header());
  const int64_t lo = std::numeric_limits<int64_t>::min(), hi = std::numeric_limits<int64_t>::max();
  SegmentPacket p = test::test_segment(0, 0, 3, 4);
  p.info.timestamps = {lo, -1, hi};
  ASSERT_TRUE((*w)->write_segment(p).ok());
  auto r = UltReader::open_bytes(sink.bytes, {}, OpenMode::kVerify);
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE((*r)->problems().empty()) << (*r)->problems()[0].message;
  auto back = (*r)->read_segment(0);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->info.timestamps, p.info.timestamps);
  // Moving the first time up by one makes the last one overflow.
  std::vector<uint8_t> b = sink.bytes;
  const uint64_t first = (*r)->segments()[0].offset + 8 + 24;
  test::put_u64(b, first, static_cast<uint64_t>(lo + 1));
  test::reseal_chunk(b, (*r)->segments()[0].offset);
  auto bad = UltReader::open_bytes(b, {}, OpenMode::kVerify);
  ASSERT_TRUE(bad.ok());
  EXPECT_TRUE((*bad)->segments().empty());
  ASSERT_EQ((*bad)->problems().size(), 1u);
  EXPECT_NE((*bad)->problems()[0].message.find("timestamp of frame 2 overflows 64 bits"), std::string::npos)
      << (*bad)->problems()[0].message;
}

TEST(Format, NonMinimalVarintsAreRejected) {
  const TestFile f = test::make_file();
  // Segment 0 has 3 frames: its first delta (3007 = 0xbf 0x17) written as three bytes instead.
  std::vector<uint8_t> b = test::slice(f.bytes, 0, f.data_end);
  const uint64_t delta = f.index[0].offset + 8 + 32;
  ASSERT_EQ(b[delta], 0xbf);
  ASSERT_EQ(b[delta + 1], 0x17);
  b[delta + 1] = 0x97;
  b.insert(b.begin() + static_cast<ptrdiff_t>(delta + 2), 0x00);
  test::put_u32(b, f.index[0].offset, test::slice(b, f.index[0].offset, 4)[0] + 1);
  test::reseal_chunk(b, f.index[0].offset);
  auto r = UltReader::open_bytes(b, {}, OpenMode::kVerify);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)->segments().size(), 3u);
  ASSERT_FALSE((*r)->problems().empty());
  EXPECT_NE((*r)->problems()[0].message.find("timestamp delta of frame 1 is not minimally encoded"), std::string::npos)
      << (*r)->problems()[0].message;
}

}  // namespace
}  // namespace ultron
