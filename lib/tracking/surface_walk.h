// Closest points found by walking a mesh from a triangle known to be near,
// instead of searching a tree. The surface fit asks for 80k closest points a
// round on a 20.7k-vertex capture frame, each from last round's answer or a
// neighbour's: CGAL's AABB tree, even started from that answer, descends from
// its root and projects onto every triangle whose box the sphere meets.
//
// Each step moves to a closer triangle among those that share the current
// closest point's corner or edge (for a point inside the triangle, those
// across its three edges); the walk stops where none is closer: a local
// minimum of the distance over the surface. It is the tree's answer unless another part of
// the surface, not connected through closer points, comes nearer (a thin
// part's other side, a limb lying against the body, a piece of a capture
// that no triangle joins to the rest). Its answers near the surface are
// nearly always the tree's: on tvm-basketball frame 1, of the fit's walks that
// ended within a tenth of the mean edge length, 0.35% found a farther point
// than the tree (1% when a point inside a triangle ended the walk without a
// look across its edges; with that and no limit, 2.5%, some ten times
// farther). So callers ask the tree again beyond such a limit and use the
// walk where a nearby answer is as good (fitting, projection, registration's
// in-between iterations) or errs on the safe side: a walk's point is on the
// surface, never nearer than the closest point, so the key-frame metric's
// walks bound it from above, and the metric asks the tree wherever that
// bound is over the tolerance (closest_exactly, below).
#pragma once

#include <cstdint>
#include <vector>

#include "fan_search.h"
#include "ultron/metrics.h"

namespace ultron::tracking {

// The mean length of the triangles' edges (each edge once per triangle that
// has it; 0 for none): the scale of a walk's trusted reach.
double mean_edge_length(const std::vector<float>& positions, const std::vector<uint32_t>& triangles);

// A walk's answer is taken within this share of the mean edge length of the
// surface walked, a tree asked beyond (0.35% of the fit's walks were farther
// than the tree's).
constexpr double kWalkReach = 0.1;

class SurfaceWalk {
 public:
  // The triangles are kept by reference for the walk's lifetime.
  SurfaceWalk(const std::vector<uint32_t>& triangles, size_t vertex_count);

  // Walks from triangle `start` over `positions` (3 per vertex, the mesh as
  // it is now). squared_distance is +inf when the start is out of range, has
  // a repeated corner or no area (the caller then asks the tree).
  SurfaceQuery::Hit closest(const float* positions, const double query[3], uint32_t start) const;
  SurfaceQuery::Hit closest(const double* positions, const double query[3], uint32_t start) const;
  const VertexFans& fans() const { return fans_; }

 private:
  template <class Real>
  SurfaceQuery::Hit walk(const Real* positions, const double query[3], uint32_t start) const;

  const std::vector<uint32_t>& triangles_;
  VertexFans fans_;
};

// The closest point as the key-frame metric needs it. Walked from triangle
// `start` and taken when the walk ends within `exact_below` (a distance that
// small cannot be overstated by more), else the tree's search from the
// walk's answer, whose sphere is only as wide as the walk's distance: exact
// as ultron eval's tree with `exact_below` 0, an upper bound (the walk
// alone) with infinity. No usable start (UINT32_MAX, or a triangle without
// three corners): the tree alone. A walk taken within a tenth of an edge had measured
// chicken-crossing (41 parts that touch) against itself at 1.35e-4 of its
// diagonal, and made every frame a key at that tolerance.
SurfaceQuery::Hit closest_exactly(const SurfaceWalk& walk, const SurfaceQuery& tree, const float* positions,
                                  const double query[3], uint32_t start, double exact_below);

}  // namespace ultron::tracking
