// Frames 1.. of a segment: positions on the grid, in traversal order,
// predicted by PositionPredictor and range coded with one ResidualModel per
// coordinate. The encoder codes each frame as it arrives (its predictor
// weights are fitted on that frame), so closing a segment costs nothing but
// the flush.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "position_predictor.h"
#include "predictor_fit.h"
#include "surface_rounding.h"
#include "traversal.h"
#include "ultron/status.h"

namespace ultron::codec {

class PositionEncoder {
 public:
  // frame0: the key frame's grid values as decoded, in traversal order.
  PositionEncoder(const Traversal& traversal, const std::vector<int32_t>& frame0);
  // Codes the next frame (3 grid values per vertex, traversal order). With
  // `surface`, the values are where the frame's coordinates round to and
  // the coded ones are chosen near them (surface_rounding.h): they are
  // written to `*values`.
  void add_frame(std::vector<int32_t>* values, const SurfaceFrame* surface = nullptr);
  // The weights each coded frame used (what the decoder must be told).
  const std::vector<PredictorParams>& params() const { return params_; }
  uint32_t frames() const { return predictor_.frames_done(); }
  // The range-coded stream of every frame added; the encoder is done.
  std::vector<uint8_t> finish();

 private:
  const Traversal& tr_;
  PositionPredictor predictor_;
  std::vector<uint8_t> bytes_;
  RangeEncoder rc_;
  ResidualModel models_[3];
  std::vector<PredictorParams> params_;
  std::vector<int32_t> scratch_;
};

// The default weights a segment starts from ("move with the neighbours").
PredictorParams default_params();

// Decodes frames 1..frame_count-1's grid values (traversal order, one set
// of weights per frame), handing each to `on_frame(t, values)` as soon as it
// is decoded (one buffer serves every frame: a frame's values go where the
// caller wants them, not into a copy per frame). Rejects values off the
// grid, truncated streams and unused bytes; frames before a bad one have
// been handed over.
Status decode_positions(const Traversal& traversal, uint32_t frame_count, const std::vector<int32_t>& frame0,
                        const std::vector<PredictorParams>& params, uint32_t max_value, const uint8_t* data,
                        size_t size, const std::function<void(uint32_t, const std::vector<int32_t>&)>& on_frame);

}  // namespace ultron::codec
