// The built-in sample: a deterministic animated creature (a body with five
// curling arms, swimming forward) so demos and tests run without external data.
//  - kConstant: one tessellation skinned through the animation, the same
//    triangle list in every frame (like a tracked template).
//  - kVarying: the creature's implicit surface re-meshed on its own jittered
//    grid every frame (marching tetrahedra), so vertex count and connectivity
//    change every frame (like per-frame capture reconstruction).
#pragma once

#include <cstddef>
#include <string>

#include "ultron/mesh.h"

namespace ultron {

enum class SampleKind { kConstant, kVarying };

struct SampleOptions {
  SampleKind kind = SampleKind::kConstant;
  double fps = 30.0;
  // Scales the tessellation density: 1.0 gives about 10k vertices (constant)
  // and 15k (varying) per frame.
  double detail = 1.0;
  // Varying kind: shifts the per-frame grid jitter, so the same pose can be
  // re-meshed differently (a re-meshed copy of a frame).
  uint64_t remesh_seed = 0;
};

// Frame `index` of the sample (time = index / fps). Same inputs, same mesh.
Mesh make_sample_frame(const SampleOptions& options, size_t index);

Result<SampleKind> parse_sample_kind(const std::string& name);

}  // namespace ultron
