// Rate-distortion rounding of frames that only approximate a surface.
//
// A frame that is real input goes to the grid exactly: each coordinate to
// its own cell, and the decoder returns the frame as quantized. A tracked
// frame is the key deformed onto the real frame: its vertices may sit
// anywhere on the real frame's surface, and the error a viewer (and
// `ultron eval`) sees is their distance across the surface, along its
// normal. So each of its coordinates takes, among the grid values within
// kSurfaceReach steps of it, the one that costs the fewest bits plus
// lambda times the squared distance along the vertex's normal that it and
// the vertex's earlier coordinates leave. Only the encoder does this: the
// decoder reads the values it chose like any others.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "residual_model.h"
#include "segment_grid.h"
#include "traversal.h"
#include "ultron/mesh.h"

namespace ultron::codec {

// How far (grid steps, per coordinate) a value may move from where it is.
constexpr double kSurfaceReach = 1.0;

struct SurfaceFrame {
  std::vector<double> position;  // grid steps from the origin, unrounded (traversal order, 3 per vertex)
  std::vector<double> normal;    // unit area-weighted vertex normals, 0 on no triangle
  // The first vertex (traversal position) at the same place in the frame:
  // a vertex Draco split, or one duplicated along a seam, takes the values
  // that one took, so that rounding opens no crack. Itself when first.
  std::vector<uint32_t> same_as;
  double lambda = 0;             // bits per square grid step along the normal
  uint32_t max_value = 0;        // the grid's largest value
};

// `source[i]` is the mesh vertex coded as traversal position i.
SurfaceFrame make_surface_frame(const Mesh& frame, const SegmentGrid& grid, const Traversal& traversal,
                                const std::vector<uint32_t>& source, double lambda);

// Grid value of coordinate c of vertex i, given the value the predictor
// rounded to and the model that will code the residual. `across` is the
// distance along the normal left by the vertex's earlier coordinates (0
// before coordinate 0); the chosen value's share is added to it.
int32_t round_on_surface(const SurfaceFrame& frame, size_t i, int c, int32_t predicted, const ResidualModel& model,
                         int activity, int fraction, double* across);

}  // namespace ultron::codec
