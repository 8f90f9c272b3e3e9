#include "key_simplification.h"

#include <meshoptimizer.h>

#include <type_traits>

namespace ultron {
namespace {

static_assert(std::is_same_v<uint32_t, unsigned int>, "meshoptimizer takes unsigned int indices");

Mesh gather_vertices(const Mesh& frame, const std::vector<uint32_t>& kept) {
  Mesh out;
  out.positions = gather_vertex_values(frame.positions, 3, kept);
  if (frame.has_normals()) out.normals = gather_vertex_values(frame.normals, 3, kept);
  if (frame.has_uvs()) out.uvs = gather_vertex_values(frame.uvs, 2, kept);
  out.color_channels = frame.color_channels;
  if (frame.has_colors()) out.colors = gather_vertex_values(frame.colors, frame.color_channels, kept);
  return out;
}

}  // namespace

SimplifiedKey simplify_key(const Mesh& frame, double max_error) {
  SimplifiedKey out;
  const size_t n = frame.vertex_count();
  const double diagonal = compute_bounds(frame).diagonal();
  // meshoptimizer measures error relative to its own scale (the box's
  // largest side); the codec's tolerances are relative to the diagonal.
  const float scale = meshopt_simplifyScale(frame.positions.data(), n, 3 * sizeof(float));
  std::vector<uint32_t> triangles(frame.triangles.size());
  size_t count = 0;
  float result_error = 0;
  if (scale > 0 && diagonal > 0 && max_error > 0) {
    // No target count: the error bound alone decides where to stop.
    count = meshopt_simplify(triangles.data(), frame.triangles.data(), frame.triangles.size(), frame.positions.data(), n,
                             3 * sizeof(float), 0, static_cast<float>(max_error * diagonal / scale), 0, &result_error);
  }
  if (count == 0) {
    out.mesh = frame;
    out.source_vertices.resize(n);
    for (uint32_t v = 0; v < n; ++v) out.source_vertices[v] = v;
    return out;
  }
  triangles.resize(count);
  // The kept vertices in their frame order: the key stays a subset of the
  // frame, in the same order, whatever order the collapses took.
  std::vector<char> used(n, 0);
  for (uint32_t v : triangles) used[v] = 1;
  std::vector<uint32_t> renumbered(n, UINT32_MAX);
  for (uint32_t v = 0; v < n; ++v)
    if (used[v]) {
      renumbered[v] = static_cast<uint32_t>(out.source_vertices.size());
      out.source_vertices.push_back(v);
    }
  out.mesh = gather_vertices(frame, out.source_vertices);
  for (uint32_t& v : triangles) v = renumbered[v];
  out.mesh.triangles = std::move(triangles);
  out.error = double(result_error) * scale / diagonal;
  return out;
}

bool KeyReduction::matches(const Mesh& frame) const {
  return frame.vertex_count() == source_vertex_count && frame.triangles == source_triangles;
}

Mesh KeyReduction::reduce(const Mesh& frame, const Mesh& key) const {
  Mesh out = gather_vertices(frame, kept);
  out.triangles = key.triangles;
  return out;
}

}  // namespace ultron
