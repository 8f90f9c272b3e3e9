#include "attribute_coder.h"

#include "position_predictor.h"
#include "residual_model.h"

namespace ultron::codec {
namespace {

constexpr int kMaxComponents = 4;

// One pass over all frames; `decide(t, i, k, predicted, activity)` returns
// the value (encoder: known; decoder: read), or INT32_MIN to stop.
template <class Decide>
bool run_attribute_frames(const Traversal& tr, int comps, int32_t max_value, uint32_t frame_count,
                          std::vector<std::vector<int32_t>>& values, Decide&& decide) {
  const size_t n = tr.size();
  std::vector<int32_t> residual_prev(comps * n, 0), residual_cur(comps * n, 0);
  for (uint32_t t = 0; t < frame_count; ++t) {
    std::vector<int32_t>& cur = values[t];
    const std::vector<int32_t>* prev = t ? &values[t - 1] : nullptr;
    for (size_t i = 0; i < n; ++i) {
      const uint32_t cb = tr.causal_begin[i], ce = tr.causal_begin[i + 1], k = ce - cb;
      const int64_t rk = k ? reciprocal(k) : 0;
      for (int c = 0; c < comps; ++c) {
        int64_t sum = 0, act = 0;
        for (uint32_t e = cb; e < ce; ++e) {
          const size_t u = comps * size_t(tr.causal[e]) + c;
          sum += prev ? cur[u] - (*prev)[u] : cur[u];
          act += residual_cur[u] < 0 ? -residual_cur[u] : residual_cur[u];
        }
        const size_t v = comps * i + c;
        int64_t predicted;
        if (prev) predicted = (*prev)[v] + (k ? mean_of(sum, rk) : 0);
        else predicted = k ? mean_of(sum, rk) : (max_value + 1) / 2;
        predicted = predicted < 0 ? 0 : predicted > max_value ? max_value : predicted;
        const int32_t rp = residual_prev[v];
        const uint32_t activity4 = static_cast<uint32_t>((k ? mean_of(4 * act, rk) : 0) + 2 * int64_t(rp < 0 ? -rp : rp));
        const int32_t x = decide(c, static_cast<int32_t>(predicted), activity_context(activity4));
        if (x == INT32_MIN) return false;
        cur[v] = x;
        residual_cur[v] = x - static_cast<int32_t>(predicted);
      }
    }
    residual_prev.swap(residual_cur);
  }
  return true;
}

}  // namespace

std::vector<uint8_t> encode_attribute_frames(const Traversal& tr, int comps, int32_t max_value,
                                             const std::vector<std::vector<int32_t>>& frames) {
  std::vector<uint8_t> out;
  RangeEncoder rc(out);
  ResidualModel models[kMaxComponents];
  std::vector<std::vector<int32_t>> values(frames.size(), std::vector<int32_t>(comps * tr.size()));
  size_t t = 0, at = 0;
  run_attribute_frames(tr, comps, max_value, static_cast<uint32_t>(frames.size()), values,
                       [&](int c, int32_t predicted, int activity) {
                         // Values arrive in the same (t, i, c) order they were stored.
                         const int32_t x = frames[t][at];
                         models[c].encode(rc, x - predicted, activity, 0);
                         if (++at == frames[t].size()) at = 0, ++t;
                         return x;
                       });
  rc.finish();
  return out;
}

Result<std::vector<std::vector<int32_t>>> decode_attribute_frames(const Traversal& tr, int comps, int32_t max_value,
                                                                  uint32_t frame_count, const uint8_t* data,
                                                                  size_t size) {
  if (comps < 1 || comps > kMaxComponents) return corrupt("attribute with an unsupported component count");
  std::vector<std::vector<int32_t>> values(frame_count, std::vector<int32_t>(comps * tr.size()));
  RangeDecoder rc(data, size);
  ResidualModel models[kMaxComponents];
  const bool ok = run_attribute_frames(tr, comps, max_value, frame_count, values,
                                       [&](int c, int32_t predicted, int activity) {
                                         int32_t r;
                                         if (!models[c].decode(rc, activity, 0, &r)) return INT32_MIN;
                                         const int64_t x = int64_t(predicted) + r;
                                         if (x < 0 || x > max_value || rc.overran()) return INT32_MIN;
                                         return static_cast<int32_t>(x);
                                       });
  if (!ok || rc.overran()) return corrupt(rc.overran() ? "attribute stream truncated" : "attribute value out of range");
  if (rc.unread() != 0) return trailing_bytes("attribute stream: " + std::to_string(rc.unread()) + " unused byte(s)");
  return values;
}

}  // namespace ultron::codec
