// Per-frame integer attributes that change within a segment (quantized
// normals, colours): frame 0 predicted from the causal neighbours' values,
// later frames from the vertex's previous value moved by its causal
// neighbours' change, residuals range coded per component.
#pragma once

#include <cstdint>
#include <vector>

#include "traversal.h"
#include "ultron/status.h"

namespace ultron::codec {

// frames[t][components * i + k]: value of component k of the i-th vertex in
// traversal order, each in [0, max_value].
std::vector<uint8_t> encode_attribute_frames(const Traversal& traversal, int components, int32_t max_value,
                                             const std::vector<std::vector<int32_t>>& frames);

Result<std::vector<std::vector<int32_t>>> decode_attribute_frames(const Traversal& traversal, int components,
                                                                  int32_t max_value, uint32_t frame_count,
                                                                  const uint8_t* data, size_t size);

}  // namespace ultron::codec
