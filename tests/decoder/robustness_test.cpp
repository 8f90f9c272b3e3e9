// StreamingDecoder on streams that end badly: what was complete before the
// problem comes out, at once.
#include <gtest/gtest.h>

#include "ultron/checksum.h"
#include "ultron/decoder.h"
#include "ultron/sample.h"

namespace ultron {
namespace {

// A .ult of `segments` segments of `frames` frames of the sample, in memory.
std::vector<uint8_t> sample_file(int segments, int frames, std::vector<size_t>* segment_offsets) {
  MemoryByteSink sink;
  StreamHeader h;
  h.codec_id = kSegmentCodecId;
  h.codec_version = kSegmentCodecVersion;
  h.codec_config = encode_codec_config(CodecOptions{});
  auto w = UltWriter::create(sink, h);
  EXPECT_TRUE(w.ok());
  SampleOptions o;
  o.detail = 0.05;
  for (int s = 0; s < segments; ++s) {
    std::vector<Mesh> meshes;
    std::vector<const Mesh*> p;
    for (int f = 0; f < frames; ++f) meshes.push_back(make_sample_frame(o, size_t(s * frames + f)));
    for (const Mesh& m : meshes) p.push_back(&m);
    auto e = encode_segment(p, CodecOptions{});
    EXPECT_TRUE(e.ok()) << e.status().message();
    SegmentPacket packet;
    packet.info.number = uint64_t(s);
    packet.info.first_frame = uint64_t(s * frames);
    for (int f = 0; f < frames; ++f) packet.info.timestamps.push_back(int64_t(s * frames + f) * 1000);
    packet.payload = e->payload;
    segment_offsets->push_back(sink.bytes.size());
    EXPECT_TRUE((*w)->write_segment(packet).ok());
  }
  EXPECT_TRUE((*w)->close().ok());
  return sink.bytes;
}

// An unknown critical chunk ("XBAD") with a valid checksum.
std::vector<uint8_t> critical_chunk() {
  std::vector<uint8_t> c = {5, 0, 0, 0, 'X', 'B', 'A', 'D', 'h', 'e', 'l', 'l', 'o'};
  const uint64_t sum = xxh3_64(c.data() + 4, 4 + 5);
  for (int k = 0; k < 8; ++k) c.push_back(static_cast<uint8_t>(sum >> (8 * k)));
  return c;
}

// A fatal error in the same feed() as complete segments: those segments'
// frames were held back until finish() (found by the CLI bad-input test:
// `ultron decode -i -` printed its error twice, and frames came out late).
TEST(DecoderRobustness, SegmentsBeforeAFatalChunkComeOutOfFeed) {
  std::vector<size_t> at;
  std::vector<uint8_t> bytes = sample_file(2, 3, &at);
  const std::vector<uint8_t> bad = critical_chunk();
  bytes.insert(bytes.begin() + static_cast<ptrdiff_t>(at[1]), bad.begin(), bad.end());
  StreamingDecoder d;
  const Status s = d.feed(bytes.data(), bytes.size());
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), ErrorCode::kUnsupported);
  EXPECT_EQ(s.message(), "chunk 'XBAD' at byte " + std::to_string(at[1]) +
                             ": unknown critical chunk (a later version of the format; it cannot be skipped)");
  size_t frames = 0;
  while (auto f = d.next_frame()) {
    EXPECT_EQ(f->segment, 0u);
    EXPECT_EQ(f->index, frames);
    ++frames;
  }
  EXPECT_EQ(frames, 3u);
  EXPECT_EQ(d.finish().message(), s.message());  // finish() repeats the fatal error
  EXPECT_FALSE(d.next_frame().has_value());
}

}  // namespace
}  // namespace ultron
