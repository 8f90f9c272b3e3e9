// OBJ reader: positions, texture coordinates, normals, polygon faces with any
// of the four corner forms and negative (relative) indices. Each distinct
// (position, texcoord, normal) corner triple becomes one vertex.
#include <charconv>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "ultron/byte_source.h"
#include "ultron/obj.h"
#include "ultron/plain_number.h"

namespace ultron {
namespace {

struct CornerKey {
  int64_t v, vt, vn;
  bool operator==(const CornerKey& o) const { return v == o.v && vt == o.vt && vn == o.vn; }
};
struct CornerHash {
  size_t operator()(const CornerKey& k) const {
    uint64_t h = static_cast<uint64_t>(k.v) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<uint64_t>(k.vt) * 0xC2B2AE3D27D4EB4Full + (h << 6);
    h ^= static_cast<uint64_t>(k.vn) * 0x165667B19E3779F9ull + (h >> 2);
    return static_cast<size_t>(h);
  }
};

const char* skip_blanks(const char* p, const char* end) {
  while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
  return p;
}

bool parse_float(const char*& p, const char* end, double* out) {
  p = skip_blanks(p, end);
  const char* start = p;
  while (p < end && *p != ' ' && *p != '\t' && *p != '\r') ++p;
  if (p == start) return false;
  auto r = std::from_chars(past_plus(start, p), p, *out);
  if (r.ec == std::errc::result_out_of_range) {
    *out = HUGE_VAL;
    return true;
  }
  if (r.ec != std::errc() || r.ptr != p) {
    std::string t(start, p);
    for (auto& c : t) c = static_cast<char>(::tolower(c));
    if (t == "nan" || t == "-nan") return *out = NAN, true;
    if (t == "inf" || t == "+inf") return *out = INFINITY, true;
    if (t == "-inf") return *out = -INFINITY, true;
    return false;
  }
  return true;
}

}  // namespace

Result<Frame> read_obj(const char* text, size_t size, const std::string& name, MeshLimits limits) {
  std::vector<double> v, vt, vn;  // 3, 2 and 3 per entry; v may carry 3 more for colour
  std::vector<double> vcolor;
  bool all_colored = true;
  std::vector<CornerKey> corners_of_vertex;
  std::unordered_map<CornerKey, uint32_t, CornerHash> vertex_of_corner;
  Frame frame;
  Mesh& m = frame.mesh;
  bool any_vt = false, any_vn = false;
  std::vector<uint32_t> polygon;
  std::vector<CornerKey> face_corners;

  const char* p = text;
  const char* end = text + size;
  uint64_t line_no = 0;
  auto fail = [&](const std::string& msg) { return corrupt(name + ": line " + std::to_string(line_no) + ": " + msg); };

  while (p < end) {
    ++line_no;
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    if (!eol) eol = end;
    const char* q = skip_blanks(p, eol);
    const char* next_line = eol < end ? eol + 1 : end;
    if (q == eol || *q == '#') {
      p = next_line;
      continue;
    }
    const char* kw_end = q;
    while (kw_end < eol && *kw_end != ' ' && *kw_end != '\t' && *kw_end != '\r') ++kw_end;
    std::string kw(q, kw_end);
    q = kw_end;
    if (kw == "v" || kw == "vn") {
      double x[6];
      int got = 0;
      while (got < 6) {
        const char* save = q;
        if (!parse_float(q, eol, &x[got])) {
          q = save;
          break;
        }
        ++got;
      }
      if (got < 3) return fail("'" + kw + "' needs three coordinates");
      for (int k = 0; k < 3; ++k)
        if (!std::isfinite(x[k])) return fail("non-finite coordinate (NaN, infinite or past float's 3.4e38)");
      auto& dst = kw == "v" ? v : vn;
      dst.insert(dst.end(), x, x + 3);
      if (kw == "v") {
        if (got == 6) {
          for (int k = 3; k < 6; ++k)
            if (!std::isfinite(x[k])) return fail("non-finite vertex colour");
          vcolor.insert(vcolor.end(), x + 3, x + 6);
        } else {
          all_colored = false;
        }
        if (v.size() / 3 > limits.max_vertices) return fail("more positions than the limit");
      }
    } else if (kw == "vt") {
      double x[2];
      if (!parse_float(q, eol, &x[0]) || !parse_float(q, eol, &x[1]))
        return fail("'vt' needs two coordinates");
      if (!std::isfinite(x[0]) || !std::isfinite(x[1])) return fail("non-finite texture coordinate");
      vt.insert(vt.end(), x, x + 2);
    } else if (kw == "f") {
      face_corners.clear();
      for (;;) {
        q = skip_blanks(q, eol);
        if (q >= eol || *q == '#') break;  // a comment ends the line, as after a vertex
        int64_t idx[3] = {0, 0, 0};
        for (int part = 0; part < 3; ++part) {
          if (part > 0) {
            if (q < eol && *q == '/') ++q;
            else break;
          }
          if (q < eol && *q == '/') {
            if (part == 0) return fail("face corner without a position index");
            continue;  // v//vn
          }
          if (q >= eol || *q == ' ' || *q == '\t' || *q == '\r') {
            if (part == 0) return fail("empty face corner");
            break;
          }
          auto r = std::from_chars(q, eol, idx[part]);
          if (r.ec != std::errc() || idx[part] == 0) return fail("bad face index");
          q = r.ptr;
        }
        if (q < eol && *q != ' ' && *q != '\t' && *q != '\r') return fail("bad face corner");
        // Negative indices count back from the last element read so far.
        const int64_t counts[3] = {static_cast<int64_t>(v.size() / 3), static_cast<int64_t>(vt.size() / 2),
                                   static_cast<int64_t>(vn.size() / 3)};
        static const char* kWhat[3] = {"position", "texture coordinate", "normal"};
        CornerKey key{-1, -1, -1};
        int64_t* slot[3] = {&key.v, &key.vt, &key.vn};
        for (int part = 0; part < 3; ++part) {
          if (idx[part] == 0) continue;
          int64_t i = idx[part] > 0 ? idx[part] - 1 : counts[part] + idx[part];
          if (i < 0 || i >= counts[part])
            return fail(std::string(kWhat[part]) + " index " + std::to_string(idx[part]) + " out of range (" +
                        std::to_string(counts[part]) + " defined)");
          *slot[part] = i;
        }
        face_corners.push_back(key);
        if (face_corners.size() > limits.max_face_corners) return fail("face has more corners than the limit");
      }
      // A face of fewer than three corners is skipped and leaves no trace: its
      // corners make no vertices (they would carry UVs no face uses).
      if (face_corners.size() < 3) {
        ++frame.faces_skipped;
      } else {
        polygon.clear();
        for (const CornerKey& key : face_corners) {
          any_vt |= key.vt >= 0;
          any_vn |= key.vn >= 0;
          auto it = vertex_of_corner.find(key);
          uint32_t vid;
          if (it == vertex_of_corner.end()) {
            if (corners_of_vertex.size() >= limits.max_vertices) return fail("more vertices than the limit");
            vid = static_cast<uint32_t>(corners_of_vertex.size());
            vertex_of_corner.emplace(key, vid);
            corners_of_vertex.push_back(key);
          } else {
            vid = it->second;
          }
          polygon.push_back(vid);
        }
        if (polygon.size() > 3) ++frame.polygons_triangulated;
        if (m.triangles.size() / 3 + polygon.size() - 2 > limits.max_triangles)
          return fail("more triangles than the limit");
        for (size_t k = 1; k + 1 < polygon.size(); ++k) {
          m.triangles.push_back(polygon[0]);
          m.triangles.push_back(polygon[k]);
          m.triangles.push_back(polygon[k + 1]);
        }
      }
    }
    // Everything else (o, g, s, usemtl, mtllib, l, p, ...) does not change the geometry.
    p = next_line;
  }

  // OBJ files without faces are point clouds; ultron codes meshes.
  if (m.triangles.empty())
    return corrupt(name + ": no faces" +
                   (frame.faces_skipped ? " (" + std::to_string(frame.faces_skipped) + " with fewer than three corners skipped)" : ""));
  // Number vertices in position order (a position's corner variants in order
  // of first use), keeping unreferenced positions, so that a file whose
  // positions each have one texcoord/normal maps v line i to vertex i.
  const size_t position_count = v.size() / 3;
  std::vector<uint32_t> first_variant(position_count, UINT32_MAX), next_variant(corners_of_vertex.size(), UINT32_MAX);
  std::vector<uint32_t> last_variant(position_count, UINT32_MAX);
  for (uint32_t id = 0; id < corners_of_vertex.size(); ++id) {
    const auto p = static_cast<size_t>(corners_of_vertex[id].v);
    if (first_variant[p] == UINT32_MAX) first_variant[p] = id;
    else next_variant[last_variant[p]] = id;
    last_variant[p] = id;
  }
  std::vector<CornerKey> ordered;
  std::vector<uint32_t> new_id(corners_of_vertex.size());
  ordered.reserve(std::max(position_count, corners_of_vertex.size()));
  for (size_t p = 0; p < position_count; ++p) {
    if (first_variant[p] == UINT32_MAX) {
      ordered.push_back({static_cast<int64_t>(p), -1, -1});
      continue;
    }
    for (uint32_t id = first_variant[p]; id != UINT32_MAX; id = next_variant[id]) {
      new_id[id] = static_cast<uint32_t>(ordered.size());
      ordered.push_back(corners_of_vertex[id]);
    }
  }
  if (ordered.size() > limits.max_vertices) return corrupt(name + ": more vertices than the limit");
  for (uint32_t& t : m.triangles) t = new_id[t];
  corners_of_vertex.swap(ordered);

  const size_t n = corners_of_vertex.size();
  const bool colored = all_colored && !vcolor.empty() && vcolor.size() == v.size();
  m.positions.resize(3 * n);
  if (any_vt) m.uvs.assign(2 * n, 0.f);
  if (any_vn) m.normals.assign(3 * n, 0.f);
  if (colored) {
    m.color_channels = 3;
    m.colors.resize(3 * n);
  }
  for (size_t i = 0; i < n; ++i) {
    const CornerKey& k = corners_of_vertex[i];
    for (int c = 0; c < 3; ++c) m.positions[3 * i + c] = static_cast<float>(v[3 * k.v + c]);
    if (any_vt && k.vt >= 0)
      for (int c = 0; c < 2; ++c) m.uvs[2 * i + c] = static_cast<float>(vt[2 * k.vt + c]);
    if (any_vn && k.vn >= 0)
      for (int c = 0; c < 3; ++c) m.normals[3 * i + c] = static_cast<float>(vn[3 * k.vn + c]);
    if (colored) {
      for (int c = 0; c < 3; ++c) {
        double x = vcolor[3 * k.v + c] * 255.0;
        m.colors[3 * i + c] = static_cast<uint8_t>(x <= 0 ? 0 : x >= 255 ? 255 : x + 0.5);
      }
    }
  }
  for (float x : m.positions)
    if (!std::isfinite(x)) return corrupt(name + ": a coordinate does not fit in a float");
  frame.name = name;
  return frame;
}

Result<Frame> read_obj_file(const std::string& path, MeshLimits limits) {
  ULTRON_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, read_file_bytes(path));
  return read_obj(reinterpret_cast<const char*>(bytes.data()), bytes.size(), path, limits);
}

}  // namespace ultron
