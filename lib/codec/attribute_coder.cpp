#include "attribute_coder.h"

namespace ultron::codec {

AttributeFrames::AttributeFrames(const Traversal& traversal, int components, int32_t max_value)
    : tr_(traversal),
      comps_(components),
      max_(max_value),
      residual_prev_(components * traversal.size(), 0),
      residual_cur_(components * traversal.size(), 0) {}

AttributeEncoder::AttributeEncoder(const Traversal& traversal, int components, int32_t max_value)
    : frames_state_(traversal, components, max_value), rc_(bytes_) {}

void AttributeEncoder::add_frame(const std::vector<int32_t>& values) {
  size_t at = 0;
  frames_state_.code_frame(
      [&](int c, int32_t predicted, int activity) {
        const int32_t x = values[at++];
        models_[c].encode(rc_, x - predicted, activity, 0);
        return x;
      },
      &scratch_);
  ++frames_;
}

std::vector<uint8_t> AttributeEncoder::finish() {
  rc_.finish();
  return std::move(bytes_);
}

Result<std::vector<std::vector<int32_t>>> decode_attribute_frames(const Traversal& tr, int comps, int32_t max_value,
                                                                  uint32_t frame_count, const uint8_t* data,
                                                                  size_t size) {
  if (comps < 1 || comps > kMaxAttributeComponents) return corrupt("attribute with an unsupported component count");
  AttributeFrames state(tr, comps, max_value);
  std::vector<std::vector<int32_t>> values(frame_count);
  RangeDecoder rc(data, size);
  ResidualModel models[kMaxAttributeComponents];
  for (uint32_t t = 0; t < frame_count; ++t) {
    const bool ok = state.code_frame(
        [&](int c, int32_t predicted, int activity) {
          int32_t r;
          if (!models[c].decode(rc, activity, 0, &r)) return INT32_MIN;
          const int64_t x = int64_t(predicted) + r;
          if (x < 0 || x > max_value || rc.overran()) return INT32_MIN;
          return static_cast<int32_t>(x);
        },
        &values[t]);
    if (!ok || rc.overran())
      return corrupt(rc.overran() ? "attribute stream truncated" : "attribute value out of range");
  }
  if (rc.unread() != 0) return trailing_bytes("attribute stream: " + std::to_string(rc.unread()) + " unused byte(s)");
  return values;
}

}  // namespace ultron::codec
