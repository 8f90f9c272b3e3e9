#include "position_coder.h"

namespace ultron::codec {

PredictorParams default_params() {
  PredictorParams p;
  for (int c = 0; c < 3; ++c) p.weights[c][0] = 1 << kWeightShift;
  return p;
}

PositionEncoder::PositionEncoder(const Traversal& traversal, const std::vector<int32_t>& frame0)
    : tr_(traversal), predictor_(traversal, frame0), rc_(bytes_) {}

void PositionEncoder::add_frame(std::vector<int32_t>* values, const SurfaceFrame* surface) {
  // A trial pass with the last frame's weights gives the observations the
  // least-squares fit needs; the committed pass codes with the fitted ones
  // (a surface frame's weights are fitted to its nearest grid values).
  std::vector<int32_t>& target = *values;
  const PredictorParams start = params_.empty() ? default_params() : params_.back();
  PredictorFit fit;
  predictor_.code_frame(
      start,
      [&](size_t i, int c, const Prediction& p) {
        const int32_t x = target[3 * i + c];
        fit.add(c, p.features, static_cast<double>(int64_t(x) * (1 << kStateShift) - p.base));
        return x;
      },
      &scratch_, false);
  const PredictorParams params = fit.solve(kDefaultStateMargin);
  double across = 0;
  predictor_.code_frame(
      params,
      [&](size_t i, int c, const Prediction& p) {
        if (surface) {
          const uint32_t first = surface->same_as[i];
          if (c == 0) across = 0;
          target[3 * i + c] = first != i ? target[3 * size_t(first) + c]
                                         : round_on_surface(*surface, i, c, p.rounded, models_[c], p.activity,
                                                            p.fraction, &across);
        }
        const int32_t x = target[3 * i + c];
        models_[c].encode(rc_, x - p.rounded, p.activity, p.fraction);
        return x;
      },
      &scratch_, true);
  params_.push_back(params);
}

std::vector<uint8_t> PositionEncoder::finish() {
  rc_.finish();
  return std::move(bytes_);
}

Status decode_positions(const Traversal& tr, uint32_t frame_count, const std::vector<int32_t>& frame0,
                        const std::vector<PredictorParams>& params, uint32_t max_value, const uint8_t* data,
                        size_t size, const std::function<void(uint32_t, const std::vector<int32_t>&)>& on_frame) {
  if (params.size() + 1 != frame_count) return corrupt("position stream: one set of weights per frame needed");
  PositionPredictor predictor(tr, frame0);
  RangeDecoder rc(data, size);
  ResidualModel models[3];
  std::vector<int32_t> values;
  for (uint32_t t = 1; t < frame_count; ++t) {
    const bool ok = predictor.code_frame(
        params[t - 1],
        [&](size_t, int c, const Prediction& p) {
          int32_t r;
          if (!models[c].decode(rc, p.activity, p.fraction, &r)) return INT32_MIN;
          const int64_t x = int64_t(p.rounded) + r;
          if (x < 0 || x > int64_t(max_value)) return INT32_MIN;
          return static_cast<int32_t>(x);
        },
        &values, true);
    if (!ok || rc.overran())
      return corrupt("positions of frame " + std::to_string(t) + (rc.overran() ? ": stream truncated" : ": value off the grid"));
    on_frame(t, values);
  }
  if (rc.unread() != 0) return trailing_bytes("position stream: " + std::to_string(rc.unread()) + " unused byte(s)");
  return ok_status();
}

}  // namespace ultron::codec
