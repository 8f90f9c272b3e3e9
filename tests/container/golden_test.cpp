// Golden files pin format version 1 byte for byte (like zstd's golden
// frames): the writer must still produce them and every reader must still
// read them. They are described field by field in format-spec/ult.md.
// ULTRON_UPDATE_GOLDEN=1 rewrites them; do that only with a new format version.
#include <gtest/gtest.h>

#include <cstdlib>

#include "ult_test_util.h"

namespace ultron {
namespace {

const std::string kDir = std::string(ULTRON_TEST_DIR) + "/golden/";

std::vector<uint8_t> bytes_of(const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); }

StreamHeader golden_header() {
  StreamHeader h;
  h.timebase_num = 1;
  h.timebase_den = 1000;  // milliseconds
  h.codec_id = make_fourcc('D', 'E', 'M', 'O');
  h.codec_version = 1;
  h.attributes = kAttributeNormals;
  h.codec_config = bytes_of("cfg");
  return h;
}

// Three segments at a variable frame rate: 30 fps, then a pause.
std::vector<SegmentPacket> golden_segments() {
  std::vector<SegmentPacket> s(3);
  s[0].info = {0, 0, {0, 33, 67}};
  s[0].payload = bytes_of("seg0");
  s[1].info = {1, 3, {100, 133}};
  s[1].payload = bytes_of("seg1!");
  s[2].info = {2, 5, {300}};
  return s;
}

std::vector<uint8_t> write_golden() {
  MemoryByteSink sink;
  auto w = UltWriter::create(sink, golden_header());
  EXPECT_TRUE(w.ok());
  EXPECT_TRUE((*w)->write_metadata(R"({"source":"golden"})").ok());
  for (const SegmentPacket& p : golden_segments()) EXPECT_TRUE((*w)->write_segment(p).ok());
  EXPECT_TRUE((*w)->close().ok());
  return sink.bytes;
}

bool updating() { return std::getenv("ULTRON_UPDATE_GOLDEN") != nullptr; }

std::vector<uint8_t> golden(const std::string& name, const std::vector<uint8_t>& produced) {
  if (updating()) test::write_file(kDir + name, produced);
  return test::read_file(kDir + name);
}

TEST(Golden, WriterStillProducesVersion1) {
  const std::vector<uint8_t> produced = write_golden();
  const std::vector<uint8_t> pinned = golden("v1_basic.ult", produced);
  ASSERT_EQ(pinned.size(), 438u) << "missing or changed " << kDir << "v1_basic.ult";
  EXPECT_EQ(produced, pinned);
}

TEST(Golden, Version1FieldsAtTheirPlaces) {
  const std::vector<uint8_t> b = test::read_file(kDir + "v1_basic.ult");
  ASSERT_EQ(b.size(), 438u);
  const std::vector<uint8_t> signature = {0x89, 'U', 'L', 'T', '\r', '\n', 0x1a, '\n'};
  EXPECT_EQ(test::slice(b, 0, 8), signature);
  EXPECT_EQ(test::slice(b, 8, 8), (std::vector<uint8_t>{35, 0, 0, 0, 'S', 'H', 'D', 'R'}));
  EXPECT_EQ(test::slice(b, 16, 4), (std::vector<uint8_t>{1, 0, 0, 0}));  // version 1.0
  EXPECT_EQ(test::slice(b, 59, 8), (std::vector<uint8_t>{19, 0, 0, 0, 'm', 'e', 't', 'a'}));
  EXPECT_EQ(test::slice(b, 94, 8), (std::vector<uint8_t>{38, 0, 0, 0, 'S', 'E', 'G', 'M'}));
  EXPECT_EQ(test::slice(b, 134, 2), (std::vector<uint8_t>{33, 34}));  // timestamp deltas
  EXPECT_EQ(test::slice(b, b.size() - 32, 8), (std::vector<uint8_t>{16, 0, 0, 0, 'f', 'o', 'o', 't'}));
  EXPECT_EQ(test::slice(b, b.size() - 16, 8), bytes_of("ULT-FOOT"));
}

TEST(Golden, ReaderReadsVersion1) {
  for (OpenMode mode : {OpenMode::kFast, OpenMode::kVerify}) {
    auto r = UltReader::open_file(kDir + "v1_basic.ult", {}, mode);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_TRUE((*r)->has_footer());
    EXPECT_TRUE((*r)->problems().empty());
    EXPECT_EQ((*r)->header(), golden_header());
    EXPECT_EQ((*r)->metadata(), std::vector<std::string>{R"({"source":"golden"})"});
    const std::vector<IndexEntry> expected = {{0, 94, 54, 0, 3, 0}, {1, 148, 54, 3, 2, 100}, {2, 202, 48, 5, 1, 300}};
    EXPECT_EQ((*r)->segments(), expected);
    EXPECT_EQ((*r)->total_frames(), 6u);
    const std::vector<SegmentPacket> segments = golden_segments();
    for (size_t i = 0; i < 3; ++i) {
      auto p = (*r)->read_segment(i);
      ASSERT_TRUE(p.ok());
      EXPECT_EQ(p->info, segments[i].info);
      EXPECT_EQ(p->payload, segments[i].payload);
    }
  }
}

TEST(Golden, DemuxerReadsVersion1) {
  const auto events = test::demux_events(test::read_file(kDir + "v1_basic.ult"), {1});
  const std::vector<std::string> expected_prefix = {"@8 header DEMO", R"(@59 metadata {"source":"golden"})"};
  ASSERT_EQ(events.size(), 2 + 3 + 2 + 1u);
  EXPECT_EQ(std::vector<std::string>(events.begin(), events.begin() + 2), expected_prefix);
  EXPECT_EQ(events[2].rfind("@94 segment 0 frames 0 33 67 payload 4", 0), 0u) << events[2];
  EXPECT_EQ(events[4].rfind("@202 segment 2 frames 300 payload 0", 0), 0u) << events[4];
  EXPECT_EQ(events[5], "@250 index of 3");
  EXPECT_EQ(events[6], "@406 end");
  EXPECT_EQ(events[7], "status ok ");
}

// A cut keeps the prefix and the chunks and writes its own index: pinned too.
TEST(Golden, SpliceOfVersion1) {
  auto r = UltReader::open_file(kDir + "v1_basic.ult");
  ASSERT_TRUE(r.ok());
  auto cut = splice_segments(**r, 1, 2);
  ASSERT_TRUE(cut.ok());
  const std::vector<uint8_t> pinned = golden("v1_cut_1_2.ult", *cut);
  ASSERT_EQ(pinned.size(), 340u);
  EXPECT_EQ(*cut, pinned);
}

// The file as a crashed or live writer leaves it: everything before the index.
TEST(Golden, PrefixWithoutIndexReadsByScanning) {
  const std::vector<uint8_t> b = test::read_file(kDir + "v1_basic.ult");
  ASSERT_EQ(b.size(), 438u);
  auto r = UltReader::open_bytes(test::slice(b, 0, 250));
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE((*r)->has_footer());
  EXPECT_TRUE((*r)->problems().empty());
  EXPECT_EQ((*r)->segments().size(), 3u);
}

}  // namespace
}  // namespace ultron
