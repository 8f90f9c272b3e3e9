// The fold check (tracking/surface_transfer.h) judges each triangle against
// its key normal turned with the deformation graph's rotations: a part that
// turned over whole is not folded, a vertex pushed through its neighbours is.
#include <gtest/gtest.h>

#include <cmath>

#include "deformation_graph.h"
#include "surface_transfer.h"
#include "ultron/sample.h"

namespace ultron::tracking {
namespace {

Mesh key_mesh() {
  SampleOptions o;
  o.kind = SampleKind::kConstant;
  o.detail = 0.2;
  return make_sample_frame(o, 0);
}

// Every node turned by `angle` about the y axis through the origin.
std::vector<NodeTransform> all_turned(const DeformationGraph& g, double angle) {
  std::vector<NodeTransform> tr(g.size());
  const double c = std::cos(angle), s = std::sin(angle);
  for (uint32_t j = 0; j < g.size(); ++j) {
    tr[j].a = {c, 0, s, 0, 1, 0, -s, 0, c};
    // x -> R (x - g) + g + t equals R x when t = R g - g.
    const auto& p = g.nodes[j];
    const double rg[3] = {c * p[0] + s * p[2], p[1], -s * p[0] + c * p[2]};
    for (int m = 0; m < 3; ++m) tr[j].t[m] = rg[m] - p[m];
  }
  return tr;
}

// The sample's key turned over whole (half a turn): the graph, its
// transforms and the deformed positions.
struct TurnedOver {
  Mesh key = key_mesh();
  DeformationGraph g = build_deformation_graph(key, 40);
  std::vector<NodeTransform> transforms = all_turned(g, M_PI);
  std::vector<double> p;
  TurnedOver() { deform_vertices(g, transforms, key, &p); }
};

TEST(FoldCheck, APartTurnedOverWholeIsNotFolded) {
  TurnedOver scene;
  const Mesh& key = scene.key;
  const DeformationGraph& g = scene.g;
  size_t usable = 0;
  for (size_t t = 0; t < key.triangle_count(); ++t) {
    const uint32_t* f = &key.triangles[3 * t];
    usable += f[0] != f[1] && f[1] != f[2] && f[0] != f[2];
  }
  // Against the key's own normals (no rotation) most triangles face away.
  const std::vector<NodeTransform> still(g.size());
  EXPECT_GT(count_bad_triangles(key, turned_triangle_normals(g, still, key), scene.p), usable / 2);
  EXPECT_EQ(count_bad_triangles(key, turned_triangle_normals(g, scene.transforms, key), scene.p), 0u);
}

TEST(FoldCheck, AVertexPushedThroughItsNeighboursIsFolded) {
  TurnedOver scene;
  const Mesh& key = scene.key;
  std::vector<double>& p = scene.p;
  const auto turned = turned_triangle_normals(scene.g, scene.transforms, key);
  // Push vertex 0 through its fan: far along minus its turned normal.
  double n[3] = {0, 0, 0}, len = 0;
  for (size_t t = 0; t < key.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k)
      if (key.triangles[3 * t + k] == 0)
        for (int m = 0; m < 3; ++m) n[m] += turned[t][m];
  for (double x : n) len += x * x;
  len = std::sqrt(len);
  ASSERT_GT(len, 0);
  const double reach = 0.5 * compute_bounds(key).diagonal();
  for (int m = 0; m < 3; ++m) p[m] -= reach * n[m] / len;
  EXPECT_GT(count_bad_triangles(key, turned, p), 0u);
}

}  // namespace
}  // namespace ultron::tracking
