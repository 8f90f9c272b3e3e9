// SegmentEncoder: the key frame through Draco at the start, then every frame
// coded when it arrives, in the decoded key frame's point order.
#include <algorithm>
#include <cmath>

#include "attribute_coder.h"
#include "draco_key_frame.h"
#include "position_coder.h"
#include "segment_format.h"
#include "ultron/codec.h"

namespace ultron {
namespace codec {

constexpr double kLiveStepScale = 0.95;
// A frame joins a live segment only while the segment's step is at most this
// many times the frame's own per-frame Draco step at --qp (a frame up to 24%
// smaller than the key). 1.0 would hold every frame to per-frame Draco's
// precision, at +23% bytes on sumner-horse-gallop and +13% on
// chicken-crossing, whose frames shrink by 5-24% in a segment; 1.25 changes
// no byte of the three constant-connectivity sequences.
constexpr double kMaxStepOverDraco = 1.25;

int32_t quantize_normal(float n, int bits) {
  const double max = double((1 << bits) - 1);
  return static_cast<int32_t>(std::floor((std::clamp(double(n), -1.0, 1.0) + 1.0) * 0.5 * max + 0.5));
}

float dequantize_normal(int32_t q, int bits) {
  return static_cast<float>(double(q) / double((1 << bits) - 1) * 2.0 - 1.0);
}

}  // namespace codec

SegmentBounds bounds_of(const std::vector<const Mesh*>& frames) {
  SegmentBounds b;
  for (size_t f = 0; f < frames.size(); ++f) {
    const Bounds fb = compute_bounds(*frames[f]);
    for (int k = 0; k < 3; ++k) {
      b.min[k] = f ? std::min(b.min[k], fb.min[k]) : fb.min[k];
      b.max[k] = f ? std::max(b.max[k], fb.max[k]) : fb.max[k];
    }
    if (fb.max_extent() > 0 && (b.finest_extent == 0 || fb.max_extent() < b.finest_extent)) b.finest_extent = fb.max_extent();
  }
  return b;
}

struct SegmentEncoder::Impl {
  CodecOptions options;
  Mesh key;  // what frames are checked against (connectivity, attributes, UVs)
  std::vector<char> on_faces;  // of the key's vertices (vertices_on_faces)
  codec::SegmentGrid grid;
  bool grid_from_key = false;  // a live segment's: fixed before the other frames were seen
  codec::SegmentHeader header;
  codec::EncodedKeyFrame kf;
  codec::Traversal tr;
  std::unique_ptr<codec::PositionEncoder> positions;
  // Normals and colours: every frame is coded; if none changed from the key
  // frame's, only frame 0 is kept.
  std::unique_ptr<codec::AttributeEncoder> normals, colors;
  std::vector<int32_t> normals0, colors0;
  bool normals_vary = false, colors_vary = false;
  uint32_t frames = 0;
  std::vector<int32_t> scratch;

