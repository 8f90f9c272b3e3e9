// Fitting the tracked key frame's surface to the frame's, both ways at once.
//
// After registration and projection the key's vertices lie on the frame's
// surface, but its triangles do not: the frame's own vertices sit off them
// (two triangulations of one surface), and eval's metric counts both
// directions. One least-squares solve for a displacement of every key vertex
// balances them: each frame vertex towards its closest point on the key's
// surface (through that triangle's barycentric weights), each key vertex and
// triangle centre along the frame's normal towards the frame's surface, and a
// membrane term keeping neighbouring displacements alike.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "registration.h"

namespace ultron::tracking {

struct FitOptions {
  int rounds = 2;            // closest points found again before each solve
  double smoothness = 1.0;   // membrane weight against the mean data term
  double anchor = 0.01;      // pull of each displacement towards zero (tangential drift)
  int max_cg_iterations = 100;
  // A round's moves are kept as solved while at most this many triangles are
  // bad in count_bad_triangles' sense (the tracker's own limit); beyond it,
  // every move that flips or spoils a triangle is undone. A flap of the key
  // that the frame does not have (a finger or cloth edge the frame merged)
  // can only be laid onto the frame's surface by folding its triangles.
  size_t max_bad_triangles = 0;
};

struct FitResult {
  size_t reverted = 0;  // vertices put back because their move spoilt a triangle
};

// What the fit needs of the key alone: the same for every frame of a
// segment, so the tracker makes it once (sorting the edges was a tenth of
// the fit's time on tvm-basketball).
struct FitKey {
  std::vector<std::pair<uint32_t, uint32_t>> edges;  // the membrane's: each edge once, a < b
  std::vector<char> used;                            // per vertex: a triangle uses it
  double walk_reach = 0;                             // kWalkReach of the key's mean edge length
};
FitKey make_fit_key(const Mesh& key);

// `fit_key`: make_fit_key(key); `key_walk`: a walk over the key's triangles
// (the segment's, built once);
// `key_near[v]`: a key vertex near frame vertex v (or UINT32_MAX);
// `vertex_triangle[k]`: a non-degenerate key triangle around key vertex k (or
// UINT32_MAX); `frame_hint[k]`: the frame triangle closest to key vertex k (or
// UINT32_MAX); `turned`: the key's triangle normals turned with the
// registration (deformation_graph.h). Moves `positions` (the deformed `key`,
// 3 per vertex); where a round leaves more than options.max_bad_triangles
// bad triangles, no move of it that flips a triangle, or makes it face away
// from its turned normal or collapse, is kept.
Result<FitResult> fit_to_frame(const Target& frame, const Mesh& key, const FitKey& fit_key, const SurfaceWalk& key_walk,
                               const std::vector<std::array<double, 3>>& turned,
                               const std::vector<uint32_t>& vertex_triangle, const std::vector<uint32_t>& key_near,
                               const std::vector<uint32_t>& frame_hint, const FitOptions& options,
                               std::vector<double>* positions);

}  // namespace ultron::tracking
