// Key frames simplified onto their own vertices (lib/encoder/key_simplification.h).
#include "key_simplification.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <utility>

#include "draco_key_frame.h"
#include "ultron/codec.h"
#include "ultron/metrics.h"
#include "ultron/sample.h"

namespace ultron {
namespace {

Mesh sample_frame(SampleKind kind, size_t index, double detail) {
  SampleOptions o;
  o.kind = kind;
  o.detail = detail;
  return make_sample_frame(o, index);
}

// Attributes that name their vertex, so a kept vertex shows whose they are.
void add_attributes(Mesh* m) {
  const size_t n = m->vertex_count();
  m->color_channels = 3;
  for (size_t v = 0; v < n; ++v) {
    m->colors.push_back(uint8_t(v)), m->colors.push_back(uint8_t(v >> 8)), m->colors.push_back(uint8_t(v >> 16));
    m->uvs.push_back(float(v) / float(n)), m->uvs.push_back(float(n - v) / float(n));
    m->normals.push_back(0), m->normals.push_back(0), m->normals.push_back(1);
  }
}

// Simplification can close a small pocket into a zero-volume fin: two faces
// on the same three vertices, wound both ways, on an edge of four faces.
// Draco's Edgebreaker cannot keep one as it is: it decodes the pair wound
// alike, or maps a corner beside it to the neighbouring point, and the key
// fell back to Draco's sequential method (the varying sample's frames 3 and
// 10 at 1e-4, what --tolerance 0.0002 gives: 116 KB against 19 KB; frame 22
// at 7.5e-5: 151 KB against 20 KB). The fins go: no key keeps one, and each
// stays Edgebreaker-coded with its faces wound as they were.
TEST(KeySimplification, KeysKeepNoFinAndStayEdgebreakerCoded) {
  for (auto [index, bound] : {std::pair<size_t, double>{3, 1e-4}, {10, 1e-4}, {22, 7.5e-5}}) {
    const Mesh frame = sample_frame(SampleKind::kVarying, index, 1.0);
    const SimplifiedKey key = simplify_key(frame, bound);
    std::vector<std::array<uint32_t, 3>> faces;
    const std::vector<uint32_t>& t = key.mesh.triangles;
    for (size_t i = 0; i < t.size(); i += 3) faces.push_back({t[i], t[i + 1], t[i + 2]});
    std::sort(faces.begin(), faces.end());
    size_t fins = 0;
    for (const auto& f : faces)
      for (const std::array<uint32_t, 3>& r : {std::array<uint32_t, 3>{f[0], f[2], f[1]}, std::array<uint32_t, 3>{f[2], f[1], f[0]},
                                              std::array<uint32_t, 3>{f[1], f[0], f[2]}})
        fins += std::binary_search(faces.begin(), faces.end(), r);
    EXPECT_EQ(fins, 0u) << "frame " << index;
    auto e = encode_segment({&key.mesh}, CodecOptions{});
    ASSERT_TRUE(e.ok()) << e.status().message();
    auto drc = extract_key_frame(e->payload.data(), e->payload.size());
    ASSERT_TRUE(drc.ok()) << drc.status().message();
    ASSERT_GT(drc->size(), 8u);
    EXPECT_EQ((*drc)[8], 1) << "frame " << index << ": Draco's method byte, 1 Edgebreaker, 0 sequential";
    EXPECT_LT(e->payload.size(), 3 * key.mesh.vertex_count()) << "frame " << index;
    auto d = decode_segment(e->payload.data(), e->payload.size(), 1);
    ASSERT_TRUE(d.ok()) << d.status().message();
    std::vector<uint32_t> decoded_faces((*d)[0].triangles.size());
    for (size_t i = 0; i < decoded_faces.size(); ++i) decoded_faces[i] = e->source_vertex[(*d)[0].triangles[i]];
    EXPECT_TRUE(codec::same_faces_but_fin_windings(key.mesh.triangles, decoded_faces)) << "frame " << index;
  }
}

TEST(KeySimplification, KeepsFewerOfTheFramesOwnVerticesWithinTheBound) {
  Mesh frame = sample_frame(SampleKind::kVarying, 3, 0.5);
  add_attributes(&frame);
  const double bound = 0.001;
  const SimplifiedKey key = simplify_key(frame, bound);
  const Mesh& m = key.mesh;
  ASSERT_TRUE(validate_mesh(m).ok());
  EXPECT_LT(m.vertex_count(), frame.vertex_count() * 7 / 10);
  EXPECT_GT(m.triangle_count(), 0u);
  EXPECT_GT(key.error, 0.0);
  EXPECT_LE(key.error, bound);
  ASSERT_EQ(key.source_vertices.size(), m.vertex_count());
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const uint32_t s = key.source_vertices[v];
    ASSERT_LT(s, frame.vertex_count());
    if (v > 0) {
      EXPECT_LT(key.source_vertices[v - 1], s);  // frame order
    }
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(m.positions[3 * v + c], frame.positions[3 * s + c]);
      EXPECT_EQ(m.normals[3 * v + c], frame.normals[3 * s + c]);
      EXPECT_EQ(m.colors[3 * v + c], frame.colors[3 * s + c]);
    }
    EXPECT_EQ(m.uvs[2 * v], frame.uvs[2 * s]);
    EXPECT_EQ(m.uvs[2 * v + 1], frame.uvs[2 * s + 1]);
  }
  // Eval's metric: the simplified surface stays within the bound of the
  // frame's (RMS; the estimate is meshoptimizer's, so the worst point is
  // only held to a few times it).
  auto e = measure_frame_error(frame, m);
  ASSERT_TRUE(e.ok());
  const double diagonal = compute_bounds(frame).diagonal();
  EXPECT_LT(e->rms, bound * diagonal);
  EXPECT_LT(e->hausdorff, 4 * bound * diagonal);
}