  // The attribute values of mesh `m`, in traversal order.
  void quantized_normals(const Mesh& m, std::vector<int32_t>* out) const {
    out->resize(3 * tr.size());
    for (size_t i = 0; i < tr.size(); ++i)
      for (int c = 0; c < 3; ++c)
        (*out)[3 * i + c] = codec::quantize_normal(m.normals[3 * size_t(kf.source_vertex[tr.order[i]]) + c], header.normal_bits);
  }
  void color_values(const Mesh& m, std::vector<int32_t>* out) const {
    const int ch = header.color_channels;
    out->resize(ch * tr.size());
    for (size_t i = 0; i < tr.size(); ++i)
      for (int c = 0; c < ch; ++c) (*out)[ch * i + c] = m.colors[ch * size_t(kf.source_vertex[tr.order[i]]) + c];
  }
};

SegmentEncoder::SegmentEncoder() : impl_(std::make_unique<Impl>()) {}
SegmentEncoder::~SegmentEncoder() = default;
uint32_t SegmentEncoder::frames() const { return impl_->frames; }

Status check_codec_options(const CodecOptions& options) {
  using namespace codec;
  // Each is refused here, before the first frame, not by the first key's
  // coding (QA: position_bits 0 passed create() and then every frame failed).
  if (options.position_bits < 1 || options.position_bits > 24) return invalid_argument("--qp must be in 1..24");
  if (options.compression_level < 0 || options.compression_level > 10) return invalid_argument("--cl must be in 0..10");
  if (options.uv_bits < 1 || options.uv_bits > kMaxUvBits)
    return invalid_argument("--qt must be in 1.." + std::to_string(kMaxUvBits));
  if (options.normal_bits < 2 || options.normal_bits > 16) return invalid_argument("--qn must be in 2..16");
  if (!(options.grid_margin >= 0 && options.grid_margin <= 16)) return invalid_argument("grid margin must be in [0, 16]");
  if (!(options.surface_lambda >= 0 && options.surface_lambda <= 1e6))
    return invalid_argument("--tracked-lambda must be in [0, 1e6]");
  return ok_status();
}

namespace {

// A live segment's box: the key's grown by grid_margin on every side.
SegmentBounds key_bounds(const Mesh& key, const CodecOptions& options) {
  SegmentBounds b;
  const Bounds kb = compute_bounds(key);
  const double margin = options.grid_margin * kb.max_extent();
  for (int k = 0; k < 3; ++k) b.min[k] = kb.min[k] - margin, b.max[k] = kb.max[k] + margin;
  // 5% finer than the key frame's Draco step: frames whose extent is up to
  // 5% smaller than the key's still get a step no coarser than per-frame
  // Draco's (measured: +1.9% bytes on vlasic-samba, max error 0.00145 ->
  // 0.00139 against Draco's 0.00143).
  b.finest_extent = kb.max_extent() * codec::kLiveStepScale;
  return b;
}

Result<codec::SegmentGrid> segment_grid(const SegmentBounds& b, const CodecOptions& options) {
  ULTRON_ASSIGN_OR_RETURN(codec::SegmentGrid grid, codec::choose_grid(b, options.position_bits, options.grid));
  if (grid.bits > codec::kMaxGridBits) return invalid_argument("segment needs a grid of more than 22 bits: lower --qp");
  return grid;
}

}  // namespace

Status check_key_frame(const Mesh& key, const CodecOptions& options) {
  ULTRON_RETURN_IF_ERROR(validate_mesh(key));
  ULTRON_RETURN_IF_ERROR(check_codec_options(options));
  bool any = false;
  for (size_t t = 0; t < key.triangle_count() && !any; ++t) {
    const uint32_t* f = &key.triangles[3 * t];
    any = f[0] != f[1] && f[1] != f[2] && f[0] != f[2];
  }
  if (!any) return invalid_argument("key frame has no non-degenerate triangle (each repeats a corner)");
  return segment_grid(key_bounds(key, options), options).status();
}

Result<std::unique_ptr<SegmentEncoder>> SegmentEncoder::start(const Mesh& key, const CodecOptions& options,
                                                               const SegmentBounds* bounds) {
  using namespace codec;
  ULTRON_RETURN_IF_ERROR(validate_mesh(key).with_context("key frame"));
  ULTRON_RETURN_IF_ERROR(check_codec_options(options));
  std::unique_ptr<SegmentEncoder> e(new SegmentEncoder());
  Impl& s = *e->impl_;
  s.options = options;
  s.key = key;
  s.on_faces = vertices_on_faces(key);
  s.grid_from_key = !bounds;
  ULTRON_ASSIGN_OR_RETURN(s.grid, segment_grid(bounds ? *bounds : key_bounds(key, options), options));

  KeyFrameContent content;
  content.uvs = key.has_uvs();
  content.uv_bits = options.uv_bits;
  SegmentHeader& h = s.header;
  h.flags = static_cast<uint8_t>((key.has_uvs() ? kFlagUvs : 0) | (key.has_normals() ? kFlagNormals : 0) |
                                 (key.has_colors() ? kFlagColors : 0));
  h.color_channels = key.color_channels;
  h.normal_bits = key.has_normals() ? static_cast<uint8_t>(options.normal_bits) : 0;
  h.grid = s.grid;
  ULTRON_ASSIGN_OR_RETURN(s.kf, encode_key_frame(key, s.grid, content, options.compression_level));
  s.tr = make_traversal(s.kf.decoded.point_count(), s.kf.decoded.triangles);
  h.key_points = static_cast<uint32_t>(s.kf.decoded.point_count());
  h.key_triangles = static_cast<uint32_t>(s.kf.decoded.triangles.size() / 3);

  std::vector<int32_t> frame0(3 * s.tr.size());
  for (size_t i = 0; i < s.tr.size(); ++i)
    for (int c = 0; c < 3; ++c) frame0[3 * i + c] = s.kf.decoded.positions[3 * size_t(s.tr.order[i]) + c];
  s.positions = std::make_unique<PositionEncoder>(s.tr, frame0);
  if (key.has_normals()) {
    s.normals = std::make_unique<AttributeEncoder>(s.tr, 3, (1 << h.normal_bits) - 1);
    s.quantized_normals(key, &s.normals0);
    s.normals->add_frame(s.normals0);
  }
  if (key.has_colors()) {
    s.colors = std::make_unique<AttributeEncoder>(s.tr, h.color_channels, 255);
    s.color_values(key, &s.colors0);
    s.colors->add_frame(s.colors0);
  }
  s.frames = 1;
  return e;
}

Status SegmentEncoder::accepts(const Mesh& m) const {
  const Impl& s = *impl_;
  if (!same_connectivity(s.key, m)) return invalid_argument("connectivity differs from the key frame's");
  if (!same_attribute_layout(s.key, m)) return invalid_argument("attributes or texture coordinates differ from the key frame's");
  const double half = 0.5 * double(s.grid.delta());
  for (size_t i = 0; i < m.positions.size(); ++i) {
    // A vertex on no face is not coded: it may be anywhere (NaN excepted).
    if (!s.on_faces.empty() && !s.on_faces[i / 3] && std::isfinite(m.positions[i])) continue;
    const int axis = static_cast<int>(i % 3);
    const double x = m.positions[i];
    if (!std::isfinite(x)) return invalid_argument("vertex " + std::to_string(i / 3) + " has a non-finite coordinate");
    const double lo = double(s.grid.origin[axis]) - half;
    const double hi = double(s.grid.origin[axis]) + double(s.grid.max_value()) * s.grid.delta() + half;
    if (x < lo || x > hi) return invalid_argument("vertex " + std::to_string(i / 3) + " leaves the segment's grid");
  }
  // A frame much smaller than the key inside its box would be coded far
  // coarser than per-frame Draco codes it: one scaled by 1/1000 collapsed
  // onto a few grid points, degenerate triangles and all. (A grid chosen
  // from all the frames has every one's step already; a frame of one point
  // has none, as choose_grid has not.)
  if (s.grid_from_key && s.options.grid == GridMode::kFinestFrame) {
    const double own_step = compute_bounds(m).max_extent() / double((1u << s.options.position_bits) - 1);
    if (own_step > 0 && double(s.grid.delta()) > codec::kMaxStepOverDraco * own_step)
      return invalid_argument("the frame is finer than the segment's grid (smaller than the key frame)");
  }
  return ok_status();
}

Status SegmentEncoder::add(const Mesh& m, PositionCoding coding) {
  Impl& s = *impl_;
  if (!s.positions) return invalid_argument("segment already finished");
  ULTRON_RETURN_IF_ERROR(accepts(m).with_context("frame " + std::to_string(s.frames) + " of the segment"));
  const size_t n = s.tr.size();
  s.scratch.resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t src = s.kf.source_vertex[s.tr.order[i]];
    for (int c = 0; c < 3; ++c) s.scratch[3 * i + c] = s.grid.quantize(m.positions[3 * size_t(src) + c], c);
  }
  if (coding == PositionCoding::kOnSurface && s.options.surface_lambda > 0) {
    const codec::SurfaceFrame surface = codec::make_surface_frame(m, s.grid, s.tr, s.kf.source_vertex, s.options.surface_lambda);
    s.positions->add_frame(&s.scratch, &surface);
  } else {
    s.positions->add_frame(&s.scratch);
  }
  if (s.normals) {
    s.quantized_normals(m, &s.scratch);
    s.normals_vary |= s.scratch != s.normals0;
    s.normals->add_frame(s.scratch);
  }
  if (s.colors) {
    s.color_values(m, &s.scratch);
    s.colors_vary |= s.scratch != s.colors0;
    s.colors->add_frame(s.scratch);
  }
  ++s.frames;
  return ok_status();
}

