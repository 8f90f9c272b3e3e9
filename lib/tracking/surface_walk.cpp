#include "surface_walk.h"

#include <cmath>
#include <limits>

namespace ultron::tracking {
namespace {

// Where on a triangle its closest point to a query lies: at corner k, on the
// edge between corners i and j, or inside.
struct OnTriangle {
  double point[3];
  double squared_distance;
  enum Region { kCorner, kEdge, kInside } region;
  int i, j;  // the corner (i), or the edge's corners (i, j)
};

double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The closest point by the triangle's Voronoi regions: the corners first, then
// the edges, then the inside. Returns false for a triangle with no area.
template <class Real>
bool closest_on_triangle(const double q[3], const Real* a, const Real* b, const Real* c, OnTriangle* out) {
  const double ab[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
  const double ac[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
  const double n[3] = {ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2], ab[0] * ac[1] - ab[1] * ac[0]};
  if (!(dot(n, n) > 0)) return false;
  auto finish = [&](double wb, double wc, OnTriangle::Region region, int i, int j) {
    for (int m = 0; m < 3; ++m) out->point[m] = a[m] + wb * ab[m] + wc * ac[m];
    const double d[3] = {q[0] - out->point[0], q[1] - out->point[1], q[2] - out->point[2]};
    out->squared_distance = dot(d, d);
    out->region = region;
    out->i = i;
    out->j = j;
    return true;
  };
  const double ap[3] = {q[0] - a[0], q[1] - a[1], q[2] - a[2]};
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return finish(0, 0, OnTriangle::kCorner, 0, 0);
  const double bp[3] = {q[0] - b[0], q[1] - b[1], q[2] - b[2]};
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return finish(1, 0, OnTriangle::kCorner, 1, 1);
  const double cp[3] = {q[0] - c[0], q[1] - c[1], q[2] - c[2]};
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return finish(0, 1, OnTriangle::kCorner, 2, 2);
  // The signed areas of the sub-triangles opposite each corner (times |n|).
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return finish(d1 / (d1 - d3), 0, OnTriangle::kEdge, 0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return finish(0, d2 / (d2 - d6), OnTriangle::kEdge, 0, 2);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return finish(1 - t, t, OnTriangle::kEdge, 1, 2);
  }
  const double inv = 1.0 / (va + vb + vc);
  return finish(vb * inv, vc * inv, OnTriangle::kInside, 0, 0);
}

// Each step strictly lowers the distance, so the walk cannot cycle; the cap
// only bounds a walk along a long shallow valley.
constexpr int kMaxSteps = 64;

}  // namespace

double mean_edge_length(const std::vector<float>& positions, const std::vector<uint32_t>& triangles) {
  double sum = 0;
  size_t count = 0;
  const size_t vertex_count = positions.size() / 3;
  for (size_t t = 0; t + 2 < triangles.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = triangles[t + k], b = triangles[t + (k + 1) % 3];
      if (a >= vertex_count || b >= vertex_count) continue;
      double d2 = 0;
      for (int c = 0; c < 3; ++c) {
        const double d = double(positions[3 * size_t(a) + c]) - positions[3 * size_t(b) + c];
        d2 += d * d;
      }
      sum += std::sqrt(d2);
      ++count;
    }
  return count ? sum / double(count) : 0.0;
}

SurfaceWalk::SurfaceWalk(const std::vector<uint32_t>& triangles, size_t vertex_count)
    : triangles_(triangles), fans_(vertex_fans(triangles, vertex_count)) {}

template <class Real>
SurfaceQuery::Hit SurfaceWalk::walk(const Real* positions, const double query[3], uint32_t start) const {
  SurfaceQuery::Hit hit;
  hit.point = {0, 0, 0};
  hit.triangle = UINT32_MAX;
  hit.squared_distance = std::numeric_limits<double>::infinity();
  // The fans hold only triangles with distinct corners in range
  // (vertex_fans): only the start needs that check.
  if (size_t(start) >= triangles_.size() / 3) return hit;
  const uint32_t* s = &triangles_[3 * size_t(start)];
  const size_t vertex_count = fans_.first.size() - 1;
  if (s[0] == s[1] || s[1] == s[2] || s[0] == s[2]) return hit;
  if (s[0] >= vertex_count || s[1] >= vertex_count || s[2] >= vertex_count) return hit;
  auto on = [&](uint32_t t, OnTriangle* out) {
    const uint32_t* f = &triangles_[3 * size_t(t)];
    return closest_on_triangle(query, positions + 3 * size_t(f[0]), positions + 3 * size_t(f[1]),
                               positions + 3 * size_t(f[2]), out);
  };
  OnTriangle best;
  if (!on(start, &best)) return hit;
  uint32_t current = start;
  // A point on an edge or corner can only improve on the triangles that
  // share it (the triangles of the fan that hold the edge's other end, or the
  // whole fan); a point inside, on the three across its edges (where the
  // surface folds towards the query, the far side of a valley).
  auto fan = [&](uint32_t v) { return fans_.triangles.data() + fans_.first[v]; };
  auto improve = [&](uint32_t pivot, uint32_t must_have, uint32_t* next, OnTriangle* next_best) {
    for (const uint32_t* it = fan(pivot); it != fan(pivot + 1); ++it) {
      const uint32_t t = *it;
      if (t == current) continue;
      const uint32_t* g = &triangles_[3 * size_t(t)];
      if (must_have != UINT32_MAX && g[0] != must_have && g[1] != must_have && g[2] != must_have) continue;
      OnTriangle candidate;
      if (on(t, &candidate) && candidate.squared_distance < next_best->squared_distance) {
        *next_best = candidate;
        *next = t;
      }
    }
  };
  for (int step = 0; step < kMaxSteps; ++step) {
    const uint32_t* f = &triangles_[3 * size_t(current)];
    uint32_t next = current;
    OnTriangle next_best = best;
    if (best.region == OnTriangle::kCorner) improve(f[best.i], UINT32_MAX, &next, &next_best);
    else if (best.region == OnTriangle::kEdge) improve(f[best.i], f[best.j], &next, &next_best);
    else
      for (int c = 0; c < 3; ++c) improve(f[c], f[(c + 1) % 3], &next, &next_best);
    if (next == current) break;
    current = next;
    best = next_best;
  }
  hit.point = {best.point[0], best.point[1], best.point[2]};
  hit.triangle = current;
  hit.squared_distance = best.squared_distance;
  return hit;
}

SurfaceQuery::Hit SurfaceWalk::closest(const float* positions, const double query[3], uint32_t start) const {
  return walk(positions, query, start);
}
SurfaceQuery::Hit SurfaceWalk::closest(const double* positions, const double query[3], uint32_t start) const {
  return walk(positions, query, start);
}

SurfaceQuery::Hit closest_exactly(const SurfaceWalk& walk, const SurfaceQuery& tree, const float* positions,
                                  const double query[3], uint32_t start, double exact_below) {
  const SurfaceQuery::Hit walked = walk.closest(positions, query, start);
  // An unusable start (no area) leaves the tree on its own.
  if (walked.triangle == UINT32_MAX) return tree.closest(query);
  if (walked.squared_distance <= exact_below * exact_below) return walked;
  return tree.closest(query, walked);
}

}  // namespace ultron::tracking
