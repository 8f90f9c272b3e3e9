#include "ultron/mesh.h"

#include <algorithm>
#include <cmath>

namespace ultron {

Status validate_mesh(const Mesh& mesh) {
  const size_t n = mesh.vertex_count();
  if (mesh.positions.size() % 3 != 0) return invalid_argument("positions size is not a multiple of 3");
  if (mesh.triangles.size() % 3 != 0) return invalid_argument("triangles size is not a multiple of 3");
  if (n == 0) return invalid_argument("mesh has no vertices");
  if (mesh.triangles.empty()) return invalid_argument("mesh has no triangles");
  if (!mesh.normals.empty() && mesh.normals.size() != 3 * n)
    return invalid_argument("normals: " + std::to_string(mesh.normals.size() / 3) + " for " + std::to_string(n) +
                            " vertices");
  if (!mesh.uvs.empty() && mesh.uvs.size() != 2 * n)
    return invalid_argument("uvs: " + std::to_string(mesh.uvs.size() / 2) + " for " + std::to_string(n) +
                            " vertices");
  if (mesh.color_channels != 0 && mesh.color_channels != 3 && mesh.color_channels != 4)
    return invalid_argument("colour channels must be 0, 3 or 4, not " + std::to_string(mesh.color_channels));
  if (mesh.colors.size() != static_cast<size_t>(mesh.color_channels) * n)
    return invalid_argument("colours: " + std::to_string(mesh.colors.size()) + " values for " + std::to_string(n) +
                            " vertices of " + std::to_string(mesh.color_channels) + " channels");
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    if (!std::isfinite(mesh.positions[i]))
      return invalid_argument("vertex " + std::to_string(i / 3) + " has a non-finite coordinate (NaN, infinite or past float's 3.4e38)");
  }
  for (size_t i = 0; i < mesh.normals.size(); ++i) {
    if (!std::isfinite(mesh.normals[i]))
      return invalid_argument("vertex " + std::to_string(i / 3) + " has a non-finite normal");
  }
  for (size_t i = 0; i < mesh.uvs.size(); ++i) {
    if (!std::isfinite(mesh.uvs[i]))
      return invalid_argument("vertex " + std::to_string(i / 2) + " has a non-finite texture coordinate");
  }
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    if (mesh.triangles[i] >= n)
      return invalid_argument("triangle " + std::to_string(i / 3) + " index " + std::to_string(mesh.triangles[i]) +
                              " out of range (" + std::to_string(n) + " vertices)");
  }
  return ok_status();
}

bool has_area(const Mesh& mesh) {
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    const float* a = &mesh.positions[3 * size_t(mesh.triangles[3 * t])];
    const float* b = &mesh.positions[3 * size_t(mesh.triangles[3 * t + 1])];
    const float* c = &mesh.positions[3 * size_t(mesh.triangles[3 * t + 2])];
    double u[3], v[3];
    for (int k = 0; k < 3; ++k) {
      u[k] = double(b[k]) - a[k];
      v[k] = double(c[k]) - a[k];
    }
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double cross2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    const double edges2 = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    // sin^2 of the corner's angle over 1e-20: collinear corners computed in
    // doubles come out near 1e-32 of it.
    if (cross2 > 1e-20 * edges2) return true;
  }
  return false;
}

double triangle_box_overlap(const Mesh& mesh) {
  const size_t n = mesh.triangle_count();
  if (n == 0) return 0;
  auto corner = [&](size_t t, int k) { return &mesh.positions[3 * size_t(mesh.triangles[3 * t + k])]; };
  std::vector<double> values(3 * n);
  for (size_t t = 0; t < n; ++t)
    for (int e = 0; e < 3; ++e) {
      const float* a = corner(t, e);
      const float* b = corner(t, (e + 1) % 3);
      double d2 = 0;
      for (int k = 0; k < 3; ++k) d2 += (double(b[k]) - a[k]) * (double(b[k]) - a[k]);
      values[3 * t + e] = d2;
    }
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  const double grow = 0.5 * std::sqrt(values[values.size() / 2]);
  // The box of the bulk of the surface, its corners' 1st to 99th percentile
  // on each axis: a few triangles far off (a stray piece) neither widen it
  // nor, clipped to it, add much, so they cannot hide the crowding in it.
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    for (size_t i = 0; i < 3 * n; ++i) values[i] = mesh.positions[3 * size_t(mesh.triangles[i]) + k];
    const size_t low = values.size() / 100, high = values.size() - 1 - values.size() / 100;
    std::nth_element(values.begin(), values.begin() + low, values.end());
    lo[k] = values[low] - grow;
    std::nth_element(values.begin(), values.begin() + high, values.end());
    hi[k] = values[high] + grow;
  }
  double boxes = 0;
  for (size_t t = 0; t < n; ++t) {
    double volume = 1;
    for (int k = 0; k < 3; ++k) {
      const double a = std::min({corner(t, 0)[k], corner(t, 1)[k], corner(t, 2)[k]}) - grow;
      const double b = std::max({corner(t, 0)[k], corner(t, 1)[k], corner(t, 2)[k]}) + grow;
      volume *= std::max(0.0, std::min(b, hi[k]) - std::max(a, lo[k]));
    }
    boxes += volume;
  }
  const double whole = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
  return whole > 0 ? boxes / whole : 0;
}

double Bounds::diagonal() const {
  double s = 0;
  for (int k = 0; k < 3; ++k) s += (max[k] - min[k]) * (max[k] - min[k]);
  return std::sqrt(s);
}

double Bounds::max_extent() const {
  return std::max({max[0] - min[0], max[1] - min[1], max[2] - min[2]});
}

Bounds compute_bounds(const Mesh& mesh) {
  Bounds b;
  const std::vector<char> used = vertices_on_faces(mesh);
  bool first = true;
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    if (!used.empty() && !used[v]) continue;
    const float* p = &mesh.positions[3 * v];
    for (int k = 0; k < 3; ++k) {
      b.min[k] = first ? p[k] : std::min<double>(b.min[k], p[k]);
      b.max[k] = first ? p[k] : std::max<double>(b.max[k], p[k]);
    }
    first = false;
  }
  return b;
}

std::vector<char> vertices_on_faces(const Mesh& mesh) {
  if (mesh.triangles.empty()) return {};
  std::vector<char> used(mesh.vertex_count(), 0);
  for (uint32_t v : mesh.triangles)
    if (v < used.size()) used[v] = 1;
  return used;
}

std::array<uint32_t, 3> rotated_triangle(uint32_t a, uint32_t b, uint32_t c) {
  if (b < a && b < c) return {b, c, a};
  if (c < a && c < b) return {c, a, b};
  return {a, b, c};
}

Mesh gather_vertices(const Mesh& mesh, const std::vector<uint32_t>& which) {
  Mesh out;
  out.color_channels = mesh.color_channels;
  out.positions = gather_vertex_values(mesh.positions, 3, which);
  if (mesh.has_normals()) out.normals = gather_vertex_values(mesh.normals, 3, which);
  if (mesh.has_uvs()) out.uvs = gather_vertex_values(mesh.uvs, 2, which);
  out.colors = gather_vertex_values(mesh.colors, mesh.color_channels, which);
  return out;
}

bool same_attribute_layout(const Mesh& a, const Mesh& b) {
  return a.has_normals() == b.has_normals() && a.color_channels == b.color_channels && a.uvs == b.uvs;
}

bool same_connectivity(const Mesh& a, const Mesh& b) {
  return a.vertex_count() == b.vertex_count() && a.triangles == b.triangles;
}

}  // namespace ultron
