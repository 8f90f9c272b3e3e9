#include "draco_key_frame.h"

#include "point_matching.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <memory>

#include "draco/compression/config/compression_shared.h"
#include "draco/compression/config/encoder_options.h"
#include "draco/compression/decode.h"
#include "draco/compression/mesh/mesh_edgebreaker_encoder.h"
#include "draco/compression/mesh/mesh_sequential_encoder.h"
#include "draco/mesh/mesh.h"

namespace ultron::codec {
namespace {

struct DracoMesh {
  draco::Mesh mesh;
  int position_id = -1, uv_id = -1;
  std::vector<uint32_t> kept_triangles;  // source triangles Draco is given, 3 per face
  std::vector<uint32_t> point_source;    // Draco point -> source vertex
};

int add_attribute(draco::Mesh& m, draco::GeometryAttribute::Type type, int components, draco::DataType dt,
                  size_t bytes_per_component, const void* values, size_t count) {
  draco::GeometryAttribute ga;
  ga.Init(type, nullptr, static_cast<uint8_t>(components), dt, false, static_cast<int64_t>(components * bytes_per_component), 0);
  const int id = m.AddAttribute(ga, true, static_cast<uint32_t>(count));
  const auto* p = static_cast<const uint8_t*>(values);
  for (size_t i = 0; i < count; ++i)
    m.attribute(id)->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)),
                                       p + i * components * bytes_per_component);
  return id;
}

// Every source vertex is its own point (no deduplication), so coincident
// vertices stay distinct and can move apart in later frames. With `compact`,
// only the vertices some kept face uses become points, in source order:
// Draco's sequential decoder rejects a mesh of more than 3 points per face
// ("Failed to decode geometry data"), which unreferenced vertices can make.
std::unique_ptr<DracoMesh> build_draco_mesh(const Mesh& key, const KeyFrameContent& content, bool compact) {
  auto d = std::make_unique<DracoMesh>();
  for (size_t t = 0; t < key.triangle_count(); ++t) {
    const uint32_t* f = &key.triangles[3 * t];
    // A face that repeats a vertex stays degenerate whatever the vertices do: Draco drops it, so do we.
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;
    d->kept_triangles.insert(d->kept_triangles.end(), f, f + 3);
  }
  std::vector<uint32_t> point_of(key.vertex_count(), UINT32_MAX);
  if (compact) {
    for (uint32_t v : d->kept_triangles) point_of[v] = 0;
    for (uint32_t v = 0; v < point_of.size(); ++v) {
      if (point_of[v] == UINT32_MAX) continue;
      point_of[v] = static_cast<uint32_t>(d->point_source.size());
      d->point_source.push_back(v);
    }
  } else {
    for (uint32_t v = 0; v < point_of.size(); ++v) point_of[v] = v, d->point_source.push_back(v);
  }
  const size_t n = d->point_source.size();
  const std::vector<uint32_t>& src = d->point_source;
  d->mesh.set_num_points(static_cast<uint32_t>(n));
  d->position_id = add_attribute(d->mesh, draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32, 4,
                                 gather_vertex_values(key.positions, 3, src).data(), n);
  if (content.uvs)
    d->uv_id = add_attribute(d->mesh, draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32, 4,
                             gather_vertex_values(key.uvs, 2, src).data(), n);
  for (size_t t = 0; t < d->kept_triangles.size(); t += 3) {
    draco::Mesh::Face face;
    for (int k = 0; k < 3; ++k) face[k] = draco::PointIndex(point_of[d->kept_triangles[t + k]]);
    d->mesh.AddFace(face);
  }
  return d;
}

draco::EncoderOptions encoder_options(const DracoMesh& d, const SegmentGrid& grid, const KeyFrameContent& content,
                                      int compression_level, int method) {
  draco::EncoderOptions o = draco::EncoderOptions::CreateDefaultOptions();
  const int speed = 10 - std::clamp(compression_level, 0, 10);
  o.SetSpeed(speed, speed);
  o.SetGlobalInt("encoding_method", method);
  o.SetAttributeInt(d.position_id, "quantization_bits", grid.bits);
  o.SetAttributeVector(d.position_id, "quantization_origin", 3, grid.origin);
  o.SetAttributeFloat(d.position_id, "quantization_range", grid.range);
  if (d.uv_id >= 0) o.SetAttributeInt(d.uv_id, "quantization_bits", content.uv_bits);
  return o;
}

std::array<uint32_t, 3> reversed(const std::array<uint32_t, 3>& t) { return rotated_triangle(t[0], t[2], t[1]); }

