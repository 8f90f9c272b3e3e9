// The metric's frame-to-key direction without a tree over the deformed key
// (surface_transfer.h, frame_to_key_mse): walks from hinted triangles, a fan
// search for the rest. Its answers are points on the key's surface, so the
// mean may come out a little high and never low: the key-frame decision
// stays on the safe side.
#include <gtest/gtest.h>

#include <cmath>

#include "near_surface.h"
#include "surface_transfer.h"
#include "surface_walk.h"

namespace ultron::tracking {
namespace {

struct Case {
  Mesh key, frame;
  std::vector<double> deformed;   // the key as deformed (3 per vertex)
  std::vector<uint32_t> near;     // per frame vertex: a key vertex near it
  std::vector<uint32_t> vertex_triangle;
  double exact = 0;               // the tree's mean squared distance, every 3rd frame vertex
};

Case make_case() {
  Case c;
  c.key = sample_creature();
  SampleOptions o;
  o.kind = SampleKind::kConstant;
  o.detail = 0.3;
  c.frame = make_sample_frame(o, 2);  // moved on: same vertex numbering, other places
  const double edge = mean_edge_length(c.key.positions, c.key.triangles);
  // The key deformed part of the way towards the frame, off it by a smooth
  // ripple of a fraction of an edge.
  c.deformed.resize(c.key.positions.size());
  for (size_t v = 0; v < c.key.vertex_count(); ++v)
    for (int k = 0; k < 3; ++k) {
      const double a = c.key.positions[3 * v + k], b = c.frame.positions[3 * v + k];
      c.deformed[3 * v + k] = a + 0.8 * (b - a) + 0.3 * edge * std::sin(7.0 * a + k);
    }
  c.near.resize(c.frame.vertex_count());
  for (uint32_t v = 0; v < c.near.size(); ++v) c.near[v] = v;
  c.vertex_triangle.assign(c.key.vertex_count(), UINT32_MAX);
  for (uint32_t t = 0; t < c.key.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k)
      if (c.vertex_triangle[c.key.triangles[3 * t + k]] == UINT32_MAX) c.vertex_triangle[c.key.triangles[3 * t + k]] = t;
  Mesh as_float = c.key;
  for (size_t i = 0; i < c.deformed.size(); ++i) as_float.positions[i] = static_cast<float>(c.deformed[i]);
  auto tree = SurfaceQuery::build(as_float);
  EXPECT_TRUE(tree.ok());
  double sum = 0;
  size_t n = 0;
  for (size_t v = 0; v < c.frame.vertex_count(); v += 3) {
    const double q[3] = {c.frame.positions[3 * v], c.frame.positions[3 * v + 1], c.frame.positions[3 * v + 2]};
    sum += (*tree)->closest(q).squared_distance;
    ++n;
  }
  c.exact = sum / double(n);
  return c;
}

TEST(FrameToKeyMse, NeverBelowTheTreesMeanAndCloseToIt) {
  const Case c = make_case();
  ASSERT_GT(c.exact, 0);
  const SurfaceWalk walk(c.key.triangles, c.key.vertex_count());
  const double reach = kWalkReach * mean_edge_length(c.key.positions, c.key.triangles);
  // The tree here is over the float copy: allow its rounding.
  const double low = c.exact * (1 - 1e-5);

  const double walked = frame_to_key_mse(c.frame, walk, c.deformed, c.key.triangles, c.near, c.vertex_triangle, reach, 3);
  EXPECT_GE(walked, low);
  EXPECT_LE(walked, c.exact * 1.02);

  // No hints (and no reach): every vertex asks the fan search.
  const std::vector<uint32_t> none(c.frame.vertex_count(), UINT32_MAX);
  const double searched = frame_to_key_mse(c.frame, walk, c.deformed, c.key.triangles, none, c.vertex_triangle, reach, 3);
  EXPECT_GE(searched, low);
  EXPECT_LE(searched, c.exact * 1.05);
  const double no_reach = frame_to_key_mse(c.frame, walk, c.deformed, c.key.triangles, c.near, c.vertex_triangle, 0.0, 3);
  EXPECT_DOUBLE_EQ(no_reach, searched);
}

}  // namespace
}  // namespace ultron::tracking
