// Deterministic area-uniform surface sampling: stratified along the cumulative
// area with hashed jitter, so results are reproducible and need no RNG state.
#include <algorithm>
#include <cmath>

#include "ultron/metrics.h"

namespace ultron {
namespace {

// splitmix64: a well-mixed hash of the sample number.
uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
double unit(uint64_t h) { return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0); }

}  // namespace

std::vector<double> sample_surface(const Mesh& mesh, const SamplingOptions& options) {
  return sample_surface_with_origins(mesh, options).points;
}

SurfaceSamples sample_surface_with_origins(const Mesh& mesh, const SamplingOptions& options) {
  const size_t n = mesh.vertex_count();
  const size_t t_count = mesh.triangle_count();
  SurfaceSamples out;
  std::vector<double>& samples = out.points;
  std::vector<char> used(n, 0);
  std::vector<double> cumulative(t_count);
  double total = 0;
  for (size_t t = 0; t < t_count; ++t) {
    const float* a = &mesh.positions[3 * mesh.triangles[3 * t]];
    const float* b = &mesh.positions[3 * mesh.triangles[3 * t + 1]];
    const float* c = &mesh.positions[3 * mesh.triangles[3 * t + 2]];
    double u[3], v[3];
    for (int k = 0; k < 3; ++k) u[k] = double(b[k]) - a[k], v[k] = double(c[k]) - a[k];
    double cx = u[1] * v[2] - u[2] * v[1], cy = u[2] * v[0] - u[0] * v[2], cz = u[0] * v[1] - u[1] * v[0];
    const double area = 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
    // The surface is the triangles with an area (SurfaceQuery skips the
    // others): a vertex only zero-area faces use is not on it.
    if (area > 0)
      for (int k = 0; k < 3; ++k) used[mesh.triangles[3 * t + k]] = 1;
    total += area;
    cumulative[t] = total;
  }
  for (size_t i = 0; i < n; ++i) {
    if (!used[i]) continue;
    for (int k = 0; k < 3; ++k) samples.push_back(mesh.positions[3 * i + k]);
    out.origin.push_back(static_cast<uint32_t>(i));
  }
  out.vertex_samples = out.origin.size();

  if (!(total > 0)) return out;
  const size_t count = std::max(options.min_area_samples,
                                static_cast<size_t>(std::ceil(options.samples_per_triangle * double(t_count))));
  samples.reserve(samples.size() + 3 * count);
  out.origin.reserve(out.origin.size() + count);
  for (size_t s = 0; s < count; ++s) {
    const uint64_t h = mix(s);
    const double target = (double(s) + unit(h)) / double(count) * total;
    size_t t = static_cast<size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), target) - cumulative.begin());
    if (t >= t_count) t = t_count - 1;
    // Uniform point in the triangle: (1 - sqrt(r1), sqrt(r1)(1 - r2), sqrt(r1) r2).
    const double r1 = std::sqrt(unit(mix(h))), r2 = unit(mix(h ^ 0x5bd1e995));
    const double wa = 1 - r1, wb = r1 * (1 - r2), wc = r1 * r2;
    const float* a = &mesh.positions[3 * mesh.triangles[3 * t]];
    const float* b = &mesh.positions[3 * mesh.triangles[3 * t + 1]];
    const float* c = &mesh.positions[3 * mesh.triangles[3 * t + 2]];
    for (int k = 0; k < 3; ++k) samples.push_back(wa * a[k] + wb * b[k] + wc * c[k]);
    out.origin.push_back(static_cast<uint32_t>(t));
  }
  return out;
}

}  // namespace ultron
