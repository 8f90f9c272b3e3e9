// What turns a registered key frame into the frame it stands for: vertices
// moved onto the frame's surface where the move is small and safe, the
// frame's colours and normals carried over, and a check that no triangle
// flipped or collapsed on the way.
#pragma once

#include <array>
#include <vector>

#include "registration.h"

namespace ultron::tracking {

struct ProjectionResult {
  size_t projected = 0;
  size_t reverted = 0;  // projections undone because they flipped a triangle
};

// Moves each vertex to its closest point on the target when it is within
// `spacing / 2` (spacing 0: measure only) and the surfaces face the same way;
// undoes the moves that
// flip or collapse a triangle. `hints[v]`, when given, is a closest point
// near vertex v's (from registration), to start each search from.
// distances (out): each vertex's distance to the target after the step.
// hit_triangles (out): the target triangle closest to each vertex.
ProjectionResult project_onto(const Target& target, const std::vector<uint32_t>& triangles, double spacing,
                              const std::vector<const SurfaceQuery::Hit*>& hints, std::vector<double>* positions,
                              std::vector<double>* distances, std::vector<uint32_t>* hit_triangles);

// Pulls the deformed key frame towards the frame's vertices: for each frame
// vertex, the closest point on `key_surface` (the deformed key at
// `key_positions`); `hint_vertex[v]` names a key vertex near frame vertex v
// (or UINT32_MAX) and `vertex_triangle` a key triangle around each key
// vertex, to start the searches. Adds to each corner of the triangle hit its
// barycentric share of the offset to the frame vertex in `pull` (3 per key
// vertex, zeroed by the caller) and the share in `pull_weight` (1 per key
// vertex). Returns the mean squared distance.
double frame_to_key(const Mesh& frame, const SurfaceQuery& key_surface, const std::vector<double>& key_positions,
                    const std::vector<uint32_t>& key_triangles, const std::vector<uint32_t>& hint_vertex,
                    const std::vector<uint32_t>& vertex_triangle, std::vector<double>* pull,
                    std::vector<double>* pull_weight);

// ultron eval's frame side of the metric: `samples` (the frame's, from
// sample_surface_with_origins) measured on the deformed key (at
// `key_positions`, its tree `key_surface`, its walk `key_walk`:
// closest_exactly, walks taken within `walk_reach`, an upper bound), and
// when that mean is over `exact_over` the walks' answers asked again of the
// tree: exact. A vertex's search starts at the key triangle around the key
// vertex `hint_vertex` names (or, without one, at a start spread along the
// frame's triangles from vertices with one), an area sample's where one of
// its triangle's corners' ended. Distances under `zero_below` count as 0,
// as in eval. Returns the mean squared distance.
double frame_samples_to_key(const Mesh& frame, const SurfaceSamples& samples, const SurfaceQuery& key_surface,
                            const SurfaceWalk& key_walk, const std::vector<float>& key_positions,
                            const std::vector<uint32_t>& hint_vertex, const std::vector<uint32_t>& vertex_triangle,
                            double zero_below, double walk_reach, double exact_over);

// For each vertex, the position in `sources` of the source vertex fewest
// edges away (UINT32_MAX where none is connected).
std::vector<uint32_t> nearest_along_edges(const Mesh& mesh, const std::vector<uint32_t>& sources);

// Puts back (to `before`) the vertices marked in `moved` whose move flipped
// a triangle or collapsed it to under 5% of its area; clears their marks and
// returns how many.
size_t undo_flips(const std::vector<double>& before, const std::vector<uint32_t>& triangles, std::vector<char>* moved,
                  std::vector<double>* positions);

// Triangles of `positions` that face away from their turned key normals
// (`turned`, one per key triangle: deformation_graph.h), or collapsed to
// under 1% of their area in the key.
size_t count_bad_triangles(const Mesh& key, const std::vector<std::array<double, 3>>& turned,
                           const std::vector<double>& positions);

// Puts back (to `before`) the vertices marked in `moved` of every triangle
// that their moves made bad in count_bad_triangles' sense (it was not in
// `before`), until none is left; clears their marks and returns how many.
size_t undo_new_bad_triangles(const Mesh& key, const std::vector<std::array<double, 3>>& turned,
                              const std::vector<double>& before, std::vector<char>* moved,
                              std::vector<double>* positions);

// Colours and normals of the target at each vertex's closest point
// (barycentric), when both meshes carry them.
void transfer_attributes(const Target& target, Mesh* deformed);

}  // namespace ultron::tracking
