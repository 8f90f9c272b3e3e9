// Shared by the tests of the approximate closest-point searches (fan search,
// surface walk): the sample creature they search, and the checks every
// answer near its surface must pass against the exact tree's.
#pragma once

#include <gtest/gtest.h>

#include "ultron/metrics.h"
#include "ultron/sample.h"

namespace ultron::tracking {

inline Mesh sample_creature() {
  SampleOptions o;
  o.kind = SampleKind::kConstant;
  o.detail = 0.3;
  return make_sample_frame(o, 0);
}

// `hit` for query q is never closer than the tree's answer `exact`, its
// distance is its point's, and the point lies on the surface (`size`: the
// mesh's diagonal). Returns whether it is farther than `exact`.
inline bool expect_hit_on_surface(const SurfaceQuery& tree, const double q[3], const SurfaceQuery::Hit& hit,
                                  const SurfaceQuery::Hit& exact, double size) {
  EXPECT_GE(hit.squared_distance, exact.squared_distance * (1 - 1e-9));
  double d2 = 0;
  for (int c = 0; c < 3; ++c) d2 += (hit.point[c] - q[c]) * (hit.point[c] - q[c]);
  EXPECT_NEAR(d2, hit.squared_distance, 1e-12 * size * size);
  EXPECT_LT(tree.closest(hit.point.data()).squared_distance, 1e-18 * size * size);
  return hit.squared_distance > exact.squared_distance * (1 + 1e-9) + 1e-24;
}

}  // namespace ultron::tracking
