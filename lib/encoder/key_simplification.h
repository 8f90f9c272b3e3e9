// Key frames on fewer of their own vertices. A capture's mesh is denser than
// its surface needs at the codec's grid: on tvm-dancer frames, per-frame Draco
// at -qp 10 of a copy with half the triangles is 40% smaller for 0.7 dB of
// D1 PSNR. A segment pays for its key frame once in Draco and then for every
// tracked frame per vertex, so a lighter key is cheaper twice.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "ultron/mesh.h"

namespace ultron {

struct SimplifiedKey {
  Mesh mesh;                              // the frame's surface on a subset of its vertices
  std::vector<uint32_t> source_vertices;  // per vertex of `mesh` (ascending): its index in the frame
  double error = 0;                       // meshoptimizer's estimate, relative to the frame's diagonal
};

// Collapses edges of `frame` onto its own vertices (meshoptimizer's
// simplifier) while the estimated deviation stays within max_error times the
// bounding-box diagonal. Kept vertices keep their position and attributes bit
// for bit. A separate piece of the frame that would keep no triangle keeps
// all of its own; a frame that would keep none is returned whole.
SimplifiedKey simplify_key(const Mesh& frame, double max_error);

// What a simplified key needs to take in later frames of the connectivity it
// was made from: reduced to its vertices, each is measured against its own
// whole surface like a tracked frame (FrameTracker::measure).
struct KeyReduction {
  size_t source_vertex_count = 0;
  std::vector<uint32_t> source_triangles;
  std::vector<uint32_t> kept;  // SimplifiedKey::source_vertices

  bool matches(const Mesh& frame) const;
  // `frame` (matches() true) on the key's vertices, with `key`'s triangles.
  Mesh reduce(const Mesh& frame, const Mesh& key) const;
};

}  // namespace ultron
