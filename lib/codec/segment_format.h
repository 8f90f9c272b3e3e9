// The segment payload's header (format-spec/codec.md, "Segment payload"),
// written by the encoder and checked field by field by the decoder.
#pragma once

#include <cstdint>
#include <vector>

#include "position_predictor.h"
#include "segment_grid.h"
#include "ultron/byte_io.h"

namespace ultron::codec {

constexpr uint8_t kPayloadVersion = 4;
constexpr int kMaxGridBits = 22;  // states are grid values * 256 in 32 bits

enum : uint8_t {
  kFlagUvs = 1 << 0,           // texture coordinates in the Draco key frame
  kFlagNormals = 1 << 1,       // a normal stream
  kFlagColors = 1 << 2,        // a colour stream
  kFlagNormalsVary = 1 << 3,   // the normal stream codes every frame (else frame 0 only)
  kFlagColorsVary = 1 << 4,    // the colour stream codes every frame
  kFlagsReserved = 0xE0,
};

struct SegmentHeader {
  uint8_t flags = 0;
  uint8_t color_channels = 0;
  uint8_t normal_bits = 0;
  SegmentGrid grid;
  uint32_t frame_count = 0;
  uint32_t key_points = 0;
  uint32_t key_triangles = 0;
  int32_t state_margin = kDefaultStateMargin;
  std::vector<PredictorParams> predictor;  // one per frame after the key
};

// Sections follow the header, each a varint byte length then bytes: the
// Draco key frame, then (frame_count > 1) positions, then the normal and
// colour streams when flagged.
struct SegmentSections {
  const uint8_t* key = nullptr;
  size_t key_size = 0;
  const uint8_t* positions = nullptr;
  size_t positions_size = 0;
  const uint8_t* normals = nullptr;
  size_t normals_size = 0;
  const uint8_t* colors = nullptr;
  size_t colors_size = 0;
};

void write_segment(std::vector<uint8_t>& out, const SegmentHeader& header, const std::vector<uint8_t>& key,
                   const std::vector<uint8_t>& positions, const std::vector<uint8_t>& normals,
                   const std::vector<uint8_t>& colors);

// Parses and checks the header and section boundaries (no trailing bytes).
// A non-zero `expected_frames` (the container's count) is checked as soon as
// the frame count is read, so a payload that disagrees is named as such rather
// than by whichever later bound its count happens to break.
Status parse_segment(const uint8_t* data, size_t size, SegmentHeader* header, SegmentSections* sections,
                     uint32_t max_frames = 1u << 20, uint32_t expected_frames = 0);

}  // namespace ultron::codec
