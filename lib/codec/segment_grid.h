// The quantization grid shared by all frames of a segment. Its parameters
// are exactly Draco's explicit quantization (origin, range, bits), so the key
// frame's Draco bitstream and the other frames use one grid, and
// dequantization follows Draco's float arithmetic bit for bit.
#pragma once

#include <cstdint>
#include <vector>

#include "ultron/codec.h"
#include "ultron/mesh.h"

namespace ultron::codec {

struct SegmentGrid {
  float origin[3] = {0, 0, 0};
  float range = 1;  // (2^bits - 1) steps
  int bits = 10;

  uint32_t max_value() const { return (1u << bits) - 1; }
  // Draco's dequantization step: range / max_value in float.
  float delta() const { return range / static_cast<float>(max_value()); }
  // Nearest grid value, clamped to [0, max_value].
  int32_t quantize(float x, int axis) const;
  // What Draco's float quantizer makes of x (it can round the other way
  // than quantize() at a cell boundary): used to find Draco's points.
  int32_t draco_quantize(float x, int axis) const;
  float dequantize(int32_t q, int axis) const { return static_cast<float>(q) * delta() + origin[axis]; }
};

// Chooses the grid for a segment whose frames lie in `bounds` (design in
// codec.h, GridMode).
// Draco keeps encoder options as text with six decimals (std::to_string), so
// origin and range are chosen among the values that survive that round trip:
// the grid Draco quantizes the key frame on is exactly this one.
Result<SegmentGrid> choose_grid(const SegmentBounds& bounds, int position_bits, GridMode mode);

// Quantized positions of a mesh, vertex by vertex (3 per vertex).
std::vector<int32_t> quantize_positions(const Mesh& mesh, const SegmentGrid& grid);

}  // namespace ultron::codec
