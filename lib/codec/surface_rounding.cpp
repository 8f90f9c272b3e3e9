#include "surface_rounding.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace ultron::codec {

SurfaceFrame make_surface_frame(const Mesh& frame, const SegmentGrid& grid, const Traversal& traversal,
                                const std::vector<uint32_t>& source, double lambda) {
  const std::vector<std::array<double, 3>> normals = vertex_normals(frame.positions, frame.triangles);
  SurfaceFrame s;
  s.lambda = lambda;
  s.max_value = grid.max_value();
  const size_t n = traversal.size();
  s.position.resize(3 * n);
  s.normal.resize(3 * n);
  const double step = grid.delta();
  for (size_t i = 0; i < n; ++i) {
    const uint32_t v = source[traversal.order[i]];
    for (int c = 0; c < 3; ++c) {
      s.position[3 * i + c] = (double(frame.positions[3 * size_t(v) + c]) - grid.origin[c]) / step;
      s.normal[3 * i + c] = normals[v][c];
    }
  }
  // Sorted by place in the frame, then by traversal position: each run of
  // one place starts with the vertex coded first.
  std::vector<uint32_t> by_place(n);
  for (uint32_t i = 0; i < n; ++i) by_place[i] = i;
  auto place = [&](uint32_t i) {
    const float* p = &frame.positions[3 * size_t(source[traversal.order[i]])];
    return std::array<float, 3>{p[0], p[1], p[2]};
  };
  std::sort(by_place.begin(), by_place.end(), [&](uint32_t a, uint32_t b) {
    const auto pa = place(a), pb = place(b);
    return pa != pb ? pa < pb : a < b;
  });
  s.same_as.resize(n);
  for (size_t k = 0; k < n; ++k)
    s.same_as[by_place[k]] = k > 0 && place(by_place[k]) == place(by_place[k - 1]) ? s.same_as[by_place[k - 1]] : by_place[k];
  return s;
}

int32_t round_on_surface(const SurfaceFrame& frame, size_t i, int c, int32_t predicted, const ResidualModel& model,
                         int activity, int fraction, double* across) {
  const double v = frame.position[3 * i + c];
  const double* n = &frame.normal[3 * i];
  const double max = double(frame.max_value);
  // A vertex on no triangle has no surface to slide along: its own cell.
  if (n[0] == 0 && n[1] == 0 && n[2] == 0) return static_cast<int32_t>(std::clamp(std::floor(v + 0.5), 0.0, max));
  const double lo = std::max(0.0, std::ceil(v - kSurfaceReach)), hi = std::min(max, std::floor(v + kSurfaceReach));
  double best = std::clamp(std::floor(v + 0.5), 0.0, max);
  double best_cost = INFINITY;
  for (double x = lo; x <= hi; x += 1) {
    const double d = *across + n[c] * (x - v);
    const int64_t r = std::clamp<int64_t>(static_cast<int64_t>(x) - predicted, -(int64_t(1) << 30), int64_t(1) << 30);
    const double cost = model.cost(static_cast<int32_t>(r), activity, fraction) + frame.lambda * d * d;
    if (cost < best_cost) best = x, best_cost = cost;
  }
  *across += n[c] * (best - v);
  return static_cast<int32_t>(best);
}

}  // namespace ultron::codec
