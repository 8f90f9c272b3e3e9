#include "marching_tetrahedra.h"

#include <cmath>
#include <unordered_map>

namespace ultron::sample {
namespace {

// Corner c of a cell sits at (c & 1, (c >> 1) & 1, (c >> 2) & 1).
constexpr int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
constexpr int kBlock = 4;

}  // namespace

Mesh marching_tetrahedra(const std::function<double(const Vec3&)>& f, const Grid& g) {
  const int px = g.nx + 1, py = g.ny + 1, pz = g.nz + 1;
  auto point_index = [&](int x, int y, int z) { return (static_cast<int64_t>(z) * py + y) * px + x; };
  auto point_pos = [&](int x, int y, int z) {
    return Vec3{g.origin[0] + x * g.cell, g.origin[1] + y * g.cell, g.origin[2] + z * g.cell};
  };
  std::vector<float> value(static_cast<size_t>(px) * py * pz, NAN);
  auto value_at = [&](int x, int y, int z) {
    float& v = value[static_cast<size_t>(point_index(x, y, z))];
    if (std::isnan(v)) {
      double d = f(point_pos(x, y, z));
      // An exact zero would put one surface vertex on several edges at once.
      if (std::fabs(d) < 1e-9) d = 1e-9;
      v = static_cast<float>(d);
    }
    return v;
  };

  Mesh mesh;
  std::unordered_map<uint64_t, uint32_t> vertex_of_edge;
  auto edge_vertex = [&](const int a[3], const int b[3]) {
    int64_t ia = point_index(a[0], a[1], a[2]), ib = point_index(b[0], b[1], b[2]);
    if (ia > ib) std::swap(ia, ib), std::swap(a, b);
    const uint64_t key = static_cast<uint64_t>(ia) * static_cast<uint64_t>(px) * py * pz + static_cast<uint64_t>(ib);
    auto it = vertex_of_edge.find(key);
    if (it != vertex_of_edge.end()) return it->second;
    const double va = value_at(a[0], a[1], a[2]), vb = value_at(b[0], b[1], b[2]);
    const double t = va / (va - vb);
    const Vec3 pa = point_pos(a[0], a[1], a[2]), pb = point_pos(b[0], b[1], b[2]);
    const uint32_t id = static_cast<uint32_t>(mesh.vertex_count());
    for (int k = 0; k < 3; ++k) mesh.positions.push_back(static_cast<float>(pa[k] + t * (pb[k] - pa[k])));
    vertex_of_edge.emplace(key, id);
    return id;
  };
  auto emit = [&](uint32_t v0, uint32_t v1, uint32_t v2, const Vec3& outward) {
    const float* a = &mesh.positions[3 * v0];
    const float* b = &mesh.positions[3 * v1];
    const float* c = &mesh.positions[3 * v2];
    const Vec3 n = cross(Vec3{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, Vec3{c[0] - a[0], c[1] - a[1], c[2] - a[2]});
    if (dot(n, outward) < 0) std::swap(v1, v2);
    mesh.triangles.insert(mesh.triangles.end(), {v0, v1, v2});
  };

  const double block_reach = 1.5 * kBlock * g.cell * std::sqrt(3.0) / 2;
  for (int bz = 0; bz < g.nz; bz += kBlock) {
    for (int by = 0; by < g.ny; by += kBlock) {
      for (int bx = 0; bx < g.nx; bx += kBlock) {
        const Vec3 center = point_pos(bx, by, bz);
        const Vec3 mid = add(center, scale(Vec3{1, 1, 1}, 0.5 * kBlock * g.cell));
        if (std::fabs(f(mid)) > block_reach) continue;
        for (int z = bz; z < std::min(bz + kBlock, g.nz); ++z) {
          for (int y = by; y < std::min(by + kBlock, g.ny); ++y) {
            for (int x = bx; x < std::min(bx + kBlock, g.nx); ++x) {
              int corner[8][3];
              float v[8];
              for (int c = 0; c < 8; ++c) {
                corner[c][0] = x + (c & 1);
                corner[c][1] = y + ((c >> 1) & 1);
                corner[c][2] = z + ((c >> 2) & 1);
                v[c] = value_at(corner[c][0], corner[c][1], corner[c][2]);
              }
              for (const auto& tet : kTets) {
                int in[4], out[4], ni = 0, no = 0;
                for (int k = 0; k < 4; ++k) (v[tet[k]] < 0 ? in[ni++] : out[no++]) = tet[k];
                if (ni == 0 || no == 0) continue;
                Vec3 c_in{0, 0, 0}, c_out{0, 0, 0};
                for (int k = 0; k < ni; ++k) c_in = add(c_in, scale(point_pos(corner[in[k]][0], corner[in[k]][1], corner[in[k]][2]), 1.0 / ni));
                for (int k = 0; k < no; ++k) c_out = add(c_out, scale(point_pos(corner[out[k]][0], corner[out[k]][1], corner[out[k]][2]), 1.0 / no));
                const Vec3 outward = sub(c_out, c_in);
                if (ni == 1 || no == 1) {
                  const int lone = ni == 1 ? in[0] : out[0];
                  const int* others = ni == 1 ? out : in;
                  emit(edge_vertex(corner[lone], corner[others[0]]), edge_vertex(corner[lone], corner[others[1]]),
                       edge_vertex(corner[lone], corner[others[2]]), outward);
                } else {
                  const uint32_t ac = edge_vertex(corner[in[0]], corner[out[0]]);
                  const uint32_t ad = edge_vertex(corner[in[0]], corner[out[1]]);
                  const uint32_t bd = edge_vertex(corner[in[1]], corner[out[1]]);
                  const uint32_t bc = edge_vertex(corner[in[1]], corner[out[0]]);
                  emit(ac, ad, bd, outward);
                  emit(ac, bd, bc, outward);
                }
              }
            }
          }
        }
      }
    }
  }
  return mesh;
}

}  // namespace ultron::sample
