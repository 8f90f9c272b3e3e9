// decode_segment: Draco key frame, then positions and per-frame attributes.
#include "attribute_coder.h"
#include "draco_key_frame.h"
#include "position_coder.h"
#include "segment_format.h"
#include "ultron/codec.h"

namespace ultron {
namespace codec {
float dequantize_normal(int32_t q, int bits);

namespace {

KeyFrameContent content_of(const SegmentHeader& h) {
  KeyFrameContent c;
  c.uvs = h.flags & kFlagUvs;
  return c;
}

// An attribute stream: every frame when it varies, else frame 0 for all.
Result<std::vector<std::vector<int32_t>>> decode_attribute(const Traversal& tr, int comps, int32_t max, bool vary,
                                                           uint32_t frame_count, const uint8_t* data, size_t size) {
  ULTRON_ASSIGN_OR_RETURN(std::vector<std::vector<int32_t>> v,
                          decode_attribute_frames(tr, comps, max, vary ? frame_count : 1, data, size));
  v.resize(frame_count, v[0]);
  return v;
}

}  // namespace
}  // namespace codec

Result<std::vector<Mesh>> decode_segment(const uint8_t* payload, size_t size, uint32_t frame_count,
                                         const SegmentDecodeLimits& limits) {
  using namespace codec;
  SegmentHeader h;
  SegmentSections s;
  if (frame_count == 0) return corrupt("segment payload: the container says it holds no frames");
  ULTRON_RETURN_IF_ERROR(parse_segment(payload, size, &h, &s, limits.max_frames, frame_count));
  if (h.key_points > limits.max_vertices || h.key_triangles > limits.max_triangles)
    return limit_exceeded("segment key frame is larger than the limit");
  // Decoded frames take frame_count * points * 12 bytes: refuse what the
  // limits would not allow before allocating it.
  if (uint64_t(h.frame_count) * h.key_points > uint64_t(limits.max_vertices) * 64)
    return limit_exceeded("segment would decode to more vertices than the limit");

  KeyFrameLimits key_limits;
  key_limits.max_points = h.key_points;
  key_limits.max_triangles = h.key_triangles;
  ULTRON_ASSIGN_OR_RETURN(DecodedKeyFrame key, decode_key_frame(s.key, s.key_size, h.grid, content_of(h), key_limits));
  if (key.point_count() != h.key_points || key.triangles.size() != 3 * size_t(h.key_triangles))
    return corrupt("segment payload: key frame counts differ from the header");

  const size_t n = key.point_count();
  std::vector<Mesh> out(h.frame_count);
  // Frame 0 is the key as Draco decoded it. The coding order is built only
  // for the streams kept in it (later frames' positions, normals, colours):
  // for a key frame alone it was most of the decoding time beside Draco's.
  out[0].positions.resize(3 * n);
  for (size_t p = 0; p < n; ++p)
    for (int c = 0; c < 3; ++c) out[0].positions[3 * p + c] = h.grid.dequantize(key.positions[3 * p + c], c);
  const bool coded_order = h.frame_count > 1 || (h.flags & (kFlagNormals | kFlagColors));
  const Traversal tr = coded_order ? make_traversal(n, key.triangles) : Traversal{};
  if (h.frame_count > 1) {
    std::vector<int32_t> frame0(3 * n);
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) frame0[3 * i + c] = key.positions[3 * size_t(tr.order[i]) + c];
    // Each frame's grid values go straight into its mesh, as they are decoded.
    auto place_positions = [&](uint32_t f, const std::vector<int32_t>& values) {
      std::vector<float>& to = out[f].positions;
      to.resize(3 * n);
      for (size_t i = 0; i < n; ++i) {
        const size_t p = tr.order[i];
        for (int c = 0; c < 3; ++c) to[3 * p + c] = h.grid.dequantize(values[3 * i + c], c);
      }
    };
    ULTRON_RETURN_IF_ERROR(decode_positions(tr, h.frame_count, frame0, h.predictor, h.grid.max_value(), s.positions,
                                            s.positions_size, place_positions));
  }
  std::vector<std::vector<int32_t>> normals, colors;
  if (h.flags & kFlagNormals) {
    ULTRON_ASSIGN_OR_RETURN(normals, decode_attribute(tr, 3, (1 << h.normal_bits) - 1, h.flags & kFlagNormalsVary,
                                                      h.frame_count, s.normals, s.normals_size));
  }
  if (h.flags & kFlagColors) {
    ULTRON_ASSIGN_OR_RETURN(colors, decode_attribute(tr, h.color_channels, 255, h.flags & kFlagColorsVary,
                                                     h.frame_count, s.colors, s.colors_size));
  }

