// The segment codec on inputs the fuzzers found (fuzz/README.md): each test is
// the smallest form of one finding, so it stays fixed in every build (and
// under the sanitizers, in build-asan).
#include <gtest/gtest.h>

#include <chrono>

#include "mesh/test_meshes.h"
#include "segment_format.h"
#include "ultron/codec.h"
#include "ultron/sample.h"

namespace ultron {
namespace {

using test::pointers;

// Encodes `frames` as one segment, decodes it, and checks frames 1.. are
// exactly on the grid: each coordinate is dequantize(quantize(input)) of its
// point's source vertex.
void expect_exact_round_trip(const std::vector<Mesh>& frames, std::vector<Mesh>* decoded = nullptr,
                             const CodecOptions& options = CodecOptions{}) {
  auto e = encode_segment(pointers(frames), options);
  ASSERT_TRUE(e.ok()) << e.status().message();
  auto d = decode_segment(e->payload.data(), e->payload.size(), static_cast<uint32_t>(frames.size()));
  ASSERT_TRUE(d.ok()) << d.status().message();
  codec::SegmentHeader h;
  codec::SegmentSections s;
  ASSERT_TRUE(codec::parse_segment(e->payload.data(), e->payload.size(), &h, &s).ok());
  for (size_t f = 1; f < frames.size(); ++f) {
    for (size_t p = 0; p < e->source_vertex.size(); ++p) {
      for (int c = 0; c < 3; ++c) {
        const float want = frames[f].positions[3 * e->source_vertex[p] + c];
        ASSERT_EQ((*d)[f].positions[3 * p + c], h.grid.dequantize(h.grid.quantize(want, c), c)) << f << " " << p;
      }
    }
  }
  if (decoded) *decoded = std::move(*d);
}

// fuzz_roundtrip: a vertex that moves down to the bottom of the grid and
// stops is predicted below the grid; the predictor shifted that negative
// value left (undefined behaviour, reported by UBSan in build-asan).
TEST(CodecRobustness, PredictionBelowTheGridDecodesExactly) {
  std::vector<Mesh> frames;
  for (int t = 0; t < 6; ++t) {
    Mesh m = test::grid(3, 3);
    const float z = t < 4 ? 0.3f - 0.1f * t : 0.0f;
    for (size_t i = 0; i < m.vertex_count(); ++i) m.positions[3 * i + 2] = z;
    frames.push_back(std::move(m));
  }
  expect_exact_round_trip(frames);
}

// fuzz_roundtrip: --qt 30 made Draco allocate a 2^30-entry histogram, about
// 4 GB and tens of seconds whatever the mesh (fuzz/README.md, finding 7). UV
// bits are bounded by kMaxUvBits.
TEST(CodecRobustness, UvBitsAreBounded) {
  Mesh m = test::grid(4, 4);
  for (size_t i = 0; i < m.vertex_count(); ++i) m.uvs.insert(m.uvs.end(), {m.positions[3 * i], m.positions[3 * i + 1]});
  std::vector<Mesh> frames = {m};
  CodecOptions o;
  o.uv_bits = kMaxUvBits + 1;
  auto refused = encode_segment(pointers(frames), o);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().message(), "--qt must be in 1.." + std::to_string(kMaxUvBits));
  o.uv_bits = kMaxUvBits;
  const auto start = std::chrono::steady_clock::now();
  auto e = encode_segment(pointers(frames), o);
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  EXPECT_TRUE(decode_segment(e->payload.data(), e->payload.size(), 1).ok());
}

// fuzz_roundtrip: coincident vertices in a non-manifold fan defeat the
// Edgebreaker point map, and the sequential fallback then wrote a bitstream
// Draco could not read back ("Failed to decode geometry data"): its decoder
// refuses more than 3 points per face, which unreferenced vertices made.
TEST(CodecRobustness, CoincidentFanWithUnusedVerticesEncodes) {
  Mesh m;
  m.positions.assign(3 * 10, 0.f);
  m.triangles = {2, 1, 3, 0, 3, 2, 1, 3, 6};
  std::vector<Mesh> frames = {m, m};
  for (size_t i = 0; i < 10; ++i) frames[1].positions[3 * i] = 0.01f * i;  // the points move apart
  std::vector<Mesh> decoded;
  expect_exact_round_trip(frames, &decoded);
  ASSERT_EQ(decoded.size(), 2u);
  EXPECT_EQ(decoded[0].triangle_count(), 3u);
}

// fuzz_roundtrip: the corners of a zero-area triangle coincide, so neither
// their positions nor the faces tell the key frame's point map which is
// which, and a wrong guess passed the check: each corner came back with
// another corner's colour or UV. The check now compares the attributes
// Draco carries, and a wrong guess falls back to the order-keeping method.
TEST(CodecRobustness, CoincidentCornersKeepTheirOwnAttributes) {
  Mesh m;
  m.positions = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1};
  m.triangles = {2, 0, 1};
  m.color_channels = 3;
  m.colors = {110, 216, 14, 224, 253, 119, 43, 43, 43, 43, 43, 43};
  m.uvs = {0, 0, 1, 0, 0, 1, 0.5f, 0.5f};
  std::vector<Mesh> frames = {m};
  auto e = encode_segment(pointers(frames), CodecOptions{});
  ASSERT_TRUE(e.ok()) << e.status().message();
  auto d = decode_segment(e->payload.data(), e->payload.size(), 1);
  ASSERT_TRUE(d.ok()) << d.status().message();
  const Mesh& out = (*d)[0];
  ASSERT_EQ(out.color_channels, 3);
  for (size_t p = 0; p < e->source_vertex.size(); ++p) {
    const uint32_t v = e->source_vertex[p];
    for (int c = 0; c < 3; ++c) EXPECT_EQ(out.colors[3 * p + c], m.colors[3 * v + c]) << "point " << p;
    for (int c = 0; c < 2; ++c) EXPECT_NEAR(out.uvs[2 * p + c], m.uvs[2 * v + c], 1e-3) << "point " << p;
  }
}

// QA: at --qp 1-7 a mesh's vertices crowd into few grid cells and the point
// matcher could not tell them apart; the sequential fallback then made key
// frames 15-40 times draco_encoder's size (tvm-basketball's frame 0 at --qp 7:
// 249721 bytes against 16777; these frames at --qp 1: 10626 bytes for the
// segment against 672). Draco itself now says which point is which, and the
// key stays Edgebreaker's.
TEST(CodecRobustness, VerticesCrowdedIntoFewCellsKeepEdgebreakersKeyFrame) {
  SampleOptions sample;
  sample.detail = 0.1;
  std::vector<Mesh> frames;
  for (size_t t = 0; t < 3; ++t) frames.push_back(make_sample_frame(sample, t));
  CodecOptions options;
  options.position_bits = 1;
  auto e = encode_segment(pointers(frames), options);
  ASSERT_TRUE(e.ok()) << e.status().message();
  auto key = extract_key_frame(e->payload.data(), e->payload.size());
  ASSERT_TRUE(key.ok()) << key.status().message();
  // Draco's header: "DRACO", version (2 bytes), geometry type, then the method.
  ASSERT_GT(key->size(), 8u);
  EXPECT_EQ((*key)[8], 1) << "0: sequential, 1: Edgebreaker";
  expect_exact_round_trip(frames, nullptr, options);
}

}  // namespace
}  // namespace ultron
