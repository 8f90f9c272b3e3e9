#include "position_coder.h"

#include "predictor_fit.h"

namespace ultron::codec {
namespace {

// Runs the predictor over the segment with `params`, feeding every
// observation to `fit`.
PredictorFit fit_pass(const Traversal& tr, const std::vector<std::vector<int32_t>>& frames,
                      const PredictorParams& params) {
  PredictorFit fit;
  PositionPredictor predictor(tr, static_cast<uint32_t>(frames.size()), frames[0]);
  for (uint32_t t = 1; t < frames.size(); ++t) {
    const std::vector<int32_t>& target = frames[t];
    predictor.code_frame(t, params, [&](size_t i, int c, const Prediction& p) {
      const int32_t x = target[3 * i + c];
      fit.add(c, p.features, static_cast<double>((int64_t(x) << kStateShift) - p.base));
      return x;
    });
  }
  return fit;
}

}  // namespace

EncodedPositions encode_positions(const Traversal& tr, const std::vector<std::vector<int32_t>>& frames) {
  EncodedPositions out;
  if (frames.size() < 2) return out;
  // Start from "move with the neighbours", then refit on the states the
  // fitted predictor itself produces (the states depend on the weights).
  PredictorParams params;
  for (int c = 0; c < 3; ++c) params.weights[c][0] = 1 << kWeightShift;
  for (int pass = 0; pass < 2; ++pass) params = fit_pass(tr, frames, params).solve(kDefaultStateMargin);
  out.params = params;

  RangeEncoder rc(out.bytes);
  ResidualModel models[3];
  PositionPredictor predictor(tr, static_cast<uint32_t>(frames.size()), frames[0]);
  for (uint32_t t = 1; t < frames.size(); ++t) {
    const std::vector<int32_t>& target = frames[t];
    predictor.code_frame(t, params, [&](size_t i, int c, const Prediction& p) {
      const int32_t x = target[3 * i + c];
      models[c].encode(rc, x - p.rounded, p.activity, p.fraction);
      return x;
    });
  }
  rc.finish();
  return out;
}

Result<std::vector<std::vector<int32_t>>> decode_positions(const Traversal& tr, uint32_t frame_count,
                                                           const std::vector<int32_t>& frame0,
                                                           const PredictorParams& params, uint32_t max_value,
                                                           const uint8_t* data, size_t size) {
  PositionPredictor predictor(tr, frame_count, frame0);
  RangeDecoder rc(data, size);
  ResidualModel models[3];
  for (uint32_t t = 1; t < frame_count; ++t) {
    const bool ok = predictor.code_frame(t, params, [&](size_t, int c, const Prediction& p) {
      int32_t r;
      if (!models[c].decode(rc, p.activity, p.fraction, &r)) return INT32_MIN;
      const int64_t x = int64_t(p.rounded) + r;
      if (x < 0 || x > int64_t(max_value)) return INT32_MIN;
      return static_cast<int32_t>(x);
    });
    if (!ok || rc.overran())
      return corrupt("positions of frame " + std::to_string(t) + (rc.overran() ? ": stream truncated" : ": value off the grid"));
  }
  if (rc.overran()) return truncated("position stream truncated");
  if (rc.unread() != 0) return trailing_bytes("position stream: " + std::to_string(rc.unread()) + " unused byte(s)");
  return predictor.take_values();
}

}  // namespace ultron::codec
