#include "segment_format.h"

#include <cmath>
#include <cstdint>

#include "position_coder.h"

namespace ultron::codec {

void write_segment(std::vector<uint8_t>& out, const SegmentHeader& h, const std::vector<uint8_t>& key,
                   const std::vector<uint8_t>& positions, const std::vector<uint8_t>& normals,
                   const std::vector<uint8_t>& colors) {
  ByteWriter w(out);
  w.u8(kPayloadVersion);
  w.u8(h.flags);
  w.u8(h.color_channels);
  w.u8(h.normal_bits);
  w.u8(static_cast<uint8_t>(h.grid.bits));
  for (float o : h.grid.origin) w.f32(o);
  w.f32(h.grid.range);
  w.varint(h.frame_count);
  w.varint(h.key_points);
  w.varint(h.key_triangles);
  w.varint(key.size());
  w.bytes(key);
  if (h.frame_count > 1) {
    w.u8(static_cast<uint8_t>(h.state_margin));
    // Each frame's weights as the change from the previous frame's (the
    // first from the defaults): they drift slowly, so the changes are short.
    PredictorParams previous = default_params();
    for (const PredictorParams& p : h.predictor) {
      for (int c = 0; c < 3; ++c)
        for (int j = 0; j < kFeatures; ++j) w.svarint(int64_t(p.weights[c][j]) - previous.weights[c][j]);
      previous = p;
    }
    w.varint(positions.size());
    w.bytes(positions);
  }
  if (h.flags & kFlagNormals) {
    w.varint(normals.size());
    w.bytes(normals);
  }
  if (h.flags & kFlagColors) {
    w.varint(colors.size());
    w.bytes(colors);
  }
}

Status parse_segment(const uint8_t* data, size_t size, SegmentHeader* h, SegmentSections* s, uint32_t max_frames,
                     uint32_t expected_frames) {
  ByteReader r(data, size, "segment payload");
  const uint8_t version = r.u8();
  if (r.ok() && version != kPayloadVersion)
    return unsupported("segment payload version " + std::to_string(version) + " (this decoder reads version " +
                       std::to_string(kPayloadVersion) + ")");
  h->flags = r.u8();
  h->color_channels = r.u8();
  h->normal_bits = r.u8();
  h->grid.bits = r.u8();
  for (float& o : h->grid.origin) o = r.f32();
  h->grid.range = r.f32();
  h->frame_count = static_cast<uint32_t>(r.count(r.varint(), max_frames, 0, "frame count"));
  if (r.ok() && expected_frames != 0 && h->frame_count != expected_frames)
    return corrupt("segment payload holds " + std::to_string(h->frame_count) + " frames, the container says " +
                   std::to_string(expected_frames));
  h->key_points = static_cast<uint32_t>(r.count(r.varint(), 1u << 26, 0, "key frame point count"));
  h->key_triangles = static_cast<uint32_t>(r.count(r.varint(), 1u << 27, 0, "key frame triangle count"));
  if (!r.ok()) return r.status();
  if (h->flags & kFlagsReserved) return corrupt("segment payload: reserved flag bits set");
  if ((h->flags & kFlagNormalsVary) && !(h->flags & kFlagNormals)) return corrupt("segment payload: normals vary but are absent");
  if ((h->flags & kFlagColorsVary) && !(h->flags & kFlagColors)) return corrupt("segment payload: colours vary but are absent");
  if ((h->flags & kFlagColors) ? (h->color_channels != 3 && h->color_channels != 4) : h->color_channels != 0)
    return corrupt("segment payload: colour channels " + std::to_string(h->color_channels) + " do not match the flags");
  if ((h->flags & kFlagNormals) ? (h->normal_bits < 2 || h->normal_bits > 16) : h->normal_bits != 0)
    return corrupt("segment payload: normal bits " + std::to_string(h->normal_bits) + " do not match the flags");
  if (h->grid.bits < 1 || h->grid.bits > kMaxGridBits)
    return corrupt("segment payload: grid bits " + std::to_string(h->grid.bits) + " outside 1.." + std::to_string(kMaxGridBits));
  for (float o : h->grid.origin)
    if (!std::isfinite(o)) return corrupt("segment payload: grid origin is not finite");
  if (!(h->grid.range > 0) || !std::isfinite(h->grid.range)) return corrupt("segment payload: grid range is not positive");
  if (h->frame_count == 0) return corrupt("segment payload: no frames");
  if (h->key_points == 0 || h->key_triangles == 0) return corrupt("segment payload: empty key frame");

  auto section = [&](const char* name, const uint8_t** p, size_t* n) {
    *n = static_cast<size_t>(r.count(r.varint(), 1ull << 31, 1, name));
    *p = r.bytes(*n);
  };
  section("key frame size", &s->key, &s->key_size);
  h->predictor.clear();
  if (h->frame_count > 1) {
    const uint8_t margin = r.u8();
    if (r.ok() && margin > 128) return corrupt("segment payload: state margin over half a step");
    h->state_margin = margin;
    // Each frame's weights take at least 3 * kFeatures bytes: bounded by what is left.
    r.count(h->frame_count - 1, max_frames, 3 * kFeatures, "frames with weights");
    if (!r.ok()) return r.status();
    h->predictor.resize(h->frame_count - 1);
    PredictorParams previous = default_params();
    for (PredictorParams& p : h->predictor) {
      p.state_margin = margin;
      for (int c = 0; c < 3; ++c) {
        for (int j = 0; j < kFeatures; ++j) {
          // Both weights lie in [-kMaxWeight, kMaxWeight]: a larger step is
          // corrupt, and is refused before the sum could overflow.
          const int64_t step = r.svarint();
          if (r.ok() && (step < -2 * int64_t(kMaxWeight) || step > 2 * int64_t(kMaxWeight)))
            return corrupt("segment payload: predictor weight step out of range");
          const int64_t w = previous.weights[c][j] + step;
          if (r.ok() && (w < -kMaxWeight || w > kMaxWeight)) return corrupt("segment payload: predictor weight out of range");
          p.weights[c][j] = static_cast<int32_t>(w);
        }
      }
      previous = p;
    }
    section("position stream size", &s->positions, &s->positions_size);
  }
  if (h->flags & kFlagNormals) section("normal stream size", &s->normals, &s->normals_size);
  if (h->flags & kFlagColors) section("colour stream size", &s->colors, &s->colors_size);
  return r.finish();
}

}  // namespace ultron::codec
