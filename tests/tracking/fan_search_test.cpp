// The fan search (tracking/fan_search.h) finds closest points on a mesh from
// its nearest vertices' triangles: checked against the exact AABB tree on the
// sample creature, on its fan lists, and on meshes it cannot search.
#include <gtest/gtest.h>

#include <cmath>

#include "fan_search.h"
#include "near_surface.h"

namespace ultron::tracking {
namespace {

TEST(VertexFans, ListEveryTriangleAtEachOfItsCornersAndSkipRepeatedCorners) {
  // Two triangles sharing the edge 1-2, and one with a repeated corner.
  const std::vector<uint32_t> triangles = {0, 1, 2, 2, 1, 3, 3, 3, 0};
  const VertexFans fans = vertex_fans(triangles, 5);
  ASSERT_EQ(fans.first.size(), 6u);
  auto fan = [&](uint32_t v) {
    return std::vector<uint32_t>(fans.triangles.begin() + fans.first[v], fans.triangles.begin() + fans.first[v + 1]);
  };
  EXPECT_EQ(fan(0), (std::vector<uint32_t>{0}));
  EXPECT_EQ(fan(1), (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(fan(2), (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(fan(3), (std::vector<uint32_t>{1}));
  EXPECT_TRUE(fan(4).empty());
}

// Points off the surface (each vertex moved along a fixed direction by a
// fraction of the mesh size): with enough nearest vertices the fan search
// finds the tree's distance, and each hit lies on the surface.
TEST(FanSearch, FindsTheExactTreesDistanceForPointsNearTheSurface) {
  const Mesh mesh = sample_creature();
  ASSERT_GT(mesh.vertex_count(), 500u);
  const std::vector<double> positions(mesh.positions.begin(), mesh.positions.end());
  const VertexFans fans = vertex_fans(mesh.triangles, mesh.vertex_count());
  auto tree = SurfaceQuery::build(mesh);
  ASSERT_TRUE(tree.ok());
  const double size = compute_bounds(mesh).diagonal();
  for (int nearest : {3, 8}) {
    const FanSearch search(fans, mesh.triangles, positions, nearest);
    size_t farther = 0, queries = 0;
    double fan_sum = 0, tree_sum = 0;
    for (size_t v = 0; v < mesh.vertex_count(); v += 7) {
      const double q[3] = {positions[3 * v] + 0.004 * size, positions[3 * v + 1] - 0.003 * size,
                           positions[3 * v + 2] + 0.002 * size};
      const SurfaceQuery::Hit fan = search.closest(q);
      const SurfaceQuery::Hit exact = (*tree)->closest(q);
      ASSERT_NE(fan.triangle, UINT32_MAX);
      // Never closer than the exact answer, and the point is where it says.
      farther += expect_hit_on_surface(**tree, q, fan, exact, size);
      fan_sum += fan.squared_distance;
      tree_sum += exact.squared_distance;
      ++queries;
    }
    // A few queries may find a farther triangle with 3 vertices, none
    // should be far off on average.
    EXPECT_LT(double(farther), 0.02 * queries) << nearest << " nearest vertices";
    EXPECT_LT(std::sqrt(fan_sum / tree_sum), 1.01) << nearest << " nearest vertices";
  }
}

TEST(FanSearch, ReportsNoHitWhenNoVertexHasATriangle) {
  const std::vector<uint32_t> triangles = {0, 0, 1};  // a repeated corner only
  const std::vector<double> positions = {0, 0, 0, 1, 0, 0};
  const VertexFans fans = vertex_fans(triangles, 2);
  const FanSearch search(fans, triangles, positions);
  const double q[3] = {0.5, 0.5, 0};
  const SurfaceQuery::Hit hit = search.closest(q);
  EXPECT_EQ(hit.triangle, UINT32_MAX);
  EXPECT_TRUE(std::isinf(hit.squared_distance));
}

TEST(FanSearch, SkipsTrianglesWhoseCornersAreCollinear) {
  // Triangle 0 is flat (its corners on the x axis), triangle 1 is not. The
  // query is 0.1 above the flat one's segment and farther from the other.
  const std::vector<uint32_t> triangles = {0, 1, 2, 0, 1, 3};
  const std::vector<double> positions = {0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0};
  const VertexFans fans = vertex_fans(triangles, 4);
  const FanSearch search(fans, triangles, positions);
  const double q[3] = {1.5, 0, 0.1};
  const SurfaceQuery::Hit hit = search.closest(q);
  EXPECT_EQ(hit.triangle, 1u);
  EXPECT_NEAR(hit.squared_distance, 0.25 + 0.01, 1e-12);
}

}  // namespace
}  // namespace ultron::tracking
