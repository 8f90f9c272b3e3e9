// Merging vertices that are one point of the surface.
#include <algorithm>
#include <cstring>
#include <numeric>

#include "ultron/mesh.h"

namespace ultron {
namespace {

// Everything a vertex carries, as bits: two vertices merge only when the
// positions and every attribute are the same floats (no tolerance, so a
// merged mesh shows exactly the input's values).
struct VertexBits {
  const Mesh& m;
  uint32_t word(const std::vector<float>& values, size_t i) const {
    const float f = values[i] + 0.f;  // -0 is +0: the same point
    uint32_t w;
    std::memcpy(&w, &f, sizeof w);
    return w;
  }
  int compare(uint32_t a, uint32_t b) const {
    auto cmp = [&](const std::vector<float>& values, size_t per) {
      for (size_t k = 0; k < per; ++k) {
        const uint32_t x = word(values, per * a + k), y = word(values, per * b + k);
        if (x != y) return x < y ? -1 : 1;
      }
      return 0;
    };
    if (int c = cmp(m.positions, 3)) return c;
    if (int c = cmp(m.normals, m.has_normals() ? 3 : 0)) return c;
    if (int c = cmp(m.uvs, m.has_uvs() ? 2 : 0)) return c;
    const size_t ch = m.color_channels;
    if (ch == 0) return 0;  // no colours: no data to compare (memcmp wants pointers even for 0 bytes)
    return std::memcmp(m.colors.data() + ch * a, m.colors.data() + ch * b, ch);
  }
};

}  // namespace

Mesh weld_coincident_vertices(const Mesh& mesh) {
  const size_t n = mesh.vertex_count();
  const VertexBits bits{mesh};
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const int c = bits.compare(a, b);
    return c != 0 ? c < 0 : a < b;
  });
  // Each vertex stands for itself or for the first vertex equal to it.
  std::vector<uint32_t> first(n);
  for (size_t i = 0; i < n; ++i)
    first[order[i]] = i > 0 && bits.compare(order[i - 1], order[i]) == 0 ? first[order[i - 1]] : order[i];
  std::vector<uint32_t> kept, index(n);
  for (uint32_t v = 0; v < n; ++v) {
    if (first[v] == v) index[v] = static_cast<uint32_t>(kept.size()), kept.push_back(v);
    else index[v] = index[first[v]];
  }

  Mesh out = gather_vertices(mesh, kept);
  out.triangles.reserve(mesh.triangles.size());
  for (size_t t = 0; t < mesh.triangles.size(); t += 3) {
    const uint32_t a = index[mesh.triangles[t]], b = index[mesh.triangles[t + 1]], c = index[mesh.triangles[t + 2]];
    // Two corners at one point: no area, and no longer a triangle.
    if (a == b || b == c || c == a) continue;
    out.triangles.insert(out.triangles.end(), {a, b, c});
  }
  return out;
}

}  // namespace ultron
