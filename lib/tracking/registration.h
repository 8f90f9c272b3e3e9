// Non-rigid registration of a key frame onto a target surface through its
// deformation graph: Gauss-Newton on the node transforms with a data term
// in both directions (key samples to their closest points on the target, and
// target samples to theirs on the deformed key; point-to-plane, pairs
// rejected by distance and normal angle), a smoothness term (neighbouring nodes agree on
// where each other go) and a matching term (stay near the motion-predicted
// positions) whose weight fades out while the stiffness goes from high to
// low. Node transforms are rotations (updated through the exponential map)
// plus translations: six unknowns per node.
#pragma once

#include <memory>
#include <vector>

#include "deformation_graph.h"
#include "fan_search.h"
#include "surface_walk.h"
#include "ultron/metrics.h"

namespace ultron::tracking {

struct RegistrationOptions {
  int iterations = 8;            // closest points are recomputed every iteration
  size_t max_samples = 5000;     // vertices in the data term (evenly strided)
  double smooth_start = 50, smooth_end = 1;    // relative to the data term
  double prior_start = 1, prior_end = 0.01;
  double point_to_point = 0.1;   // share of point-to-point in the data term
  double reject_start = 3, reject_end = 1;  // pair distance limit, in node spacings
  double reject_normal_cos = 0.3;
  // Weight of the frame-to-key pairs against the key-to-frame ones (0: none).
  double frame_pairs = 1.0;
};

// The target frame, prepared once: its surface query, a walk over its
// triangles (for searches that start next to their answer), a kd-tree over
// its vertices (a start for the searches that have none) and its normals.
struct Target {
  const Mesh* mesh = nullptr;
  const SurfaceQuery* surface = nullptr;
  std::shared_ptr<const SurfaceWalk> walk;
  std::shared_ptr<const VertexFans> fans;
  std::shared_ptr<const FanSearch> near_vertices;
  std::vector<std::array<double, 3>> triangle_normals;
  std::vector<std::array<double, 3>> vertex_normals;  // area-weighted
  double diagonal = 0;
  double mean_edge_length = 0;  // of its triangles (surface_walk.h: a walk's reach)
};
Target make_target(const Mesh& mesh, const SurfaceQuery& surface);
// The same with the surface query built here, without CGAL's search tree
// for unhinted queries (near_vertices gives them a start instead): the
// triangle tree on one core, the rest on the other. On tvm-basketball
// frames CGAL's search tree took 12 of the query's 26 ms, the kd-tree over
// the vertices 4-7 ms.
Result<Target> build_target(const Mesh& mesh, std::unique_ptr<SurfaceQuery>* surface);

// The closest point on the target to p with no start known: the tree's
// search, started from the best point on the triangles around p's nearest
// target vertices.
SurfaceQuery::Hit closest_anywhere(const Target& target, const double p[3]);

// The frame's normal at a closest point: the hit triangle's corner normals
// blended by the point's barycentric weights. A point on an edge or at a
// corner gets the same normal from every triangle there, so which of them a
// search names (a tie, broken by rounding) does not matter.
std::array<double, 3> normal_at(const Target& target, const SurfaceQuery::Hit& hit);

// A search hint on triangle t of `triangles` (its first corner), for
// positions in float (a Mesh's) or double (a deformed key's), 3 per vertex.
template <class Positions>
SurfaceQuery::Hit hint_on(const Positions& positions, const std::vector<uint32_t>& triangles, uint32_t t) {
  SurfaceQuery::Hit h;
  const size_t a = 3 * size_t(triangles[3 * size_t(t)]);
  h.point = {positions[a], positions[a + 1], positions[a + 2]};
  h.triangle = t;
  h.squared_distance = 0;
  return h;
}

// The closest point on the target to p, for a search that starts next to
// its answer: walked from triangle `start` and taken within kWalkReach of the
// target's mean edge length; else the tree's, started from `hint` or, without
// one, from `start`'s first corner (no start: the tree alone).
SurfaceQuery::Hit closest_near(const Target& target, const double p[3], uint32_t start,
                               const SurfaceQuery::Hit* hint = nullptr);

struct RegistrationResult {
  std::vector<double> positions;  // deformed key vertices (3 per vertex)
  int iterations = 0;
  double data_rms = 0;            // of accepted pairs, last iteration
  size_t pairs = 0;
  std::vector<SurfaceQuery::Hit> hits;   // last closest points of the samples
  std::vector<uint32_t> samples;          // which vertices were samples
};

class Registrar {
 public:
  Registrar(const Mesh& key, const DeformationGraph& graph, RegistrationOptions options);
  ~Registrar();
  // transforms: in = warm start (e.g. the previous frame's), out = solution.
  // prior: predicted vertex positions (3 per vertex) or null. Not const: the
  // normal matrix's pattern and its analysis are kept for the next solve.
  RegistrationResult solve(const Target& target, std::vector<NodeTransform>& transforms,
                           const std::vector<double>* prior);
  // The key vertices of the data term (RegistrationResult::hits follow this order).
  const std::vector<uint32_t>& samples() const;
  // A walk over the key's triangles (for searches on the key as deformed).
  const SurfaceWalk& key_walk() const;
  // The normal matrix's pattern: the node pairs (j <= k) whose 6x6 block
  // can be non-zero (they share a vertex or a graph edge).
  const std::vector<std::pair<uint32_t, uint32_t>>& normal_blocks() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ultron::tracking
