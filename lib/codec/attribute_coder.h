// Per-frame integer attributes (quantized normals, colours): frame 0
// predicted from the causal neighbours' values, later frames from the
// vertex's previous value moved by its causal neighbours' change, residuals
// range coded per component. The encoder codes each frame as it arrives.
#pragma once

#include <cstdint>
#include <vector>

#include "residual_model.h"
#include "traversal.h"
#include "ultron/status.h"

namespace ultron::codec {

constexpr int kMaxAttributeComponents = 4;

// One frame of prediction and coding; shared by encoder and decoder.
class AttributeFrames {
 public:
  AttributeFrames(const Traversal& traversal, int components, int32_t max_value);
  // `decide(c, predicted, activity)` returns the value (INT32_MIN to stop);
  // values are written into `cur` (components per vertex, traversal order).
  template <class Decide>
  bool code_frame(Decide&& decide, std::vector<int32_t>* cur);

 private:
  const Traversal& tr_;
  int comps_;
  int32_t max_;
  std::vector<int32_t> prev_;
  bool have_prev_ = false;
  std::vector<int32_t> residual_prev_, residual_cur_;
};

class AttributeEncoder {
 public:
  AttributeEncoder(const Traversal& traversal, int components, int32_t max_value);
  // values: components per vertex in traversal order, each in [0, max_value].
  void add_frame(const std::vector<int32_t>& values);
  uint32_t frames() const { return frames_; }
  std::vector<uint8_t> finish();

 private:
  AttributeFrames frames_state_;
  std::vector<uint8_t> bytes_;
  RangeEncoder rc_;
  ResidualModel models_[kMaxAttributeComponents];
  std::vector<int32_t> scratch_;
  uint32_t frames_ = 0;
};

Result<std::vector<std::vector<int32_t>>> decode_attribute_frames(const Traversal& traversal, int components,
                                                                  int32_t max_value, uint32_t frame_count,
                                                                  const uint8_t* data, size_t size);

template <class Decide>
bool AttributeFrames::code_frame(Decide&& decide, std::vector<int32_t>* out) {
  const size_t n = tr_.size();
  std::vector<int32_t>& cur = *out;
  cur.resize(comps_ * n);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t cb = tr_.causal_begin[i], ce = tr_.causal_begin[i + 1], k = ce - cb;
    const int64_t rk = k ? ((int64_t(1) << 24) + k / 2) / k : 0;
    auto mean = [&](int64_t sum) { return (sum * rk + (int64_t(1) << 23)) >> 24; };
    for (int c = 0; c < comps_; ++c) {
      int64_t sum = 0, act = 0;
      for (uint32_t e = cb; e < ce; ++e) {
        const size_t u = comps_ * size_t(tr_.causal[e]) + c;
        sum += have_prev_ ? cur[u] - prev_[u] : cur[u];
        act += residual_cur_[u] < 0 ? -residual_cur_[u] : residual_cur_[u];
      }
      const size_t v = comps_ * i + c;
      int64_t predicted;
      if (have_prev_) predicted = prev_[v] + (k ? mean(sum) : 0);
      else predicted = k ? mean(sum) : (max_ + 1) / 2;
      predicted = predicted < 0 ? 0 : predicted > max_ ? max_ : predicted;
      const int32_t rp = residual_prev_[v];
      const uint32_t activity4 = static_cast<uint32_t>((k ? mean(4 * act) : 0) + 2 * int64_t(rp < 0 ? -rp : rp));
      const int32_t x = decide(c, static_cast<int32_t>(predicted), activity_context(activity4));
      if (x == INT32_MIN) return false;
      cur[v] = x;
      residual_cur_[v] = x - static_cast<int32_t>(predicted);
    }
  }
  residual_prev_.swap(residual_cur_);
  prev_ = cur;
  have_prev_ = true;
  return true;
}

}  // namespace ultron::codec
