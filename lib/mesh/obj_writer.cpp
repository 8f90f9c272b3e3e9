#include <cstdio>

#include "ultron/obj.h"
#include "ultron/ply.h"

namespace ultron {

std::string write_obj(const Mesh& mesh) {
  std::string out = "# written by ultron\n";
  char buf[160];
  for (size_t i = 0; i < mesh.vertex_count(); ++i) {
    const float* p = &mesh.positions[3 * i];
    if (mesh.color_channels >= 3) {
      const uint8_t* c = &mesh.colors[mesh.color_channels * i];
      std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g %.6g %.6g %.6g\n", p[0], p[1], p[2], c[0] / 255.0,
                    c[1] / 255.0, c[2] / 255.0);
    } else {
      std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", p[0], p[1], p[2]);
    }
    out += buf;
  }
  for (size_t i = 0; i < mesh.uvs.size() / 2; ++i) {
    std::snprintf(buf, sizeof buf, "vt %.9g %.9g\n", mesh.uvs[2 * i], mesh.uvs[2 * i + 1]);
    out += buf;
  }
  for (size_t i = 0; i < mesh.normals.size() / 3; ++i) {
    std::snprintf(buf, sizeof buf, "vn %.9g %.9g %.9g\n", mesh.normals[3 * i], mesh.normals[3 * i + 1],
                  mesh.normals[3 * i + 2]);
    out += buf;
  }
  // Every attribute is per vertex, so one index serves all three slots.
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    out += "f";
    for (int k = 0; k < 3; ++k) {
      unsigned i = mesh.triangles[3 * t + k] + 1;
      if (mesh.has_uvs() && mesh.has_normals()) std::snprintf(buf, sizeof buf, " %u/%u/%u", i, i, i);
      else if (mesh.has_uvs()) std::snprintf(buf, sizeof buf, " %u/%u", i, i);
      else if (mesh.has_normals()) std::snprintf(buf, sizeof buf, " %u//%u", i, i);
      else std::snprintf(buf, sizeof buf, " %u", i);
      out += buf;
    }
    out += "\n";
  }
  return out;
}

Status write_obj_file(const std::string& path, const Mesh& mesh) {
  std::string text = write_obj(mesh);
  return write_file_bytes(path, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

namespace {
bool ends_with_ci(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i) {
    if (::tolower(s[s.size() - suffix.size() + i]) != suffix[i]) return false;
  }
  return true;
}
}  // namespace

Result<Frame> read_mesh_file(const std::string& path, MeshLimits limits) {
  if (ends_with_ci(path, ".obj")) return read_obj_file(path, limits);
  if (ends_with_ci(path, ".ply")) return read_ply_file(path, limits);
  return invalid_argument(path + ": unknown mesh file type (expected .ply or .obj)");
}

Status write_mesh_file(const std::string& path, const Mesh& mesh, std::optional<double> time_seconds) {
  if (ends_with_ci(path, ".obj")) return write_obj_file(path, mesh);
  PlyWriteOptions options;
  options.time_seconds = time_seconds;
  return write_ply_file(path, mesh, options);
}

}  // namespace ultron