// The UVs Draco carries are its own values for each point: through `source`
// they must be the source vertex's, within Draco's quantization error.
// Without this a wrong guess between coincident vertices that the faces cannot
// tell apart would pass and put one vertex's UV on the other.
Status verify_uvs(const Mesh& key, const KeyFrameContent& content, const DecodedKeyFrame& decoded,
                  const std::vector<uint32_t>& source) {
  if (!content.uvs) return ok_status();
  float lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (size_t i = 0; i < key.uvs.size(); ++i) lo[i % 2] = std::min(lo[i % 2], key.uvs[i]), hi[i % 2] = std::max(hi[i % 2], key.uvs[i]);
  const double range = std::max<double>(hi[0] - lo[0], hi[1] - lo[1]);
  const double scale = std::max({range, std::fabs(double(lo[0])), std::fabs(double(hi[0])), std::fabs(double(lo[1])),
                                 std::fabs(double(hi[1])), 1e-30});
  const double tolerance = 0.51 * range / double((1u << content.uv_bits) - 1) + 1e-5 * scale;
  for (size_t p = 0; p < source.size(); ++p)
    for (int c = 0; c < 2; ++c)
      if (std::fabs(double(decoded.uvs[2 * p + c]) - key.uvs[2 * source[p] + c]) > tolerance)
        return corrupt("key frame: a decoded point has another vertex's texture coordinates");
  return ok_status();
}

// Checks that the decoded key frame, read through `source`, is the key frame:
// the same faces (as a multiset, orientation kept but for fins wound both
// ways, above), each point on the grid cell of its source vertex (Draco's
// float quantization may round the other way at a cell boundary) and
// carrying its UVs.
Status verify_mapping(const Mesh& key, const SegmentGrid& grid, const KeyFrameContent& content, const DracoMesh& d,
                      const DecodedKeyFrame& decoded, const std::vector<uint32_t>& source) {
  if (source.size() != decoded.point_count()) return corrupt("key frame: point map has the wrong size");
  for (size_t p = 0; p < source.size(); ++p) {
    if (source[p] >= key.vertex_count()) return corrupt("key frame: point maps outside the mesh");
    for (int k = 0; k < 3; ++k) {
      const int32_t mine = grid.quantize(key.positions[3 * source[p] + k], k);
      if (std::abs(mine - decoded.positions[3 * p + k]) > 1) return corrupt("key frame: decoded point off its vertex");
    }
  }
  if (decoded.triangles.size() != d.kept_triangles.size()) return corrupt("key frame: Draco changed the face count");
  std::vector<uint32_t> got(decoded.triangles.size());
  for (size_t i = 0; i < got.size(); ++i) got[i] = source[decoded.triangles[i]];
  if (!same_faces_but_fin_windings(d.kept_triangles, got))
    return corrupt("key frame: decoded faces differ from the source faces");
  return verify_uvs(key, content, decoded, source);
}

}  // namespace

// Edgebreaker decodes two faces on the same three vertices wound both ways (a
// zero-volume fin, which simplification leaves where it closes a small
// pocket) as that face twice, wound alike. That is still the key's surface,
// and the sequential method it would otherwise fall back to took 116 KB for
// a key Edgebreaker codes in 19 KB (KeySimplification.AKeyWithAFinStays...).
// Any other difference in winding still fails: a wrong guess between
// coincident vertices can turn a face too.
bool same_faces_but_fin_windings(const std::vector<uint32_t>& want_triangles, const std::vector<uint32_t>& got_triangles) {
  auto faces = [](const std::vector<uint32_t>& tris) {
    std::vector<std::array<uint32_t, 3>> out;
    for (size_t t = 0; t + 2 < tris.size(); t += 3) out.push_back(rotated_triangle(tris[t], tris[t + 1], tris[t + 2]));
    std::sort(out.begin(), out.end());
    return out;
  };
  const std::vector<std::array<uint32_t, 3>> want = faces(want_triangles), got = faces(got_triangles);
  if (want == got) return true;
  if (want.size() != got.size()) return false;
  // Multisets: each face `got` lacks must have its reverse in `want` (a fin),
  // and `got` must hold those reverses instead, as many times.
  std::vector<std::array<uint32_t, 3>> lost, gained;
  std::set_difference(want.begin(), want.end(), got.begin(), got.end(), std::back_inserter(lost));
  std::set_difference(got.begin(), got.end(), want.begin(), want.end(), std::back_inserter(gained));
  for (std::array<uint32_t, 3>& f : lost) {
    if (!std::binary_search(want.begin(), want.end(), reversed(f))) return false;
    f = reversed(f);
  }
  std::sort(lost.begin(), lost.end());
  return lost == gained;
}

