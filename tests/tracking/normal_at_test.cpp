// The frame's normal at a closest point (tracking/registration.h normal_at):
// blended from the hit triangle's corners, so a tie between the triangles at
// a shared edge or corner gives one normal whichever triangle is named.
#include <gtest/gtest.h>

#include <cmath>

#include "registration.h"

namespace ultron::tracking {
namespace {

// A roof: two triangles meeting at a ridge along the y axis, tilted 45
// degrees either way.
Mesh roof() {
  Mesh m;
  m.positions = {0, 0, 0, 0, 1, 0, -1, 0, -1, 1, 0, -1};
  m.triangles = {0, 2, 1, 0, 1, 3};
  return m;
}

TEST(NormalAt, IsTheSameFromBothTrianglesOnTheirSharedEdge) {
  const Mesh m = roof();
  auto q = SurfaceQuery::build(m);
  ASSERT_TRUE(q.ok());
  const Target t = make_target(m, **q);
  // Face normals differ by 90 degrees; on the ridge both triangles tie.
  const double faces = t.triangle_normals[0][0] * t.triangle_normals[1][0] +
                       t.triangle_normals[0][1] * t.triangle_normals[1][1] +
                       t.triangle_normals[0][2] * t.triangle_normals[1][2];
  EXPECT_NEAR(faces, 0.0, 1e-9);
  SurfaceQuery::Hit on_ridge{{0, 0.5, 0}, 0, 1.0};
  const auto n0 = normal_at(t, on_ridge);
  on_ridge.triangle = 1;
  const auto n1 = normal_at(t, on_ridge);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(n0[c], n1[c], 1e-12);
  // And it points straight up, half-way between the faces.
  EXPECT_NEAR(std::fabs(n0[2]), 1.0, 1e-9);
}

TEST(NormalAt, IsTheFaceNormalWhereAllCornersAgree) {
  Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  m.triangles = {0, 1, 2};
  auto q = SurfaceQuery::build(m);
  ASSERT_TRUE(q.ok());
  const Target t = make_target(m, **q);
  const SurfaceQuery::Hit inside{{0.25, 0.25, 0}, 0, 0.0};
  const auto n = normal_at(t, inside);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(n[c], t.triangle_normals[0][c], 1e-12);
}

}  // namespace
}  // namespace ultron::tracking
