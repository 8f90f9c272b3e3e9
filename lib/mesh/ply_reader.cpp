// PLY reader. One parser serves files and streams: it pulls bytes from a
// ByteSource into a small window and asks for more only when the current frame
// needs them, so a frame on a pipe is complete as soon as its last byte is.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "ultron/plain_number.h"
#include "ultron/ply.h"

namespace ultron {
namespace {

enum class Format { kAscii, kBinaryLE, kBinaryBE };

enum class Scalar { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

size_t scalar_size(Scalar s) {
  switch (s) {
    case Scalar::kInt8:
    case Scalar::kUint8: return 1;
    case Scalar::kInt16:
    case Scalar::kUint16: return 2;
    case Scalar::kInt32:
    case Scalar::kUint32:
    case Scalar::kFloat32: return 4;
    case Scalar::kFloat64: return 8;
  }
  return 1;
}

bool is_float(Scalar s) { return s == Scalar::kFloat32 || s == Scalar::kFloat64; }

// The values an integer type holds: an ascii token outside them is not one
// (and a face index of 2^63 would not even convert back from the double).
bool fits(Scalar s, int64_t v) {
  switch (s) {
    case Scalar::kInt8: return v >= INT8_MIN && v <= INT8_MAX;
    case Scalar::kUint8: return v >= 0 && v <= UINT8_MAX;
    case Scalar::kInt16: return v >= INT16_MIN && v <= INT16_MAX;
    case Scalar::kUint16: return v >= 0 && v <= UINT16_MAX;
    case Scalar::kInt32: return v >= INT32_MIN && v <= INT32_MAX;
    case Scalar::kUint32: return v >= 0 && v <= UINT32_MAX;
    case Scalar::kFloat32:
    case Scalar::kFloat64: return true;
  }
  return false;
}

bool parse_scalar_name(const std::string& name, Scalar* out) {
  static const struct {
    const char* name;
    Scalar type;
  } kNames[] = {{"char", Scalar::kInt8},     {"int8", Scalar::kInt8},       {"uchar", Scalar::kUint8},
                {"uint8", Scalar::kUint8},   {"short", Scalar::kInt16},     {"int16", Scalar::kInt16},
                {"ushort", Scalar::kUint16}, {"uint16", Scalar::kUint16},   {"int", Scalar::kInt32},
                {"int32", Scalar::kInt32},   {"uint", Scalar::kUint32},     {"uint32", Scalar::kUint32},
                {"float", Scalar::kFloat32}, {"float32", Scalar::kFloat32}, {"double", Scalar::kFloat64},
                {"float64", Scalar::kFloat64}};
  for (const auto& n : kNames) {
    if (name == n.name) {
      *out = n.type;
      return true;
    }
  }
  return false;
}

// What a vertex property means to us.
enum class Role { kNone, kX, kY, kZ, kNx, kNy, kNz, kU, kV, kRed, kGreen, kBlue, kAlpha, kFaceIndices };

Role vertex_role(const std::string& n) {
  if (n == "x") return Role::kX;
  if (n == "y") return Role::kY;
  if (n == "z") return Role::kZ;
  if (n == "nx") return Role::kNx;
  if (n == "ny") return Role::kNy;
  if (n == "nz") return Role::kNz;
  if (n == "u" || n == "s" || n == "texture_u" || n == "texture_s") return Role::kU;
  if (n == "v" || n == "t" || n == "texture_v" || n == "texture_t") return Role::kV;
  if (n == "red" || n == "diffuse_red" || n == "r") return Role::kRed;
  if (n == "green" || n == "diffuse_green" || n == "g") return Role::kGreen;
  if (n == "blue" || n == "diffuse_blue" || n == "b") return Role::kBlue;
  if (n == "alpha" || n == "diffuse_alpha" || n == "a") return Role::kAlpha;
  return Role::kNone;
}

struct Property {
  std::string name;
  bool is_list = false;
  Scalar count_type = Scalar::kUint8;
  Scalar type = Scalar::kFloat32;
  Role role = Role::kNone;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
  bool fixed_size() const {
    for (const auto& p : properties)
      if (p.is_list) return false;
    return true;
  }
  size_t record_size() const {
    size_t s = 0;
    for (const auto& p : properties) s += scalar_size(p.type);
    return s;
  }
};

struct Header {
  Format format = Format::kAscii;
  std::vector<Element> elements;
  std::optional<double> time_seconds;
};

uint8_t to_color_byte(double v, Scalar type) {
  double scaled = v;
  if (is_float(type)) scaled = v * 255.0;
  else if (type == Scalar::kUint16 || type == Scalar::kInt16) scaled = v / 257.0;
  if (!(scaled > 0)) return 0;  // also NaN
  if (scaled >= 255) return 255;
  return static_cast<uint8_t>(scaled + 0.5);
}

std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

bool is_space(uint8_t c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

constexpr size_t kMaxHeaderLine = 1 << 16;
constexpr size_t kMaxHeaderBytes = 1 << 20;
constexpr size_t kMaxElements = 64;
constexpr size_t kMaxProperties = 256;

}  // namespace

struct PlyStreamReader::Impl {
  Impl(ByteSource& s, MeshLimits l) : source(s), limits(l) {}