// Which source vertex each decoded point is, read off Draco itself: the same
// mesh encoded again with each point's position replaced by its source
// vertex's number (three 11-bit digits, on a grid of step 1: exact), then
// decoded. Edgebreaker's traversal follows the faces, not the values, so the
// points come out in the order of the real encoding (verify_mapping checks the
// map against that decode). For meshes whose points the matcher cannot tell
// apart: many vertices in one grid cell at a low --qp (tvm-basketball's frame
// 0 at --qp 7, whose sequential fallback took 249721 bytes against
// draco_encoder's 16777). A mark in an attribute of its own would not do:
// with a second attribute Draco decodes the points in another order.
Result<std::vector<uint32_t>> numbered_point_order(const DracoMesh& d, draco::EncoderOptions options) {
  constexpr int kDigitBits = 11;
  constexpr uint32_t kDigits = 1u << kDigitBits;
  draco::Mesh numbered;
  numbered.Copy(d.mesh);
  draco::PointAttribute* position = numbered.attribute(d.position_id);
  for (uint32_t p = 0; p < d.point_source.size(); ++p) {
    const uint64_t v = d.point_source[p];
    const float digits[3] = {float(v % kDigits), float(v / kDigits % kDigits), float(v / kDigits / kDigits)};
    position->SetAttributeValue(position->mapped_index(draco::PointIndex(p)), digits);
  }
  const float origin[3] = {0, 0, 0};
  options.SetAttributeInt(d.position_id, "quantization_bits", kDigitBits);
  options.SetAttributeVector(d.position_id, "quantization_origin", 3, origin);
  options.SetAttributeFloat(d.position_id, "quantization_range", float(kDigits - 1));
  draco::MeshEdgebreakerEncoder encoder;
  encoder.SetMesh(numbered);
  draco::EncoderBuffer buffer;
  if (const draco::Status st = encoder.Encode(options, &buffer); !st.ok())
    return corrupt(std::string("Draco could not encode the numbered key frame: ") + st.error_msg());
  draco::DecoderBuffer in;
  in.Init(buffer.data(), buffer.size());
  draco::Decoder decoder;
  decoder.SetSkipAttributeTransform(draco::GeometryAttribute::POSITION);
  auto result = decoder.DecodeMeshFromBuffer(&in);
  if (!result.ok()) return corrupt(std::string("numbered key frame: Draco: ") + result.status().error_msg());
  const std::unique_ptr<draco::Mesh> m = std::move(result).value();
  const draco::PointAttribute* got = m->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (!got || got->num_components() != 3) return corrupt("numbered key frame: no positions");
  std::vector<uint32_t> source(m->num_points());
  for (uint32_t p = 0; p < m->num_points(); ++p) {
    int32_t q[3];
    if (!got->ConvertValue<int32_t, 3>(got->mapped_index(draco::PointIndex(p)), q))
      return corrupt("numbered key frame: unreadable number");
    const uint64_t v = uint64_t(uint32_t(q[0])) + kDigits * (uint64_t(uint32_t(q[1])) + kDigits * uint64_t(uint32_t(q[2])));
    if (v > UINT32_MAX) return corrupt("numbered key frame: number out of range");
    source[p] = static_cast<uint32_t>(v);
  }
  return source;
}

