// The segment codec on inputs the fuzzers found (fuzz/README.md): each test is
// the smallest form of one finding, so it stays fixed in every build (and
// under the sanitizers, in build-asan).
#include <gtest/gtest.h>

#include <chrono>

#include "mesh/test_meshes.h"
#include "segment_format.h"
#include "ultron/codec.h"

namespace ultron {
namespace {

std::vector<const Mesh*> pointers(const std::vector<Mesh>& frames) {
  std::vector<const Mesh*> p;
  for (const Mesh& m : frames) p.push_back(&m);
  return p;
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
  auto e = encode_segment(pointers(frames), CodecOptions{});
  ASSERT_TRUE(e.ok()) << e.status().message();
  auto d = decode_segment(e->payload.data(), e->payload.size(), 6);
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
}

}  // namespace
}  // namespace ultron
