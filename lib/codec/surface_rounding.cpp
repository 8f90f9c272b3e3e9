#include "surface_rounding.h"

#include <algorithm>
#include <cmath>

namespace ultron::codec {

SurfaceFrame make_surface_frame(const Mesh& frame, const SegmentGrid& grid, const Traversal& traversal,
                                const std::vector<uint32_t>& source, double lambda) {
  // Area-weighted: a sliver's normal is noise, a large triangle's is the
  // surface.
  std::vector<double> sum(frame.positions.size(), 0.0);
  for (size_t t = 0; t + 2 < frame.triangles.size(); t += 3) {
    const float* a = &frame.positions[3 * size_t(frame.triangles[t])];
    const float* b = &frame.positions[3 * size_t(frame.triangles[t + 1])];
    const float* c = &frame.positions[3 * size_t(frame.triangles[t + 2])];
    const double u[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
    const double w[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
    const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) sum[3 * size_t(frame.triangles[t + k]) + d] += n[d];
  }
  SurfaceFrame s;
  s.lambda = lambda;
  s.max_value = grid.max_value();
  const size_t n = traversal.size();
  s.position.resize(3 * n);
  s.normal.assign(3 * n, 0.0);
  const double step = grid.delta();
  for (size_t i = 0; i < n; ++i) {
    const size_t v = 3 * size_t(source[traversal.order[i]]);
    for (int c = 0; c < 3; ++c) s.position[3 * i + c] = (double(frame.positions[v + c]) - grid.origin[c]) / step;
    const double len = std::sqrt(sum[v] * sum[v] + sum[v + 1] * sum[v + 1] + sum[v + 2] * sum[v + 2]);
    if (len > 0)
      for (int c = 0; c < 3; ++c) s.normal[3 * i + c] = sum[v + c] / len;
  }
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
    const double cost = model.cost(static_cast<int32_t>(x - predicted), activity, fraction) + frame.lambda * d * d;
    if (cost < best_cost) best = x, best_cost = cost;
  }
  *across += n[c] * (best - v);
  return static_cast<int32_t>(best);
}

}  // namespace ultron::codec