Result<EncodedKeyFrame> encode_key_frame(const Mesh& key, const SegmentGrid& grid, const KeyFrameContent& content,
                                         int compression_level) {
  Status last;
  // Edgebreaker first (the compact one); the sequential method keeps point
  // order and is the fallback should a mesh ever defeat the point map.
  for (int method : {draco::MESH_EDGEBREAKER_ENCODING, draco::MESH_SEQUENTIAL_ENCODING}) {
    std::unique_ptr<DracoMesh> d = build_draco_mesh(key, content, method == draco::MESH_SEQUENTIAL_ENCODING);
    if (d->kept_triangles.empty()) return invalid_argument("key frame has no non-degenerate triangle");
    std::unique_ptr<draco::MeshEncoder> encoder;
    if (method == draco::MESH_EDGEBREAKER_ENCODING) encoder = std::make_unique<draco::MeshEdgebreakerEncoder>();
    else encoder = std::make_unique<draco::MeshSequentialEncoder>();
    encoder->SetMesh(d->mesh);
    draco::EncoderBuffer buffer;
    const draco::EncoderOptions options = encoder_options(*d, grid, content, compression_level, method);
    const draco::Status st = encoder->Encode(options, &buffer);
    if (!st.ok()) {
      last = corrupt(std::string("Draco could not encode the key frame: ") + st.error_msg());
      continue;
    }
    EncodedKeyFrame out;
    out.bytes.assign(buffer.data(), buffer.data() + buffer.size());
    KeyFrameLimits limits;
    auto decoded = decode_key_frame(out.bytes.data(), out.bytes.size(), grid, content, limits);
    if (!decoded.ok()) {
      last = decoded.status();
      continue;
    }
    out.decoded = std::move(*decoded);
    if (method == draco::MESH_EDGEBREAKER_ENCODING) {
      std::vector<int32_t> source_q(3 * key.vertex_count());
      for (size_t i = 0; i < source_q.size(); ++i)
        source_q[i] = grid.draco_quantize(key.positions[i], static_cast<int>(i % 3));
      auto match = match_decoded_points(source_q, d->kept_triangles, out.decoded.positions, out.decoded.triangles);
      if (match.ok()) {
        out.source_vertex = std::move(*match);
        last = verify_mapping(key, grid, content, *d, out.decoded, out.source_vertex);
        if (last.ok()) return out;
      }
      auto numbered = numbered_point_order(*d, options);
      if (!numbered.ok()) {
        last = numbered.status();
        continue;
      }
      out.source_vertex = std::move(*numbered);
    } else {
      // The sequential method keeps the points it is given in their order.
      out.source_vertex = d->point_source;
    }
    last = verify_mapping(key, grid, content, *d, out.decoded, out.source_vertex);
    if (last.ok()) return out;
  }
  return last;
}

Result<DecodedKeyFrame> decode_key_frame(const uint8_t* data, size_t size, const SegmentGrid& grid,
                                         const KeyFrameContent& content, const KeyFrameLimits& limits) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(data), size);
  draco::Decoder decoder;
  decoder.SetSkipAttributeTransform(draco::GeometryAttribute::POSITION);
  auto result = decoder.DecodeMeshFromBuffer(&buffer);
  if (!result.ok()) return corrupt(std::string("key frame: Draco: ") + result.status().error_msg());
  const std::unique_ptr<draco::Mesh> m = std::move(result).value();
  if (m->num_points() > limits.max_points) return limit_exceeded("key frame: too many points");
  if (m->num_faces() > limits.max_triangles) return limit_exceeded("key frame: too many faces");
  if (m->num_points() == 0 || m->num_faces() == 0) return corrupt("key frame: empty mesh");
  if (m->num_attributes() != 1 + int(content.uvs))
    return corrupt("key frame: Draco attributes do not match the segment header");
  const draco::PointAttribute* pos = m->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (!pos || pos->num_components() != 3 || pos->data_type() != draco::DT_INT32)
    return corrupt("key frame: positions are not quantized on the segment grid");
  DecodedKeyFrame out;
  const uint32_t n = m->num_points();
  out.positions.resize(3 * size_t(n));
  for (uint32_t p = 0; p < n; ++p) {
    int32_t q[3];
    if (!pos->ConvertValue<int32_t, 3>(pos->mapped_index(draco::PointIndex(p)), q))
      return corrupt("key frame: unreadable position");
    for (int k = 0; k < 3; ++k) {
      if (q[k] < 0 || static_cast<uint32_t>(q[k]) > grid.max_value()) return corrupt("key frame: position off the grid");
      out.positions[3 * size_t(p) + k] = q[k];
    }
  }
  out.triangles.reserve(3 * size_t(m->num_faces()));
  for (uint32_t f = 0; f < m->num_faces(); ++f) {
    const auto& face = m->face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) {
      if (face[k].value() >= n) return corrupt("key frame: face index out of range");
      out.triangles.push_back(face[k].value());
    }
  }
  auto read_floats = [&](draco::GeometryAttribute::Type type, int comps, std::vector<float>* dst) -> Status {
    const draco::PointAttribute* a = m->GetNamedAttribute(type);
    if (!a || a->num_components() != comps) return corrupt("key frame: attribute missing or malformed");
    dst->resize(size_t(comps) * n);
    for (uint32_t p = 0; p < n; ++p) {
      float v[3] = {0, 0, 0};
      if (!a->ConvertValue<float>(a->mapped_index(draco::PointIndex(p)), static_cast<int8_t>(comps), v))
        return corrupt("key frame: unreadable attribute");
      for (int k = 0; k < comps; ++k) (*dst)[size_t(comps) * p + k] = v[k];
    }
    return ok_status();
  };
  if (content.uvs) ULTRON_RETURN_IF_ERROR(read_floats(draco::GeometryAttribute::TEX_COORD, 2, &out.uvs));
  return out;
}

}  // namespace ultron::codec
