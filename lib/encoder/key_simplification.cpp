#include "key_simplification.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <map>
#include <type_traits>

namespace ultron {
namespace {

static_assert(std::is_same_v<uint32_t, unsigned int>, "meshoptimizer takes unsigned int indices");

uint32_t find_root(std::vector<uint32_t>& parent, uint32_t v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

// meshoptimizer's error is one-sided: a collapse is priced by the distance
// of the new surface from the old triangles' planes, so a small separate
// piece (a ball, a stray blob) can collapse to nothing within the bound
// while its frame points end up far from every remaining triangle. A piece
// of the frame left with no triangle gets its own triangles back.
void restore_vanished_pieces(const Mesh& frame, std::vector<uint32_t>* kept_triangles) {
  const std::vector<uint32_t>& all = frame.triangles;
  std::vector<uint32_t> parent(frame.vertex_count());
  for (uint32_t v = 0; v < parent.size(); ++v) parent[v] = v;
  for (size_t t = 0; t < all.size(); t += 3)
    for (int k = 1; k < 3; ++k) {
      const uint32_t a = find_root(parent, all[t]), b = find_root(parent, all[t + k]);
      if (a != b) parent[b] = a;
    }
  std::vector<char> piece_kept(parent.size(), 0);
  for (uint32_t v : *kept_triangles) piece_kept[find_root(parent, v)] = 1;
  for (size_t t = 0; t < all.size(); t += 3)
    if (!piece_kept[find_root(parent, all[t])]) kept_triangles->insert(kept_triangles->end(), &all[t], &all[t] + 3);
}

// Collapses that close a small pocket can leave a fin: two faces on the same
// three vertices wound both ways, a sheet of no volume. Draco's Edgebreaker
// cannot keep one as it is: it decodes the pair wound alike, or maps a
// corner beside it to the neighbouring point, and the key then fell back to
// Draco's sequential method (151 KB for a key of 20 KB on the varying
// sample). The surface is the same without it: both faces go.
void drop_fins(std::vector<uint32_t>* triangles) {
  std::map<std::array<uint32_t, 3>, int> count;
  for (size_t t = 0; t < triangles->size(); t += 3) ++count[rotated_triangle((*triangles)[t], (*triangles)[t + 1], (*triangles)[t + 2])];
  std::map<std::array<uint32_t, 3>, int> to_drop;
  for (const auto& [face, n] : count) {
    const auto reverse = count.find(rotated_triangle(face[0], face[2], face[1]));
    if (reverse != count.end()) to_drop[face] = std::min(n, reverse->second);
  }
  if (to_drop.empty()) return;
  std::vector<uint32_t> kept;
  kept.reserve(triangles->size());
  for (size_t t = 0; t < triangles->size(); t += 3) {
    const auto drop = to_drop.find(rotated_triangle((*triangles)[t], (*triangles)[t + 1], (*triangles)[t + 2]));
    if (drop != to_drop.end() && drop->second > 0) {
      --drop->second;
      continue;
    }
    kept.insert(kept.end(), triangles->begin() + t, triangles->begin() + t + 3);
  }
  *triangles = std::move(kept);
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
  drop_fins(&triangles);
  restore_vanished_pieces(frame, &triangles);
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