  ByteSource& source;
  MeshLimits limits;
  std::vector<uint8_t> window;
  size_t pos = 0;          // next unread byte in window
  size_t end = 0;          // one past the last valid byte in window
  uint64_t window_base = 0;  // stream offset of window[0]
  bool at_eof = false;
  uint64_t frames = 0;
  std::string frame_name;

  uint64_t offset() const { return window_base + pos; }

  Status where(Status s) const { return s.with_context(source.name() + ": byte " + std::to_string(offset())); }

  // Makes at least `n` bytes available at pos, unless the stream ends first.
  // Returns false (with ok status) at end of stream.
  Result<bool> ensure(size_t n) {
    while (end - pos < n) {
      if (at_eof) return false;
      if (pos > 0 && (pos == end || window.size() - end < std::max<size_t>(n, 4096))) {
        std::memmove(window.data(), window.data() + pos, end - pos);
        window_base += pos;
        end -= pos;
        pos = 0;
      }
      size_t want = std::max<size_t>(n, 1 << 16);
      if (window.size() < want) window.resize(want);
      auto got = source.read(window.data() + end, window.size() - end);
      if (!got.ok()) return got.status();
      if (*got == 0) at_eof = true;
      end += *got;
    }
    return true;
  }

  Status truncated_here(const std::string& what) const {
    return where(truncated("stream ended inside " + what));
  }

