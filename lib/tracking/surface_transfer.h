// What turns a registered key frame into the frame it stands for: vertices
// moved onto the frame's surface where the move is small and safe, the
// frame's colours and normals carried over, and a check that no triangle
// flipped or collapsed on the way.
#pragma once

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

// For each vertex, the position in `sources` of the source vertex fewest
// edges away (UINT32_MAX where none is connected).
std::vector<uint32_t> nearest_along_edges(const Mesh& mesh, const std::vector<uint32_t>& sources);

// Triangles of `positions` that are flipped against the key frame's, or
// collapsed to under 1% of their area there.
size_t count_bad_triangles(const Mesh& key, const std::vector<double>& positions);

// Colours and normals of the target at each vertex's closest point
// (barycentric), when both meshes carry them.
void transfer_attributes(const Target& target, Mesh* deformed);

}  // namespace ultron::tracking
