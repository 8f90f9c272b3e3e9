// encode_segment: the key frame through Draco, then every frame in the
// decoded key frame's point order.
#include <algorithm>
#include <cmath>

#include "attribute_coder.h"
#include "draco_key_frame.h"
#include "position_coder.h"
#include "segment_format.h"
#include "ultron/codec.h"

namespace ultron {
namespace codec {
namespace {

Status check_frames(const std::vector<const Mesh*>& frames) {
  if (frames.empty()) return invalid_argument("a segment needs at least one frame");
  const Mesh& key = *frames[0];
  ULTRON_RETURN_IF_ERROR(validate_mesh(key).with_context("key frame"));
  for (size_t f = 1; f < frames.size(); ++f) {
    const Mesh& m = *frames[f];
    const std::string where = "frame " + std::to_string(f) + " of the segment";
    if (!same_connectivity(key, m)) return invalid_argument(where + " does not share the key frame's connectivity");
    ULTRON_RETURN_IF_ERROR(validate_mesh(m).with_context(where));
    if (m.has_normals() != key.has_normals() || m.color_channels != key.color_channels)
      return invalid_argument(where + " does not carry the key frame's attributes");
    if (m.uvs != key.uvs) return invalid_argument(where + " has other texture coordinates than the key frame");
  }
  return ok_status();
}

int32_t quantize_normal(float n, int bits) {
  const double max = double((1 << bits) - 1);
  const double q = std::floor((std::clamp(double(n), -1.0, 1.0) + 1.0) * 0.5 * max + 0.5);
  return static_cast<int32_t>(q);
}

}  // namespace

float dequantize_normal(int32_t q, int bits) {
  return static_cast<float>(double(q) / double((1 << bits) - 1) * 2.0 - 1.0);
}

}  // namespace codec

Result<EncodedSegment> encode_segment(const std::vector<const Mesh*>& frames, const CodecOptions& options) {
  using namespace codec;
  ULTRON_RETURN_IF_ERROR(check_frames(frames));
  if (options.uv_bits < 1 || options.uv_bits > kMaxUvBits)
    return invalid_argument("--qt must be in 1.." + std::to_string(kMaxUvBits));
  if (options.normal_bits < 2 || options.normal_bits > 16) return invalid_argument("--qn must be in 2..16");
  const Mesh& key = *frames[0];
  ULTRON_ASSIGN_OR_RETURN(SegmentGrid grid, choose_grid(frames, options.position_bits, options.grid));
  if (grid.bits > kMaxGridBits) return invalid_argument("segment needs a grid of more than 22 bits: lower --qp");

  // Attributes that change within the segment are coded per frame; constant
  // ones go into the key frame once.
  bool normals_vary = false, colors_vary = false;
  for (const Mesh* m : frames) {
    normals_vary |= m->normals != key.normals;
    colors_vary |= m->colors != key.colors;
  }
  SegmentHeader h;
  KeyFrameContent content;
  content.normals = key.has_normals() && !normals_vary;
  content.uvs = key.has_uvs();
  content.colors = key.has_colors() && !colors_vary;
  content.color_channels = key.color_channels;
  content.normal_bits = options.normal_bits;
  content.uv_bits = options.uv_bits;
  h.flags = static_cast<uint8_t>((content.normals ? kFlagKeyNormals : 0) | (content.uvs ? kFlagKeyUvs : 0) |
                                 (content.colors ? kFlagKeyColors : 0) |
                                 (key.has_normals() && normals_vary ? kFlagFrameNormals : 0) |
                                 (key.has_colors() && colors_vary ? kFlagFrameColors : 0));
  h.color_channels = key.color_channels;
  h.normal_bits = (h.flags & kFlagFrameNormals) ? static_cast<uint8_t>(options.normal_bits) : 0;
  h.grid = grid;
  h.frame_count = static_cast<uint32_t>(frames.size());

  ULTRON_ASSIGN_OR_RETURN(EncodedKeyFrame kf, encode_key_frame(key, grid, content, options.compression_level));
  const Traversal tr = make_traversal(kf.decoded.point_count(), kf.decoded.triangles);
  h.key_points = static_cast<uint32_t>(kf.decoded.point_count());
  h.key_triangles = static_cast<uint32_t>(kf.decoded.triangles.size() / 3);

  // Every frame in traversal order; frame 0 as Draco decoded it.
  const size_t n = tr.size();
  std::vector<std::vector<int32_t>> positions(frames.size(), std::vector<int32_t>(3 * n));
  for (size_t i = 0; i < n; ++i) {
    const uint32_t p = tr.order[i], src = kf.source_vertex[p];
    for (int c = 0; c < 3; ++c) {
      positions[0][3 * i + c] = kf.decoded.positions[3 * size_t(p) + c];
      for (size_t f = 1; f < frames.size(); ++f)
        positions[f][3 * i + c] = grid.quantize(frames[f]->positions[3 * size_t(src) + c], c);
    }
  }
  EncodedPositions coded = encode_positions(tr, positions);
  h.predictor = coded.params;

  std::vector<uint8_t> normals, colors;
  if (h.flags & kFlagFrameNormals) {
    std::vector<std::vector<int32_t>> q(frames.size(), std::vector<int32_t>(3 * n));
    for (size_t f = 0; f < frames.size(); ++f)
      for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c)
          q[f][3 * i + c] = quantize_normal(frames[f]->normals[3 * size_t(kf.source_vertex[tr.order[i]]) + c], h.normal_bits);
    normals = encode_attribute_frames(tr, 3, (1 << h.normal_bits) - 1, q);
  }
  if (h.flags & kFlagFrameColors) {
    const int ch = h.color_channels;
    std::vector<std::vector<int32_t>> q(frames.size(), std::vector<int32_t>(ch * n));
    for (size_t f = 0; f < frames.size(); ++f)
      for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < ch; ++c) q[f][ch * i + c] = frames[f]->colors[ch * size_t(kf.source_vertex[tr.order[i]]) + c];
    colors = encode_attribute_frames(tr, ch, 255, q);
  }

  EncodedSegment out;
  write_segment(out.payload, h, kf.bytes, coded.bytes, normals, colors);
  out.stats.frames = h.frame_count;
  out.stats.key_vertices = h.key_points;
  out.stats.key_triangles = h.key_triangles;
  out.stats.key_bytes = kf.bytes.size();
  out.stats.position_bytes = coded.bytes.size();
  out.stats.attribute_bytes = normals.size() + colors.size();
  out.stats.grid_bits = grid.bits;
  out.stats.grid_step = grid.delta();
  out.source_vertex = std::move(kf.source_vertex);
  return out;
}

}  // namespace ultron