  // Reads one header line (without the newline); CR before LF is dropped.
  Result<std::string> header_line(size_t* header_bytes) {
    std::string line;
    for (;;) {
      ULTRON_ASSIGN_OR_RETURN(bool have, ensure(1));
      if (!have) return truncated_here("the PLY header");
      const uint8_t* start = window.data() + pos;
      const uint8_t* nl = static_cast<const uint8_t*>(std::memchr(start, '\n', end - pos));
      size_t take = nl ? static_cast<size_t>(nl - start) : end - pos;
      line.append(reinterpret_cast<const char*>(start), take);
      pos += take + (nl ? 1 : 0);
      *header_bytes += take + (nl ? 1 : 0);
      if (line.size() > kMaxHeaderLine) return where(limit_exceeded("PLY header line longer than 64 KiB"));
      if (*header_bytes > kMaxHeaderBytes) return where(limit_exceeded("PLY header longer than 1 MiB"));
      if (nl) break;
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return line;
  }

  Result<Header> parse_header();
  Result<double> read_value(Format format, Scalar type, const char* what);
  Status end_of_record(Format format, const std::string& record);
  Result<std::optional<Frame>> next();
};

Result<Header> PlyStreamReader::Impl::parse_header() {
  Header h;
  size_t header_bytes = 0;
  ULTRON_ASSIGN_OR_RETURN(std::string magic, header_line(&header_bytes));
  if (magic != "ply") return where(corrupt("expected the PLY magic 'ply', found '" + magic.substr(0, 32) + "'"));
  bool have_format = false;
  for (;;) {
    ULTRON_ASSIGN_OR_RETURN(std::string line, header_line(&header_bytes));
    std::vector<std::string> w = split_words(line);
    if (w.empty()) continue;
    const std::string& key = w[0];
    if (key == "end_header") break;
    if (key == "comment" || key == "obj_info") {
      if (w.size() >= 3 && w[1] == "time") {
        if (const std::optional<double> t = plain_double(w[2])) h.time_seconds = *t;
      }
      continue;
    }
    if (key == "format") {
      if (w.size() < 2) return where(corrupt("PLY 'format' line without a format"));
      if (w[1] == "ascii") h.format = Format::kAscii;
      else if (w[1] == "binary_little_endian") h.format = Format::kBinaryLE;
      else if (w[1] == "binary_big_endian") h.format = Format::kBinaryBE;
      else return where(unsupported("unknown PLY format '" + w[1] + "'"));
      // 1.0 is the only PLY version there is (written 1.0, 1 or 1.00); another
      // one is not this format.
      double version = 0;
      const auto parsed = w.size() == 3 ? std::from_chars(w[2].data(), w[2].data() + w[2].size(), version)
                                        : std::from_chars_result{nullptr, std::errc::invalid_argument};
      if (parsed.ec != std::errc() || parsed.ptr != w[2].data() + w[2].size() || version != 1.0)
        return where(unsupported("PLY format version '" + (w.size() > 2 ? w[2] : std::string()) + "' (only 1.0 is read)"));
      have_format = true;
      continue;
    }
    if (key == "element") {
      if (w.size() != 3) return where(corrupt("PLY 'element' line needs a name and a count: '" + line + "'"));
      if (h.elements.size() >= kMaxElements) return where(limit_exceeded("more than 64 PLY elements"));
      Element e;
      e.name = w[1];
      if (w[2].empty() || w[2][0] == '-') return where(corrupt("negative count for element '" + e.name + "'"));
      auto r = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
      if (r.ec != std::errc() || r.ptr != w[2].data() + w[2].size())
        return where(corrupt("bad count '" + w[2] + "' for element '" + e.name + "'"));
      if (e.name == "vertex" && e.count > limits.max_vertices)
        return where(limit_exceeded("vertex count " + w[2] + " exceeds the limit " +
                                    std::to_string(limits.max_vertices)));
      if (e.name == "face" && e.count > limits.max_triangles)
        return where(limit_exceeded("face count " + w[2] + " exceeds the limit " +
                                    std::to_string(limits.max_triangles)));
      h.elements.push_back(e);
      continue;
    }
    if (key == "property") {
      if (h.elements.empty()) return where(corrupt("PLY 'property' before any 'element'"));
      Element& e = h.elements.back();
      if (e.properties.size() >= kMaxProperties) return where(limit_exceeded("more than 256 properties"));
      Property p;
      if (w.size() == 5 && w[1] == "list") {
        p.is_list = true;
        if (!parse_scalar_name(w[2], &p.count_type) || !parse_scalar_name(w[3], &p.type))
          return where(corrupt("bad list types in '" + line + "'"));
        if (is_float(p.count_type)) return where(corrupt("list count type must be an integer: '" + line + "'"));
        p.name = w[4];
      } else if (w.size() == 3) {
        if (!parse_scalar_name(w[1], &p.type)) return where(corrupt("unknown property type in '" + line + "'"));
        p.name = w[2];
      } else {
        return where(corrupt("malformed property line '" + line + "'"));
      }
      if (e.name == "vertex" && !p.is_list) p.role = vertex_role(p.name);
      if (e.name == "face" && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
        if (is_float(p.type)) return where(corrupt("face indices must be integers"));
        p.role = Role::kFaceIndices;
      }
      e.properties.push_back(p);
      continue;
    }
    return where(corrupt("unknown PLY header keyword '" + key + "'"));
  }
  if (!have_format) return where(corrupt("PLY header has no 'format' line"));
  return h;
}

Result<double> PlyStreamReader::Impl::read_value(Format format, Scalar type, const char* what) {
  if (format == Format::kAscii) {
    // Skip whitespace, then take a token that ends at whitespace or end of stream.
    for (;;) {
      ULTRON_ASSIGN_OR_RETURN(bool have, ensure(1));
      if (!have) return truncated_here(what);
      if (!is_space(window[pos])) break;
      ++pos;
    }
    size_t len = 0;
    for (;;) {
      ULTRON_ASSIGN_OR_RETURN(bool have, ensure(len + 1));
      if (!have || is_space(window[pos + len])) break;
      if (++len > 64) return where(corrupt(std::string("number too long in ") + what));
    }
    const char* s = reinterpret_cast<const char*>(window.data() + pos);
    const char* digits = past_plus(s, s + len);
    double v = 0;
    std::from_chars_result r{};
    if (is_float(type)) {
      r = std::from_chars(digits, s + len, v);
      if (r.ec == std::errc::result_out_of_range) {
        v = HUGE_VAL;  // reported as non-finite by validation
        r.ptr = s + len;
        r.ec = std::errc();
      }
      if (r.ec != std::errc() && len >= 3) {
        // from_chars does not take "nan"/"inf" with a sign or in capitals; accept them so validation names them.
        std::string t(s, len);
        std::transform(t.begin(), t.end(), t.begin(), ::tolower);
        if (t == "nan" || t == "-nan" || t == "+nan") v = NAN, r.ptr = s + len, r.ec = std::errc();
        else if (t == "inf" || t == "+inf" || t == "infinity") v = INFINITY, r.ptr = s + len, r.ec = std::errc();
        else if (t == "-inf" || t == "-infinity") v = -INFINITY, r.ptr = s + len, r.ec = std::errc();
      }
    } else {
      int64_t iv = 0;
      r = std::from_chars(digits, s + len, iv);
      if (r.ec == std::errc() && r.ptr == s + len && !fits(type, iv))
        return where(corrupt(std::string("number ") + std::string(s, len) + " in " + what + " does not fit its type"));
      v = static_cast<double>(iv);
    }
    if (r.ec != std::errc() || r.ptr != s + len)
      return where(corrupt(std::string("bad number '") + std::string(s, std::min<size_t>(len, 32)) + "' in " + what));
    pos += len;
    return v;
  }
  const size_t n = scalar_size(type);
  ULTRON_ASSIGN_OR_RETURN(bool have, ensure(n));
  if (!have) return truncated_here(what);
  uint8_t b[8];
  std::memcpy(b, window.data() + pos, n);
  pos += n;
  if (format == Format::kBinaryBE) std::reverse(b, b + n);
  switch (type) {
    case Scalar::kInt8: return static_cast<double>(static_cast<int8_t>(b[0]));
    case Scalar::kUint8: return static_cast<double>(b[0]);
    case Scalar::kInt16: { int16_t x; std::memcpy(&x, b, 2); return static_cast<double>(x); }
    case Scalar::kUint16: { uint16_t x; std::memcpy(&x, b, 2); return static_cast<double>(x); }
    case Scalar::kInt32: { int32_t x; std::memcpy(&x, b, 4); return static_cast<double>(x); }
    case Scalar::kUint32: { uint32_t x; std::memcpy(&x, b, 4); return static_cast<double>(x); }
    case Scalar::kFloat32: { float x; std::memcpy(&x, b, 4); return static_cast<double>(x); }
    case Scalar::kFloat64: { double x; std::memcpy(&x, b, 8); return x; }
  }
  return 0.0;
}

// An ascii record is one line (PLY's rule): values left on it mean the
// header's counts or properties do not describe the data (a vertex count too
// high reads the face lines as vertices). A record may still wrap onto more
// lines, as some writers do.
Status PlyStreamReader::Impl::end_of_record(Format format, const std::string& record) {
  if (format != Format::kAscii) return ok_status();
  for (;;) {
    ULTRON_ASSIGN_OR_RETURN(bool have, ensure(1));
    if (!have || window[pos] == '\n') return ok_status();
    if (!is_space(window[pos]))
      return where(corrupt(record + ": its values do not end with its line (the header's counts or properties "
                                    "do not match the data)"));
    ++pos;
  }
}

Result<std::optional<Frame>> PlyStreamReader::Impl::next() {
  // Whitespace between concatenated ascii frames is not part of either frame.
  for (;;) {
    ULTRON_ASSIGN_OR_RETURN(bool have, ensure(1));
    if (!have) return std::optional<Frame>();
    if (!is_space(window[pos])) break;
    ++pos;
  }
  const uint64_t frame_start = offset();
  ULTRON_ASSIGN_OR_RETURN(Header h, parse_header());

  Frame frame;
  frame.time_seconds = h.time_seconds;
  Mesh& m = frame.mesh;
  bool saw_vertex = false, saw_face = false;
  // PLY allows the faces before the vertices: their indices are checked
  // against the header's vertex count, which the vertex element must match.
  uint64_t vertex_count = 0;
  for (const Element& e : h.elements)
    if (e.name == "vertex") vertex_count = e.count;

  for (const Element& e : h.elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    if (is_vertex) {
      if (saw_vertex) return where(corrupt("two 'vertex' elements in one PLY"));
      saw_vertex = true;
      bool has[16] = {};
      for (const auto& p : e.properties) has[static_cast<int>(p.role)] = true;
      if (!has[(int)Role::kX] || !has[(int)Role::kY] || !has[(int)Role::kZ])
        return where(corrupt("vertex element lacks x, y or z"));
      const bool normals = has[(int)Role::kNx] && has[(int)Role::kNy] && has[(int)Role::kNz];
      const bool uvs = has[(int)Role::kU] && has[(int)Role::kV];
      const bool rgb = has[(int)Role::kRed] && has[(int)Role::kGreen] && has[(int)Role::kBlue];
      m.color_channels = rgb ? (has[(int)Role::kAlpha] ? 4 : 3) : 0;
      const size_t reserve = static_cast<size_t>(std::min<uint64_t>(e.count, 1 << 20));
      m.positions.reserve(3 * reserve);
      if (normals) m.normals.reserve(3 * reserve);
      if (uvs) m.uvs.reserve(2 * reserve);
      if (rgb) m.colors.reserve(m.color_channels * reserve);
      const std::string what = "vertex data";
      for (uint64_t i = 0; i < e.count; ++i) {
        float xyz[3] = {0, 0, 0}, n[3] = {0, 0, 0}, uv[2] = {0, 0};
        uint8_t c[4] = {0, 0, 0, 255};
        for (const auto& p : e.properties) {
          if (p.is_list) {
            ULTRON_ASSIGN_OR_RETURN(double cnt, read_value(h.format, p.count_type, what.c_str()));
            if (cnt < 0 || cnt > limits.max_face_corners)
              return where(corrupt("list length " + std::to_string((int64_t)cnt) + " in vertex " + std::to_string(i)));
            for (int64_t k = 0; k < static_cast<int64_t>(cnt); ++k) {
              ULTRON_ASSIGN_OR_RETURN(double ignored, read_value(h.format, p.type, what.c_str()));
              (void)ignored;
            }
            continue;
          }
          ULTRON_ASSIGN_OR_RETURN(double v, read_value(h.format, p.type, what.c_str()));
          // A colour is kept as bytes, where nan would quietly become 0: refused
          // as a nan coordinate, normal or texture coordinate is.
          const bool colour = p.role == Role::kRed || p.role == Role::kGreen || p.role == Role::kBlue ||
                              p.role == Role::kAlpha;
          if (colour && !std::isfinite(v))
            return where(corrupt("vertex " + std::to_string(i) + " has a non-finite colour"));
          switch (p.role) {
            case Role::kX: xyz[0] = static_cast<float>(v); break;
            case Role::kY: xyz[1] = static_cast<float>(v); break;
            case Role::kZ: xyz[2] = static_cast<float>(v); break;
            case Role::kNx: n[0] = static_cast<float>(v); break;
            case Role::kNy: n[1] = static_cast<float>(v); break;
            case Role::kNz: n[2] = static_cast<float>(v); break;
            case Role::kU: uv[0] = static_cast<float>(v); break;
            case Role::kV: uv[1] = static_cast<float>(v); break;
            case Role::kRed: c[0] = to_color_byte(v, p.type); break;
            case Role::kGreen: c[1] = to_color_byte(v, p.type); break;
            case Role::kBlue: c[2] = to_color_byte(v, p.type); break;
            case Role::kAlpha: c[3] = to_color_byte(v, p.type); break;
            default: break;
          }
        }
        ULTRON_RETURN_IF_ERROR(end_of_record(h.format, "vertex " + std::to_string(i)));
        for (int k = 0; k < 3; ++k) {
          if (!std::isfinite(xyz[k]))
            return where(corrupt("vertex " + std::to_string(i) + " has a non-finite coordinate (NaN, infinite or past float's 3.4e38)"));
        }
        m.positions.insert(m.positions.end(), xyz, xyz + 3);
        if (normals) m.normals.insert(m.normals.end(), n, n + 3);
        if (uvs) m.uvs.insert(m.uvs.end(), uv, uv + 2);
        if (rgb) m.colors.insert(m.colors.end(), c, c + m.color_channels);
      }
    } else if (is_face) {
      if (saw_face) return where(corrupt("two 'face' elements in one PLY"));
      saw_face = true;
      bool have_indices = false;
      for (const auto& p : e.properties) have_indices |= p.role == Role::kFaceIndices;
      if (!have_indices) return where(corrupt("face element has no vertex_indices list"));
      m.triangles.reserve(3 * static_cast<size_t>(std::min<uint64_t>(e.count, 1 << 20)));
      const std::string what = "face data";
      std::vector<int64_t> corners;
      for (uint64_t f = 0; f < e.count; ++f) {
        for (const auto& p : e.properties) {
          if (!p.is_list) {
            ULTRON_ASSIGN_OR_RETURN(double ignored, read_value(h.format, p.type, what.c_str()));
            (void)ignored;
            continue;
          }
          ULTRON_ASSIGN_OR_RETURN(double cnt, read_value(h.format, p.count_type, what.c_str()));
          if (cnt < 0 || cnt > limits.max_face_corners)
            return where(corrupt("face " + std::to_string(f) + " has " + std::to_string((int64_t)cnt) +
                                 " corners (limit " + std::to_string(limits.max_face_corners) + ")"));
          corners.clear();
          for (int64_t k = 0; k < static_cast<int64_t>(cnt); ++k) {
            ULTRON_ASSIGN_OR_RETURN(double v, read_value(h.format, p.type, what.c_str()));
            // Only the index list (integers) is kept; another list may hold any
            // float, which need not fit an int64 (converting it is undefined).
            if (p.role == Role::kFaceIndices) corners.push_back(static_cast<int64_t>(v));
          }
          if (p.role != Role::kFaceIndices) continue;
          for (int64_t c : corners) {
            if (c < 0 || static_cast<uint64_t>(c) >= vertex_count)
              return where(corrupt("face " + std::to_string(f) + " index " + std::to_string(c) + " out of range (" +
                                   std::to_string(vertex_count) + " vertices)"));
          }
          if (corners.size() < 3) {
            ++frame.faces_skipped;
            continue;
          }
          if (corners.size() > 3) ++frame.polygons_triangulated;
          if ((m.triangles.size() / 3) + corners.size() - 2 > limits.max_triangles)
            return where(limit_exceeded("triangle count exceeds the limit " + std::to_string(limits.max_triangles)));
          for (size_t k = 1; k + 1 < corners.size(); ++k) {
            m.triangles.push_back(static_cast<uint32_t>(corners[0]));
            m.triangles.push_back(static_cast<uint32_t>(corners[k]));
            m.triangles.push_back(static_cast<uint32_t>(corners[k + 1]));
          }
        }
        ULTRON_RETURN_IF_ERROR(end_of_record(h.format, "face " + std::to_string(f)));
      }
    } else {
      // Unknown element: parse to skip it (binary fixed-size records are skipped in one step).
      // One without properties has no bytes, whatever its count: nothing to loop over.
      if (e.properties.empty()) continue;
      const std::string what = "element '" + e.name + "'";
      if (h.format != Format::kAscii && e.fixed_size()) {
        uint64_t left = e.count * e.record_size();
        if (e.record_size() != 0 && left / e.record_size() != e.count)
          return where(limit_exceeded("element '" + e.name + "' is too large"));
        while (left > 0) {
          size_t step = static_cast<size_t>(std::min<uint64_t>(left, 1 << 16));
          ULTRON_ASSIGN_OR_RETURN(bool have, ensure(step));
          if (!have) return truncated_here(what);
          pos += step;
          left -= step;
        }
        continue;
      }
      for (uint64_t i = 0; i < e.count; ++i) {
        for (const auto& p : e.properties) {
          int64_t n = 1;
          if (p.is_list) {
            ULTRON_ASSIGN_OR_RETURN(double cnt, read_value(h.format, p.count_type, what.c_str()));
            if (cnt < 0 || cnt > limits.max_face_corners)
              return where(corrupt("list length " + std::to_string((int64_t)cnt) + " in " + what));
            n = static_cast<int64_t>(cnt);
          }
          for (int64_t k = 0; k < n; ++k) {
            ULTRON_ASSIGN_OR_RETURN(double ignored, read_value(h.format, p.type, what.c_str()));
            (void)ignored;
          }
        }
        ULTRON_RETURN_IF_ERROR(end_of_record(h.format, what + " " + std::to_string(i)));
      }
    }
  }
  if (!saw_vertex) return where(corrupt("PLY has no vertex element"));
  if (vertex_count == 0) return where(corrupt("PLY has no vertices"));
  if (m.triangles.empty())
    return where(corrupt(frame.faces_skipped ? "PLY has no triangles (" + std::to_string(frame.faces_skipped) +
                                                   " faces with fewer than three corners skipped)"
                                             : std::string("PLY has no triangles")));
  ++frames;
  frame.name = source.name() + " frame " + std::to_string(frames - 1) + " (byte " + std::to_string(frame_start) + ")";
  return std::optional<Frame>(std::move(frame));
}

PlyStreamReader::PlyStreamReader(ByteSource& source, MeshLimits limits)
    : impl_(std::make_unique<Impl>(source, limits)) {}
PlyStreamReader::~PlyStreamReader() = default;
Result<std::optional<Frame>> PlyStreamReader::next() { return impl_->next(); }
uint64_t PlyStreamReader::frames_read() const { return impl_->frames; }
uint64_t PlyStreamReader::bytes_consumed() const { return impl_->offset(); }

Result<Frame> read_ply(const uint8_t* data, size_t size, const std::string& name, MeshLimits limits) {
  MemoryByteSource source(data, size, name);
  PlyStreamReader reader(source, limits);
  ULTRON_ASSIGN_OR_RETURN(std::optional<Frame> frame, reader.next());
  if (!frame) return truncated(name + ": empty file");
  const uint64_t used = reader.bytes_consumed();
  for (uint64_t i = used; i < size; ++i) {
    if (!is_space(data[i]))
      return trailing_bytes(name + ": byte " + std::to_string(used) + ": " + std::to_string(size - used) +
                            " byte(s) after the end of the mesh");
  }
  frame->name = name;
  return std::move(*frame);
}

Result<Frame> read_ply_file(const std::string& path, MeshLimits limits) {
  ULTRON_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, read_file_bytes(path));
  return read_ply(bytes.data(), bytes.size(), path, limits);
}

}  // namespace ultron