  for (uint32_t f = 0; f < h.frame_count; ++f) {
    Mesh& m = out[f];
    m.triangles = key.triangles;
    m.uvs = key.uvs;
    if (h.flags & kFlagNormals) {
      m.normals.resize(3 * n);
      for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c)
          m.normals[3 * size_t(tr.order[i]) + c] = dequantize_normal(normals[f][3 * i + c], h.normal_bits);
    }
    if (h.flags & kFlagColors) {
      const int ch = h.color_channels;
      m.color_channels = h.color_channels;
      m.colors.resize(ch * n);
      for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < ch; ++c) m.colors[ch * size_t(tr.order[i]) + c] = static_cast<uint8_t>(colors[f][ch * i + c]);
    }
  }
  return out;
}

Result<SegmentStats> inspect_segment(const uint8_t* payload, size_t size) {
  using namespace codec;
  SegmentHeader h;
  SegmentSections s;
  ULTRON_RETURN_IF_ERROR(parse_segment(payload, size, &h, &s));
  SegmentStats st;
  st.frames = h.frame_count;
  st.key_vertices = h.key_points;
  st.key_triangles = h.key_triangles;
  st.key_bytes = s.key_size;
  st.position_bytes = s.positions_size;
  st.attribute_bytes = s.normals_size + s.colors_size;
  st.grid_bits = h.grid.bits;
  st.grid_step = h.grid.delta();
  st.uvs = h.flags & kFlagUvs;
  st.normals = h.flags & kFlagNormals;
  st.color_channels = h.color_channels;
  return st;
}

Result<std::vector<uint8_t>> extract_key_frame(const uint8_t* payload, size_t size) {
  using namespace codec;
  SegmentHeader h;
  SegmentSections s;
  ULTRON_RETURN_IF_ERROR(parse_segment(payload, size, &h, &s));
  return std::vector<uint8_t>(s.key, s.key + s.key_size);
}

std::vector<uint8_t> encode_codec_config(const CodecOptions& o) {
  std::vector<uint8_t> out;
  ByteWriter w(out);
  w.u8(1);  // config version
  w.u8(static_cast<uint8_t>(o.position_bits));
  w.u8(static_cast<uint8_t>(o.uv_bits));
  w.u8(static_cast<uint8_t>(o.normal_bits));
  w.u8(static_cast<uint8_t>(o.compression_level));
  w.u8(o.grid == GridMode::kSegmentBox ? 1 : 0);
  return out;
}

Result<CodecOptions> decode_codec_config(const uint8_t* data, size_t size) {
  ByteReader r(data, size, "codec config");
  const uint8_t version = r.u8();
  CodecOptions o;
  o.position_bits = r.u8();
  o.uv_bits = r.u8();
  o.normal_bits = r.u8();
  o.compression_level = r.u8();
  const uint8_t grid = r.u8();
  ULTRON_RETURN_IF_ERROR(r.finish());
  if (version != 1) return unsupported("codec config version " + std::to_string(version));
  if (grid > 1) return corrupt("codec config: unknown grid mode " + std::to_string(grid));
  o.grid = grid ? GridMode::kSegmentBox : GridMode::kFinestFrame;
  return o;
}

}  // namespace ultron