TEST(KeySimplification, NoPieceOfTheFrameVanishes) {
  // A small separate tetrahedron (0.25% of the diagonal) collapses to
  // nothing within meshoptimizer's one-sided bound; its frame points would
  // then be a third of the diagonal from the key (measured without the
  // restoring: Hausdorff 1.50 of a 4.23 diagonal). It keeps its triangles.
  Mesh frame = sample_frame(SampleKind::kVarying, 3, 0.5);
  const Bounds b = compute_bounds(frame);
  const double size = 0.0025 * b.diagonal();
  const uint32_t n = static_cast<uint32_t>(frame.vertex_count());
  const double corner[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const auto& c : corner)
    for (int k = 0; k < 3; ++k) frame.positions.push_back(static_cast<float>(b.max[k] + 0.2 * b.diagonal() + size * c[k]));
  frame.triangles.insert(frame.triangles.end(), {n, n + 2, n + 1, n, n + 1, n + 3, n, n + 3, n + 2, n + 1, n + 2, n + 3});
  const double bound = 0.001;
  const SimplifiedKey key = simplify_key(frame, bound);
  EXPECT_LT(key.mesh.vertex_count(), frame.vertex_count() * 7 / 10);
  size_t tetrahedron = 0;
  for (uint32_t s : key.source_vertices) tetrahedron += s >= n;
  EXPECT_EQ(tetrahedron, 4u);
  auto e = measure_frame_error(frame, key.mesh);
  ASSERT_TRUE(e.ok());
  EXPECT_LT(e->hausdorff, 4 * bound * compute_bounds(frame).diagonal());
}

TEST(KeySimplification, CapturesOddsAndEndsStayValid) {
  // What captures carry: coincident copies of vertices, triangles with a
  // repeated corner, a zero-area sliver, a vertex no triangle uses, a stray
  // triangle far from the rest. The key stays a valid mesh of the frame's
  // own vertices, the unused one gone, the stray piece kept.
  Mesh frame = sample_frame(SampleKind::kVarying, 1, 0.3);
  const uint32_t n = static_cast<uint32_t>(frame.vertex_count());
  for (uint32_t v = 0; v < 3; ++v)
    for (int c = 0; c < 3; ++c) frame.positions.push_back(frame.positions[3 * v + c]);  // copies n..n+2
  frame.triangles.insert(frame.triangles.end(), {n, n + 1, n + 2, 0, 0, 1, 0, 1, 1});
  for (float x : {0.f, 1.f, 2.f}) frame.positions.insert(frame.positions.end(), {x, 0.f, 50.f});  // collinear
  frame.triangles.insert(frame.triangles.end(), {n + 3, n + 4, n + 5});
  frame.positions.insert(frame.positions.end(), {7.f, 7.f, 7.f});  // unused
  for (float x : {0.f, 1.f}) frame.positions.insert(frame.positions.end(), {x, 60.f, 0.f});
  frame.positions.insert(frame.positions.end(), {0.f, 61.f, 0.f});
  frame.triangles.insert(frame.triangles.end(), {n + 7, n + 8, n + 9});
  ASSERT_TRUE(validate_mesh(frame).ok());
  const SimplifiedKey key = simplify_key(frame, 0.002);
  ASSERT_TRUE(validate_mesh(key.mesh).ok());
  EXPECT_LT(key.mesh.vertex_count(), frame.vertex_count());
  size_t stray = 0;
  for (uint32_t s : key.source_vertices) {
    EXPECT_NE(s, n + 6);  // the unused vertex goes
    stray += s >= n + 7;
  }
  EXPECT_EQ(stray, 3u);
}

TEST(KeySimplification, NoBoundKeepsTheFrameWhole) {
  const Mesh frame = sample_frame(SampleKind::kConstant, 0, 0.2);
  const SimplifiedKey key = simplify_key(frame, 0);
  EXPECT_EQ(key.mesh.positions, frame.positions);
  EXPECT_EQ(key.mesh.triangles, frame.triangles);
  ASSERT_EQ(key.source_vertices.size(), frame.vertex_count());
  for (uint32_t v = 0; v < key.source_vertices.size(); ++v) EXPECT_EQ(key.source_vertices[v], v);
}

TEST(KeySimplification, LaterFramesOfTheConnectivityReduceToTheKeysVertices) {
  const Mesh frame0 = sample_frame(SampleKind::kConstant, 0, 0.3), frame5 = sample_frame(SampleKind::kConstant, 5, 0.3);
  const SimplifiedKey key = simplify_key(frame0, 0.002);
  ASSERT_LT(key.mesh.vertex_count(), frame0.vertex_count());
  const KeyReduction r{frame0.vertex_count(), frame0.triangles, key.source_vertices};
  ASSERT_TRUE(r.matches(frame5));
  EXPECT_FALSE(r.matches(key.mesh));
  EXPECT_FALSE(r.matches(sample_frame(SampleKind::kVarying, 5, 0.3)));
  const Mesh reduced = r.reduce(frame5, key.mesh);
  EXPECT_TRUE(same_connectivity(reduced, key.mesh));
  for (size_t v = 0; v < reduced.vertex_count(); ++v)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(reduced.positions[3 * v + c], frame5.positions[3 * key.source_vertices[v] + c]);
}

}  // namespace
}  // namespace ultron
