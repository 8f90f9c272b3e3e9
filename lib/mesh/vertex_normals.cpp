#include <array>
#include <cmath>

#include "ultron/mesh.h"

namespace ultron {
namespace {

template <class Real>
std::vector<std::array<double, 3>> area_weighted_normals(const std::vector<Real>& p, const std::vector<uint32_t>& tri) {
  std::vector<std::array<double, 3>> n(p.size() / 3, {0, 0, 0});
  for (size_t t = 0; t + 2 < tri.size(); t += 3) {
    const Real* a = &p[3 * size_t(tri[t])];
    const Real* b = &p[3 * size_t(tri[t + 1])];
    const Real* c = &p[3 * size_t(tri[t + 2])];
    const double u[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
    const double v[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
    const double x[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    for (int k = 0; k < 3; ++k)
      for (int r = 0; r < 3; ++r) n[tri[t + k]][r] += x[r];
  }
  for (auto& v : n) {
    const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0) v = {v[0] / l, v[1] / l, v[2] / l};
  }
  return n;
}

}  // namespace

std::vector<std::array<double, 3>> vertex_normals(const std::vector<double>& p, const std::vector<uint32_t>& tri) {
  return area_weighted_normals(p, tri);
}

std::vector<std::array<double, 3>> vertex_normals(const std::vector<float>& p, const std::vector<uint32_t>& tri) {
  return area_weighted_normals(p, tri);
}

}  // namespace ultron
