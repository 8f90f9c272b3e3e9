// Colour difference between two coloured surfaces on the geometric metric's
// samples: what a viewer sees of a deformed key whose colours were taken from
// another frame's surface, or of a key simplified past its colour detail.
#include <cmath>
#include <limits>

#include "ultron/metrics.h"

namespace ultron {
namespace {

// Colour differences (0-255 units) below this are the rounding of
// interpolating at a closest point.
constexpr double kColorResolution = 1e-6;

double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The first three channels of `mesh`'s colour at point `p` on triangle `tri`.
void color_on_triangle(const Mesh& mesh, uint32_t tri, const double* p, double out[3]) {
  const uint32_t* f = &mesh.triangles[3 * size_t(tri)];
  double w[3];
  barycentric(p, &mesh.positions[3 * size_t(f[0])], &mesh.positions[3 * size_t(f[1])], &mesh.positions[3 * size_t(f[2])], w);
  for (int c = 0; c < 3; ++c) {
    out[c] = 0;
    for (int k = 0; k < 3; ++k) out[c] += w[k] * mesh.colors[mesh.color_channels * size_t(f[k]) + c];
  }
}

}  // namespace

void barycentric(const double* p, const float* a, const float* b, const float* c, double w[3]) {
  const double v0[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
  const double v1[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
  const double v2[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
  const double d00 = dot(v0, v0), d01 = dot(v0, v1), d11 = dot(v1, v1), d20 = dot(v2, v0), d21 = dot(v2, v1);
  const double den = d00 * d11 - d01 * d01;
  if (!(std::fabs(den) > 0)) {
    w[0] = 1, w[1] = 0, w[2] = 0;
    return;
  }
  w[1] = (d11 * d20 - d01 * d21) / den;
  w[2] = (d00 * d21 - d01 * d20) / den;
  w[0] = 1 - w[1] - w[2];
}

bool colors_comparable(const Mesh& a, const Mesh& b) { return a.color_channels >= 3 && b.color_channels >= 3; }

double color_difference_squared(const Mesh& from, const SurfaceSamples& samples, size_t i, const Mesh& to,
                                const SurfaceQuery::Hit& hit) {
  double own[3];
  if (i < samples.vertex_samples) {
    for (int c = 0; c < 3; ++c) own[c] = from.colors[from.color_channels * size_t(samples.origin[i]) + c];
  } else {
    color_on_triangle(from, samples.origin[i], &samples.points[3 * i], own);
  }
  double there[3];
  color_on_triangle(to, hit.triangle, hit.point.data(), there);
  double d2 = 0;
  for (int c = 0; c < 3; ++c) d2 += (own[c] - there[c]) * (own[c] - there[c]);
  // Interpolation's rounding, not a difference: the same colours measure 0.
  return d2 > kColorResolution * kColorResolution ? d2 : 0.0;
}

double color_mse_to(const Mesh& from, const SurfaceSamples& samples, const Mesh& to, const SurfaceQuery& to_surface) {
  const size_t count = samples.origin.size();
  if (count == 0) return 0;
  double sum = 0;
  for (size_t i = 0; i < count; ++i)
    sum += color_difference_squared(from, samples, i, to, to_surface.closest(&samples.points[3 * i]));
  return sum / (3.0 * double(count));
}

double color_psnr_db(double mse) {
  return mse > 0 ? 10.0 * std::log10(kColorPeak * kColorPeak / mse) : std::numeric_limits<double>::infinity();
}

}  // namespace ultron
