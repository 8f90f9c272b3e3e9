// Colour difference between two coloured surfaces on the geometric metric's
// samples: what a viewer sees of a deformed key whose colours were taken from
// another frame's surface, or of a key simplified past its colour detail.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include "ultron/metrics.h"

namespace ultron {
namespace {

// Colour differences (0-255 units) below this are the rounding of
// interpolating at a closest point.
constexpr double kColorResolution = 1e-6;
// A point on a seam whose corners have more combinations of copies than
// this takes, corner by corner, the copy nearest the colour compared.
constexpr size_t kMaxSeamCombinations = 64;

double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

double squared_difference(const double a[3], const double b[3]) {
  double d2 = 0;
  for (int c = 0; c < 3; ++c) d2 += (a[c] - b[c]) * (a[c] - b[c]);
  return d2;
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

SurfaceColors::SurfaceColors(const Mesh& mesh) : mesh_(mesh), next_copy_(mesh.vertex_count()) {
  const size_t n = mesh.vertex_count();
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  auto position = [&](uint32_t v) { return &mesh.positions[3 * size_t(v)]; };
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const int c = std::memcmp(position(a), position(b), 3 * sizeof(float));
    return c != 0 ? c < 0 : a < b;
  });
  // Each run of vertices at one position (bit for bit) becomes a ring.
  for (size_t i = 0; i < n;) {
    size_t j = i + 1;
    while (j < n && std::memcmp(position(order[i]), position(order[j]), 3 * sizeof(float)) == 0) ++j;
    for (size_t k = i; k < j; ++k) next_copy_[order[k]] = order[k + 1 < j ? k + 1 : i];
    i = j;
  }
}

void SurfaceColors::vertex(uint32_t v, double out[3]) const {
  for (int c = 0; c < 3; ++c) out[c] = mesh_.colors[mesh_.color_channels * size_t(v) + c];
}

void SurfaceColors::of_sample(const SurfaceSamples& samples, size_t i, double out[3]) const {
  if (i < samples.vertex_samples) return vertex(samples.origin[i], out);
  SurfaceQuery::Hit on;
  on.triangle = samples.origin[i];
  on.point = {samples.points[3 * i], samples.points[3 * i + 1], samples.points[3 * i + 2]};
  const double none[3] = {0, 0, 0};
  at(on, none, out, false);
}

void SurfaceColors::at(const SurfaceQuery::Hit& hit, const double wanted[3], double out[3], bool seams) const {
  const uint32_t* f = &mesh_.triangles[3 * size_t(hit.triangle)];
  double w[3];
  barycentric(hit.point.data(), &mesh_.positions[3 * size_t(f[0])], &mesh_.positions[3 * size_t(f[1])],
              &mesh_.positions[3 * size_t(f[2])], w);
  auto blend = [&](const uint32_t corner[3], double c[3]) {
    double colour[3][3];
    for (int k = 0; k < 3; ++k) vertex(corner[k], colour[k]);
    for (int ch = 0; ch < 3; ++ch) c[ch] = w[0] * colour[0][ch] + w[1] * colour[1][ch] + w[2] * colour[2][ch];
  };
  // Per corner, its copies (itself alone off seams, or where its weight is
  // nothing: a point on the opposite edge does not see it).
  auto has_copies = [&](int k) { return seams && next_copy_[f[k]] != f[k] && std::fabs(w[k]) > 1e-9; };
  if (!has_copies(0) && !has_copies(1) && !has_copies(2)) return blend(f, out);
  std::vector<uint32_t> copies[3];
  size_t combinations = 1;
  for (int k = 0; k < 3; ++k) {
    copies[k].push_back(f[k]);
    if (has_copies(k))
      for (uint32_t v = next_copy_[f[k]]; v != f[k]; v = next_copy_[v]) copies[k].push_back(v);
    combinations *= copies[k].size();
  }
  uint32_t corner[3];
  if (combinations > kMaxSeamCombinations) {
    for (int k = 0; k < 3; ++k) {
      double best = std::numeric_limits<double>::infinity();
      for (uint32_t v : copies[k]) {
        double c[3];
        vertex(v, c);
        const double d2 = squared_difference(c, wanted);
        if (d2 < best) best = d2, corner[k] = v;
      }
    }
    return blend(corner, out);
  }
  double best = std::numeric_limits<double>::infinity();
  for (uint32_t a : copies[0])
    for (uint32_t b : copies[1])
      for (uint32_t c : copies[2]) {
        const uint32_t tried[3] = {a, b, c};
        double colour[3];
        blend(tried, colour);
        const double d2 = squared_difference(colour, wanted);
        if (d2 < best) {
          best = d2;
          for (int ch = 0; ch < 3; ++ch) out[ch] = colour[ch];
        }
      }
}

double color_difference_squared(const SurfaceColors& from, const SurfaceSamples& samples, size_t i,
                                const SurfaceColors& to, const SurfaceQuery::Hit& hit) {
  double own[3], there[3];
  from.of_sample(samples, i, own);
  to.at(hit, own, there);
  const double d2 = squared_difference(own, there);
  // Interpolation's rounding, not a difference: the same colours measure 0.
  return d2 > kColorResolution * kColorResolution ? d2 : 0.0;
}

double color_psnr_db(double mse) {
  return mse > 0 ? 10.0 * std::log10(kColorPeak * kColorPeak / mse) : std::numeric_limits<double>::infinity();
}

}  // namespace ultron
