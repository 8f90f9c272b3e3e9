#include <cstdio>
#include <cstring>

#include "ultron/ply.h"

namespace ultron {

std::vector<uint8_t> write_ply(const Mesh& mesh, const PlyWriteOptions& options) {
  const bool ascii = options.format == PlyFormat::kAscii;
  std::string header = "ply\nformat ";
  header += ascii ? "ascii 1.0\n" : "binary_little_endian 1.0\n";
  header += "comment written by ultron\n";
  if (options.time_seconds) {
    char t[64];
    std::snprintf(t, sizeof t, "comment time %.9g\n", *options.time_seconds);
    header += t;
  }
  header += "element vertex " + std::to_string(mesh.vertex_count()) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (mesh.has_normals()) header += "property float nx\nproperty float ny\nproperty float nz\n";
  if (mesh.has_uvs()) header += "property float u\nproperty float v\n";
  if (mesh.has_colors()) {
    header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    if (mesh.color_channels == 4) header += "property uchar alpha\n";
  }
  header += "element face " + std::to_string(mesh.triangle_count()) + "\n";
  header += "property list uchar uint vertex_indices\nend_header\n";

  std::vector<uint8_t> out(header.begin(), header.end());
  const size_t n = mesh.vertex_count();
  if (ascii) {
    std::string body;
    char buf[64];
    for (size_t i = 0; i < n; ++i) {
      // %.9g round-trips a float exactly.
      for (int k = 0; k < 3; ++k) {
        std::snprintf(buf, sizeof buf, k ? " %.9g" : "%.9g", mesh.positions[3 * i + k]);
        body += buf;
      }
      if (mesh.has_normals())
        for (int k = 0; k < 3; ++k) std::snprintf(buf, sizeof buf, " %.9g", mesh.normals[3 * i + k]), body += buf;
      if (mesh.has_uvs())
        for (int k = 0; k < 2; ++k) std::snprintf(buf, sizeof buf, " %.9g", mesh.uvs[2 * i + k]), body += buf;
      for (int k = 0; k < mesh.color_channels; ++k) body += " " + std::to_string(mesh.colors[mesh.color_channels * i + k]);
      body += "\n";
    }
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
      std::snprintf(buf, sizeof buf, "3 %u %u %u\n", mesh.triangles[3 * t], mesh.triangles[3 * t + 1],
                    mesh.triangles[3 * t + 2]);
      body += buf;
    }
    out.insert(out.end(), body.begin(), body.end());
    return out;
  }
  const size_t record = 12 + (mesh.has_normals() ? 12 : 0) + (mesh.has_uvs() ? 8 : 0) + mesh.color_channels;
  size_t at = out.size();
  out.resize(at + n * record + mesh.triangle_count() * 13);
  // Little-endian host assumed by memcpy of floats; checked at compile time.
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "binary PLY writer assumes a little-endian host");
  for (size_t i = 0; i < n; ++i) {
    std::memcpy(&out[at], &mesh.positions[3 * i], 12), at += 12;
    if (mesh.has_normals()) std::memcpy(&out[at], &mesh.normals[3 * i], 12), at += 12;
    if (mesh.has_uvs()) std::memcpy(&out[at], &mesh.uvs[2 * i], 8), at += 8;
    for (int k = 0; k < mesh.color_channels; ++k) out[at++] = mesh.colors[mesh.color_channels * i + k];
  }
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    out[at++] = 3;
    std::memcpy(&out[at], &mesh.triangles[3 * t], 12), at += 12;
  }
  return out;
}

Status write_ply_file(const std::string& path, const Mesh& mesh, const PlyWriteOptions& options) {
  std::vector<uint8_t> bytes = write_ply(mesh, options);
  return write_file_bytes(path, bytes.data(), bytes.size());
}

}  // namespace ultron