Result<EncodedSegment> SegmentEncoder::finish() {
  using namespace codec;
  Impl& s = *impl_;
  if (!s.positions) return invalid_argument("segment already finished");
  SegmentHeader& h = s.header;
  h.frame_count = s.frames;
  h.predictor = s.positions->params();
  std::vector<uint8_t> positions = s.positions->finish();
  s.positions.reset();
  // An attribute that never changed keeps only its frame 0.
  auto close_attribute = [&](std::unique_ptr<AttributeEncoder>& enc, bool vary, const std::vector<int32_t>& first,
                             int comps, int32_t max, uint8_t vary_flag) {
    if (!enc) return std::vector<uint8_t>();
    if (vary || s.frames == 1) {
      if (vary) h.flags |= vary_flag;
      return enc->finish();
    }
    AttributeEncoder once(s.tr, comps, max);
    once.add_frame(first);
    return once.finish();
  };
  std::vector<uint8_t> normals = close_attribute(s.normals, s.normals_vary, s.normals0, 3, (1 << h.normal_bits) - 1, kFlagNormalsVary);
  std::vector<uint8_t> colors = close_attribute(s.colors, s.colors_vary, s.colors0, h.color_channels, 255, kFlagColorsVary);

  EncodedSegment out;
  write_segment(out.payload, h, s.kf.bytes, s.frames > 1 ? positions : std::vector<uint8_t>(), normals, colors);
  out.stats.frames = h.frame_count;
  out.stats.key_vertices = h.key_points;
  out.stats.key_triangles = h.key_triangles;
  out.stats.key_bytes = s.kf.bytes.size();
  out.stats.position_bytes = s.frames > 1 ? positions.size() : 0;
  out.stats.attribute_bytes = normals.size() + colors.size();
  out.stats.grid_bits = s.grid.bits;
  out.stats.grid_step = s.grid.delta();
  out.source_vertex = s.kf.source_vertex;
  return out;
}

Result<EncodedSegment> encode_segment(const std::vector<const Mesh*>& frames, const CodecOptions& options,
                                      const std::vector<PositionCoding>& coding) {
  if (frames.empty()) return invalid_argument("a segment needs at least one frame");
  if (!coding.empty() && coding.size() != frames.size())
    return invalid_argument("one position coding per frame of the segment, or none");
  for (size_t f = 0; f < frames.size(); ++f)
    ULTRON_RETURN_IF_ERROR(validate_mesh(*frames[f]).with_context(f ? "frame " + std::to_string(f) + " of the segment" : "key frame"));
  const SegmentBounds b = bounds_of(frames);
  ULTRON_ASSIGN_OR_RETURN(std::unique_ptr<SegmentEncoder> enc, SegmentEncoder::start(*frames[0], options, &b));
  for (size_t f = 1; f < frames.size(); ++f)
    ULTRON_RETURN_IF_ERROR(enc->add(*frames[f], coding.empty() ? PositionCoding::kExact : coding[f]));
  return enc->finish();
}

}  // namespace ultron
