// Frames 1.. of a segment: positions on the grid, in traversal order,
// predicted by PositionPredictor and range coded with one ResidualModel per
// coordinate.
#pragma once

#include <cstdint>
#include <vector>

#include "position_predictor.h"
#include "traversal.h"
#include "ultron/status.h"

namespace ultron::codec {

struct EncodedPositions {
  PredictorParams params;
  std::vector<uint8_t> bytes;
};

// frames[t] holds frame t's grid values in traversal order (3 per vertex);
// frames[0] is the key frame as decoded. Fits the predictor weights (a few
// passes over the segment), then codes frames 1.. with them.
EncodedPositions encode_positions(const Traversal& traversal, const std::vector<std::vector<int32_t>>& frames);

// Returns all frames' grid values (frame 0 is `frame0`), rejecting values off
// the grid, truncated streams and unused bytes.
Result<std::vector<std::vector<int32_t>>> decode_positions(const Traversal& traversal, uint32_t frame_count,
                                                           const std::vector<int32_t>& frame0,
                                                           const PredictorParams& params, uint32_t max_value,
                                                           const uint8_t* data, size_t size);

}  // namespace ultron::codec
