// encode_segment -> decode_segment on small sequences built from the input:
// positions (with coincident vertices), faces (with degenerate, duplicate and
// non-manifold ones), normals, UVs, colours, frame count, qp, grid mode and
// Draco level all come from the bytes. The encoder may refuse only what it
// documents (a grid Draco cannot express, no non-degenerate face); what it
// encodes must decode, exactly on the grid: frame f >= 1 positions are
// dequantize(quantize(input)) of each decoded point's source vertex, the key
// frame is within half a step, the faces are the input's non-degenerate
// faces, colours are exact, per-frame normals are their quantized values and
// key-frame UVs and normals are within Draco's quantization error. Frames
// the input marks as tracked (PositionCoding::kOnSurface, with a lambda from
// the input) may take a neighbouring grid value: within one step.
#include <algorithm>
#include <array>

#include "draco_key_frame.h"
#include "fuzz_util.h"
#include "segment_format.h"
#include "surface_rounding.h"
#include "ultron/codec.h"

using namespace ultron;

namespace {

// format-spec/codec.md, "Normals".
int32_t quantize_normal(float n, int bits) {
  const double max = double((1 << bits) - 1);
  return static_cast<int32_t>(std::floor((std::clamp(double(n), -1.0, 1.0) + 1.0) * 0.5 * max + 0.5));
}
float dequantize_normal(int32_t q, int bits) {
  return static_cast<float>(double(q) / double((1 << bits) - 1) * 2.0 - 1.0);
}

struct Sequence {
  std::vector<Mesh> frames;
  CodecOptions options;
  std::vector<PositionCoding> coding;  // per frame; frame 0 is the key
};

Sequence build(fuzz::Bytes& in) {
  Sequence s;
  CodecOptions& o = s.options;
  // Up to 16 bits: Draco's entropy coder clears a histogram of 2^bits
  // counters per attribute, which at 20-24 bits is most of an execution's
  // time (tests/codec covers those settings).
  o.position_bits = static_cast<int>(in.range(1, 16));
  o.uv_bits = static_cast<int>(in.range(1, 16));
  o.normal_bits = static_cast<int>(in.range(2, 16));
  o.compression_level = static_cast<int>(in.range(0, 10));
  o.grid = in.flag() ? GridMode::kSegmentBox : GridMode::kFinestFrame;
  static const float kScale[] = {1.f / 256, 1.f / 16, 1.f, 16.f};
  const float scale = kScale[in.u8() % 4];
  const uint32_t n = in.range(3, 64);
  const uint32_t frame_count = in.range(1, 6);
  const uint32_t triangles = in.range(1, 96);
  const uint8_t attributes = in.u8();

  Mesh key;
  for (uint32_t i = 0; i < 3 * n; ++i) key.positions.push_back(static_cast<int8_t>(in.u8()) * scale);
  for (uint32_t t = 0; t < 3 * triangles; ++t) key.triangles.push_back(in.u8() % n);
  if (attributes & 1)
    for (uint32_t i = 0; i < 3 * n; ++i) key.normals.push_back(static_cast<int8_t>(in.u8()) / 127.f);
  if (attributes & 2)
    for (uint32_t i = 0; i < 2 * n; ++i) key.uvs.push_back(in.u8() / 255.f);
  if (attributes & 4) {
    key.color_channels = (attributes & 8) ? 4 : 3;
    for (uint32_t i = 0; i < key.color_channels * n; ++i) key.colors.push_back(in.u8());
  }
  s.frames.push_back(key);
  for (uint32_t f = 1; f < frame_count; ++f) {
    Mesh m = s.frames.back();
    const uint8_t how = in.u8();
    switch (how % 3) {
      case 0:  // small motion
        for (float& x : m.positions) x += static_cast<int8_t>(in.u8()) * scale / 8;
        break;
      case 1:  // anything
        for (float& x : m.positions) x = static_cast<int8_t>(in.u8()) * scale;
        break;
      case 2: {  // a rigid shift
        const float d[3] = {static_cast<int8_t>(in.u8()) * scale, static_cast<int8_t>(in.u8()) * scale,
                            static_cast<int8_t>(in.u8()) * scale};
        for (size_t i = 0; i < m.positions.size(); ++i) m.positions[i] += d[i % 3];
        break;
      }
    }
    if ((how & 8) && m.has_normals())
      for (float& x : m.normals) x = static_cast<int8_t>(in.u8()) / 127.f;
    if ((how & 16) && m.has_colors())
      for (uint8_t& c : m.colors) c = in.u8();
    s.frames.push_back(std::move(m));
  }
  // Read last, so that inputs written before it build the same frames
  // (and, with no byte left, code them all exactly).
  const uint8_t tracked = in.u8();
  static const double kLambda[] = {0, 1, 20, 1e4};
  o.surface_lambda = kLambda[(tracked >> 6) & 3];
  for (uint32_t f = 0; f < frame_count; ++f)
    s.coding.push_back((f > 0 && ((tracked >> (f - 1)) & 1)) ? PositionCoding::kOnSurface : PositionCoding::kExact);
  return s;
}

void describe(const Sequence& s) {
  const CodecOptions& o = s.options;
  const Mesh& k = s.frames[0];
  std::fprintf(stderr, "qp %d qt %d qn %d cl %d grid %s; %zu frames of %zu vertices, %zu triangles%s%s%s\n",
               o.position_bits, o.uv_bits, o.normal_bits, o.compression_level,
               o.grid == GridMode::kSegmentBox ? "segment" : "frame", s.frames.size(), k.vertex_count(),
               k.triangle_count(), k.has_normals() ? ", normals" : "", k.has_uvs() ? ", uvs" : "",
               k.has_colors() ? (k.color_channels == 4 ? ", rgba" : ", rgb") : "");
}

bool has_proper_face(const Mesh& m) {
  for (size_t t = 0; t < m.triangles.size(); t += 3) {
    const uint32_t* f = &m.triangles[t];
    if (f[0] != f[1] && f[1] != f[2] && f[0] != f[2]) return true;
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes in(data, size);
  const Sequence s = build(in);
  const std::vector<Mesh>& input = s.frames;
  std::vector<const Mesh*> pointers;
  for (const Mesh& m : input) pointers.push_back(&m);

  if (std::getenv("FUZZ_VERBOSE")) describe(s);  // for triage: what the input built
  Result<EncodedSegment> e = encode_segment(pointers, s.options, s.coding);
  if (!e.ok()) {
    fuzz::check_error(e.status());
    const std::string& msg = e.status().message();
    const bool documented = msg.find("scale the model up") != std::string::npos ||
                            msg.find("lower --qp") != std::string::npos ||
                            msg.find("30-bit grid") != std::string::npos ||
                            (msg == "key frame has no non-degenerate triangle" && !has_proper_face(input[0]));
    FUZZ_CHECK(documented, "the encoder refused a valid sequence: " + msg);
    return 0;
  }
  const uint32_t frame_count = static_cast<uint32_t>(input.size());
  Result<std::vector<Mesh>> d = decode_segment(e->payload.data(), e->payload.size(), frame_count);
  FUZZ_CHECK(d.ok(), "what the encoder wrote does not decode: " + d.status().message());
  FUZZ_CHECK(d->size() == frame_count);

  codec::SegmentHeader h;
  codec::SegmentSections sections;
  FUZZ_CHECK(codec::parse_segment(e->payload.data(), e->payload.size(), &h, &sections).ok());
  const codec::SegmentGrid& g = h.grid;
  const std::vector<uint32_t>& source = e->source_vertex;
  FUZZ_CHECK(e->stats.key_vertices == source.size() && e->stats.frames == frame_count);

  // Key-frame UVs go through Draco's quantization: within half a step (Draco's
  // step is the largest UV extent over 2^qt - 1). Normals are Ultron's own,
  // exact on their grid in every frame.
  double uv_tolerance = 0;
  if (input[0].has_uvs()) {
    float lo[2] = {1e30f, 1e30f}, hi[2] = {-1e30f, -1e30f};
    for (size_t i = 0; i < input[0].uvs.size(); ++i)
      lo[i % 2] = std::min(lo[i % 2], input[0].uvs[i]), hi[i % 2] = std::max(hi[i % 2], input[0].uvs[i]);
    const double range = std::max(hi[0] - lo[0], hi[1] - lo[1]);
    uv_tolerance = 0.51 * range / double((1u << s.options.uv_bits) - 1) + 1e-5;
  }

  // Faces: the input's non-degenerate faces, as a multiset, orientation kept
  // but for a fin wound both ways, which Draco's Edgebreaker decodes wound
  // alike (codec.md, key_frame; the check itself is tested in
  // KeyFrameFaces.OnlyAFinWoundBothWaysMayComeBackWoundAlike).
  std::vector<uint32_t> want, got;
  for (size_t t = 0; t < input[0].triangles.size(); t += 3) {
    const uint32_t* f = &input[0].triangles[t];
    if (f[0] != f[1] && f[1] != f[2] && f[0] != f[2]) want.insert(want.end(), f, f + 3);
  }
  const Mesh& d0 = d->front();
  for (size_t t = 0; t < d0.triangles.size(); ++t) {
    FUZZ_CHECK(d0.triangles[t] < source.size());
    got.push_back(source[d0.triangles[t]]);
  }
  FUZZ_CHECK(codec::same_faces_but_fin_windings(want, got), "decoded faces are not the input's");

  for (uint32_t f = 0; f < frame_count; ++f) {
    const Mesh& m = (*d)[f];
    const Mesh& src = input[f];
    FUZZ_CHECK(m.vertex_count() == source.size() && m.triangles == d0.triangles);
    for (size_t p = 0; p < source.size(); ++p) {
      const uint32_t v = source[p];
      FUZZ_CHECK(v < src.vertex_count());
      for (int c = 0; c < 3; ++c) {
        const float x = src.positions[3 * v + c], y = m.positions[3 * p + c];
        if (f > 0 && s.coding[f] == PositionCoding::kOnSurface && s.options.surface_lambda > 0) {
          const double ulps = 8 * 1.1920929e-7 * (std::fabs(g.origin[c]) + g.range + std::fabs(x));
          FUZZ_CHECK(std::fabs(double(y) - x) <= codec::kSurfaceReach * g.delta() + ulps,
                     "tracked frame " + std::to_string(f) + " point " + std::to_string(p) + " moved over a step");
        } else if (f > 0) {
          FUZZ_CHECK(y == g.dequantize(g.quantize(x, c), c),
                     "frame " + std::to_string(f) + " point " + std::to_string(p) + " is off the grid");
        } else {
          // Half a step, plus the float rounding of Draco's quantization and
          // of q * delta + origin (a point exactly between two grid values
          // is 0.5 delta away, and the roundings add a few ulps).
          const double ulps = 8 * 1.1920929e-7 * (std::fabs(g.origin[c]) + g.range + std::fabs(x));
          FUZZ_CHECK(std::fabs(double(y) - x) <= 0.5 * g.delta() + ulps, "key frame point " + std::to_string(p));
        }
      }
      FUZZ_CHECK(m.color_channels == src.color_channels);
      for (int c = 0; c < src.color_channels; ++c)
        FUZZ_CHECK(m.colors[src.color_channels * p + c] == src.colors[src.color_channels * v + c], "colour");
      FUZZ_CHECK(m.has_normals() == src.has_normals() && m.has_uvs() == src.has_uvs());
      for (int c = 0; c < 2 && src.has_uvs(); ++c)
        FUZZ_CHECK(std::fabs(double(m.uvs[2 * p + c]) - src.uvs[2 * v + c]) <= uv_tolerance, "uv");
      if (src.has_normals()) {
        for (int c = 0; c < 3; ++c)
          FUZZ_CHECK(m.normals[3 * p + c] ==
                         dequantize_normal(quantize_normal(src.normals[3 * v + c], s.options.normal_bits),
                                           s.options.normal_bits),
                     "normal");
      }
    }
  }
  return 0;
}
