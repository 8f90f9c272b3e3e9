// weld_coincident_vertices: copies of a point become one vertex, nothing else changes.
#include <gtest/gtest.h>

#include "mesh/test_meshes.h"
#include "ultron/mesh.h"

namespace ultron {
namespace {

// The square's second triangle on copies of the shared corners (a seam, as a
// texture atlas leaves in a capture): 6 vertices for 4 points.
Mesh split_square() {
  Mesh m = test::square();  // 0 1 2, 0 2 3
  const uint32_t c0 = static_cast<uint32_t>(m.vertex_count()), c2 = c0 + 1;
  m.positions.insert(m.positions.end(), m.positions.begin() + 0, m.positions.begin() + 3);
  m.positions.insert(m.positions.end(), m.positions.begin() + 6, m.positions.begin() + 9);
  m.triangles[3] = c0;
  m.triangles[4] = c2;
  return m;
}

TEST(Weld, CopiesOfAPointBecomeTheFirstOfThem) {
  const Mesh original = test::square();
  const Mesh split = split_square();
  ASSERT_EQ(split.vertex_count(), 6u);
  const Mesh welded = weld_coincident_vertices(split);
  EXPECT_EQ(welded.positions, original.positions);
  EXPECT_EQ(welded.triangles, original.triangles);
}

TEST(Weld, DistinctAttributesKeepCopiesApart) {
  Mesh m = split_square();
  m.uvs.assign(2 * m.vertex_count(), 0.f);
  m.uvs[2 * 4] = 0.5f;  // the copy of vertex 0 has its own UV: a UV seam
  Mesh w = weld_coincident_vertices(m);
  EXPECT_EQ(w.vertex_count(), 5u);
  EXPECT_EQ(w.uvs.size(), 10u);
  EXPECT_EQ(w.uvs[8], 0.5f);
  EXPECT_EQ(w.triangles, (std::vector<uint32_t>{0, 1, 2, 4, 2, 3}));

  m.uvs.clear();
  m.color_channels = 3;
  m.colors.assign(3 * m.vertex_count(), 7);
  m.colors[3 * 5 + 1] = 8;  // the copy of vertex 2 has its own colour
  w = weld_coincident_vertices(m);
  EXPECT_EQ(w.vertex_count(), 5u);
  EXPECT_EQ(w.colors.size(), 15u);
  EXPECT_EQ(w.triangles, (std::vector<uint32_t>{0, 1, 2, 0, 4, 3}));

  m.colors.clear();
  m.color_channels = 0;
  m.normals.assign(3 * m.vertex_count(), 0.f);
  for (size_t v = 0; v < m.vertex_count(); ++v) m.normals[3 * v + 2] = 1.f;
  w = weld_coincident_vertices(m);
  EXPECT_EQ(w.vertex_count(), 4u);
  EXPECT_EQ(w.normals.size(), 12u);
}

TEST(Weld, NegativeZeroIsTheSamePoint) {
  Mesh m = split_square();
  ASSERT_EQ(m.positions[12], 0.f);
  m.positions[12] = -0.f;  // the copy of vertex 0 at x = -0
  EXPECT_EQ(weld_coincident_vertices(m).vertex_count(), 4u);
}

TEST(Weld, TrianglesLeftWithoutAreaAreDroppedAndUnusedVerticesStay) {
  Mesh m = test::square();
  // A sliver whose corners 4 and 5 are copies of 1: no triangle once welded.
  m.positions.insert(m.positions.end(), {1.f, 0.f, 0.f, 1.f, 0.f, 0.f, 5.f, 5.f, 5.f});
  m.triangles.insert(m.triangles.end(), {1, 4, 2, 4, 5, 1});
  ASSERT_TRUE(validate_mesh(m).ok());
  const Mesh w = weld_coincident_vertices(m);
  EXPECT_EQ(w.triangles, test::square().triangles);
  ASSERT_EQ(w.vertex_count(), 5u);  // the point at (5, 5, 5), on no triangle, is kept
  EXPECT_EQ(w.positions[12], 5.f);

  // Every triangle degenerate: no triangles, which validate_mesh refuses.
  Mesh flat;
  flat.positions = {0, 0, 0, 0, 0, 0, 1, 1, 1};
  flat.triangles = {0, 1, 2};
  EXPECT_FALSE(validate_mesh(weld_coincident_vertices(flat)).ok());
}

TEST(Weld, AMeshWithoutCopiesIsUnchanged) {
  const Mesh cube = test::cube_with_attributes();
  const Mesh w = weld_coincident_vertices(cube);
  EXPECT_EQ(w.positions, cube.positions);
  EXPECT_EQ(w.triangles, cube.triangles);
  EXPECT_EQ(w.normals, cube.normals);
  EXPECT_EQ(w.uvs, cube.uvs);
  EXPECT_EQ(w.colors, cube.colors);
}

}  // namespace
}  // namespace ultron
