// The surface walk (tracking/surface_walk.h) finds closest points by walking
// from a start triangle: exact on a single triangle in each of its regions,
// across corners and edges to the closest triangle, nearly always the tree's
// answer near the surface from a start one edge away, and a local answer (by
// design) where the closer surface is not connected.
#include <gtest/gtest.h>

#include <cmath>

#include "near_surface.h"
#include "surface_walk.h"

namespace ultron::tracking {
namespace {

TEST(SurfaceWalk, FindsTheClosestPointInEachRegionOfOneTriangle) {
  const std::vector<uint32_t> triangles = {0, 1, 2};
  const std::vector<double> p = {0, 0, 0, 2, 0, 0, 0, 2, 0};
  const SurfaceWalk walk(triangles, 3);
  struct Case {
    double q[3];
    double expected[3];
  } cases[] = {
      {{0.5, 0.5, 1}, {0.5, 0.5, 0}},    // inside
      {{-1, -1, 0.5}, {0, 0, 0}},        // corner 0
      {{3, -0.5, 0}, {2, 0, 0}},         // corner 1
      {{-0.2, 3, 0}, {0, 2, 0}},         // corner 2
      {{1, -1, 0}, {1, 0, 0}},           // edge 0-1
      {{-1, 1, 0.3}, {0, 1, 0}},         // edge 0-2
      {{2, 2, 0}, {1, 1, 0}},            // edge 1-2
  };
  for (const Case& c : cases) {
    const SurfaceQuery::Hit hit = walk.closest(p.data(), c.q, 0);
    EXPECT_EQ(hit.triangle, 0u);
    double d2 = 0;
    for (int m = 0; m < 3; ++m) {
      EXPECT_NEAR(hit.point[m], c.expected[m], 1e-12) << c.q[0] << " " << c.q[1] << " " << c.q[2];
      d2 += (c.q[m] - c.expected[m]) * (c.q[m] - c.expected[m]);
    }
    EXPECT_NEAR(hit.squared_distance, d2, 1e-12);
  }
}

TEST(SurfaceWalk, CrossesEdgesAndCornersToTheClosestTriangle) {
  // A fan of six triangles around vertex 0 on the plane z = 0, then a strip
  // leading away from it; the query lies over the strip's far end.
  std::vector<double> p = {0, 0, 0};
  std::vector<uint32_t> triangles;
  for (int k = 0; k < 6; ++k) {
    const double a = k * M_PI / 3;
    p.insert(p.end(), {std::cos(a), std::sin(a), 0});
  }
  for (uint32_t k = 0; k < 6; ++k) triangles.insert(triangles.end(), {0, 1 + k, 1 + (k + 1) % 6});
  // Strip off the edge 1-2 (vertices 1 at angle 0, 2 at 60 degrees).
  const uint32_t base = 7;
  for (int i = 1; i <= 4; ++i) {
    p.insert(p.end(), {1.0 + i, 0, 0});
    p.insert(p.end(), {0.5 + i, std::sin(M_PI / 3), 0});
  }
  uint32_t a = 1, b = 2;
  for (uint32_t i = 0; i < 4; ++i) {
    const uint32_t c = base + 2 * i, d = base + 2 * i + 1;
    triangles.insert(triangles.end(), {a, c, b});
    triangles.insert(triangles.end(), {b, c, d});
    a = c, b = d;
  }
  const SurfaceWalk walk(triangles, p.size() / 3);
  const double q[3] = {4.6, 0.4, 0.25};
  // From the far side of the fan: corners and edges on the way.
  const SurfaceQuery::Hit hit = walk.closest(p.data(), q, 3);
  EXPECT_NEAR(hit.squared_distance, 0.0625, 1e-12);
  EXPECT_NEAR(hit.point[0], 4.6, 1e-12);
  EXPECT_NEAR(hit.point[1], 0.4, 1e-12);
  EXPECT_GE(hit.triangle, 6u);
}

// Points near the sample creature's surface (a fifth of an edge off a
// vertex), each walked from a triangle one edge away from it: the answer is
// never closer than the tree's, lies where it says, and is the tree's for
// nearly all of them. float and double positions give the same answers.
TEST(SurfaceWalk, FindsTheTreesAnswerNearTheSurfaceFromANearbyStart) {
  const Mesh mesh = sample_creature();
  ASSERT_GT(mesh.vertex_count(), 500u);
  const std::vector<double> positions(mesh.positions.begin(), mesh.positions.end());
  const VertexFans fans = vertex_fans(mesh.triangles, mesh.vertex_count());
  auto tree = SurfaceQuery::build(mesh);
  ASSERT_TRUE(tree.ok());
  const SurfaceWalk walk(mesh.triangles, mesh.vertex_count());
  const double size = compute_bounds(mesh).diagonal();
  const double edge = mean_edge_length(mesh.positions, mesh.triangles);
  ASSERT_GT(edge, 0);
  size_t farther = 0, queries = 0;
  for (uint32_t v = 0; v < mesh.vertex_count(); v += 5) {
    // A triangle of one of v's neighbours that v is not a corner of.
    if (fans.first[v + 1] == fans.first[v]) continue;
    const uint32_t* around = &mesh.triangles[3 * size_t(fans.triangles[fans.first[v]])];
    const uint32_t neighbour = around[0] != v ? around[0] : around[1];
    uint32_t start = UINT32_MAX;
    for (uint32_t k = fans.first[neighbour]; k < fans.first[neighbour + 1] && start == UINT32_MAX; ++k) {
      const uint32_t* f = &mesh.triangles[3 * size_t(fans.triangles[k])];
      if (f[0] != v && f[1] != v && f[2] != v) start = fans.triangles[k];
    }
    if (start == UINT32_MAX) continue;
    const double q[3] = {positions[3 * v] + 0.2 * edge, positions[3 * v + 1] - 0.1 * edge,
                         positions[3 * v + 2] + 0.15 * edge};
    const SurfaceQuery::Hit hit = walk.closest(positions.data(), q, start);
    const SurfaceQuery::Hit in_float = walk.closest(mesh.positions.data(), q, start);
    const SurfaceQuery::Hit exact = (*tree)->closest(q);
    ASSERT_NE(hit.triangle, UINT32_MAX);
    EXPECT_EQ(in_float.triangle, hit.triangle);
    EXPECT_NEAR(in_float.squared_distance, hit.squared_distance, 1e-12 * size * size);
    farther += expect_hit_on_surface(**tree, q, hit, exact, size);
    ++queries;
  }
  ASSERT_GT(queries, 100u);
  EXPECT_LT(double(farther), 0.02 * queries);
}

TEST(SurfaceWalk, StaysOnItsOwnPieceOfADisconnectedSurface) {
  // Two unit squares, one at z = 0 and one at z = 0.1, not joined: from the
  // lower one the walk cannot reach the upper one, however close.
  const std::vector<double> p = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 0.1, 1, 0, 0.1, 1, 1, 0.1, 0, 1, 0.1};
  const std::vector<uint32_t> triangles = {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
  const SurfaceWalk walk(triangles, 8);
  const double q[3] = {0.5, 0.5, 0.12};
  const SurfaceQuery::Hit from_lower = walk.closest(p.data(), q, 0);
  const SurfaceQuery::Hit from_upper = walk.closest(p.data(), q, 2);
  EXPECT_LT(from_lower.triangle, 2u);
  EXPECT_NEAR(from_lower.squared_distance, 0.12 * 0.12, 1e-12);
  EXPECT_GE(from_upper.triangle, 2u);
  EXPECT_NEAR(from_upper.squared_distance, 0.02 * 0.02, 1e-12);
}

TEST(SurfaceWalk, ReportsNoHitFromAnUnusableStartAndWalksPastFlatTriangles) {
  // Triangle 0 repeats a corner, triangle 1 is flat (collinear corners),
  // triangles 2 and 3 are usable and share the edge 1-4.
  const std::vector<double> p = {0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0};
  const std::vector<uint32_t> triangles = {0, 0, 1, 0, 1, 2, 0, 1, 4, 1, 5, 4};
  const SurfaceWalk walk(triangles, 6);
  const double q[3] = {1.8, 0.9, 0.5};
  for (uint32_t unusable : {0u, 1u, 4u, 1000u}) {
    const SurfaceQuery::Hit hit = walk.closest(p.data(), q, unusable);
    EXPECT_EQ(hit.triangle, UINT32_MAX);
    EXPECT_TRUE(std::isinf(hit.squared_distance));
  }
  const SurfaceQuery::Hit hit = walk.closest(p.data(), q, 2);
  EXPECT_EQ(hit.triangle, 3u);
  EXPECT_NEAR(hit.squared_distance, 0.25, 1e-12);
}

TEST(SurfaceWalk, MeanEdgeLengthCountsEachTrianglesEdges) {
  const std::vector<float> p = {0, 0, 0, 3, 0, 0, 0, 4, 0};
  EXPECT_NEAR(mean_edge_length(p, {0, 1, 2}), 4.0, 1e-9);
  EXPECT_EQ(mean_edge_length(p, {}), 0.0);
}

}  // namespace
}  // namespace ultron::tracking
