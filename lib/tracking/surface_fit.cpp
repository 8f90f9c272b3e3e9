#include "surface_fit.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <future>
#include <utility>

#include "surface_transfer.h"
#include "surface_walk.h"
#include "two_cores.h"

namespace ultron::tracking {
namespace {

struct PointRow {
  // The corners of the key triangle closest to the frame vertex, kept here
  // rather than looked up in every conjugate-gradient step: that look-up
  // was the fit's costliest cache miss.
  uint32_t v[3];
  double w[3];        // the corners' barycentric weights there
  double q[3];        // the frame vertex
};

// n . (sum_k c_k (x_k + d_k)) should be n . p, p the closest frame point.
struct PlaneRow {
  uint32_t v[3];
  double c[3];
  int count;
  double normal[3];
  double offset;  // normal . (frame point - current point)
};

PlaneRow plane_row(const Target& frame, const std::vector<double>& x, const uint32_t* vs,
                   const double* cs, int count, uint32_t hint, uint32_t* hit_triangle) {
  double p[3] = {0, 0, 0};
  for (int k = 0; k < count; ++k)
    for (int c = 0; c < 3; ++c) p[c] += cs[k] * x[3 * size_t(vs[k]) + c];
  const SurfaceQuery::Hit hit = closest_near(frame, p, hint);
  *hit_triangle = hit.triangle;
  PlaneRow r;
  r.count = count;
  for (int k = 0; k < count; ++k) r.v[k] = vs[k], r.c[k] = cs[k];
  const auto nrm = normal_at(frame, hit);
  r.offset = 0;
  for (int c = 0; c < 3; ++c) r.normal[c] = nrm[c], r.offset += nrm[c] * (hit.point[c] - p[c]);
  return r;
}

// Triangles whose centres one core takes at a time (rows_centre).
constexpr size_t kCentreChunk = 2048;

// Conjugate gradients stop once the squared residual is this share of the
// first. The fit needs no more: on the six varying captures at --tolerance
// 0.0003 and 0.00025, 1e-8 (about 30 iterations a round on tvm-basketball),
// 1e-5 (10) and 1e-4 (8) make the same key frames, bytes within 0.6% and
// mean PSNR within 0.1 dB of each other.
constexpr double kCgResidualShare = 1e-5;

// Solves A d = g from d = 0 by conjugate gradients with a Jacobi
// preconditioner; `apply(in, out)` computes out = A in.
template <class Apply>
std::vector<double> conjugate_gradients(Apply&& apply, const std::vector<double>& g, const std::vector<double>& diag,
                                        int max_iterations) {
  const size_t m = g.size();
  std::vector<double> d(m, 0.0), r = g, z(m), p(m), q(m);
  for (size_t i = 0; i < m; ++i) z[i] = r[i] / diag[i];
  p = z;
  double rz = 0, r0 = 0;
  for (size_t i = 0; i < m; ++i) rz += r[i] * z[i], r0 += r[i] * r[i];
  for (int iteration = 0; iteration < max_iterations && r0 > 0; ++iteration) {
    apply(p, q);
    double pq = 0;
    for (size_t i = 0; i < m; ++i) pq += p[i] * q[i];
    if (!(pq > 0)) break;
    const double alpha = rz / pq;
    double rr = 0;
    for (size_t i = 0; i < m; ++i) d[i] += alpha * p[i], r[i] -= alpha * q[i], rr += r[i] * r[i];
    if (rr <= kCgResidualShare * r0) break;
    for (size_t i = 0; i < m; ++i) z[i] = r[i] / diag[i];
    double rz_new = 0;
    for (size_t i = 0; i < m; ++i) rz_new += r[i] * z[i];
    const double beta = rz_new / rz;
    rz = rz_new;
    for (size_t i = 0; i < m; ++i) p[i] = z[i] + beta * p[i];
  }
  return d;
}

}  // namespace

FitKey make_fit_key(const Mesh& key) {
  const std::vector<uint32_t>& tri = key.triangles;
  FitKey k;
  k.used.assign(key.vertex_count(), 0);
  for (uint32_t v : tri) k.used[v] = 1;
  for (size_t t = 0; t + 2 < tri.size(); t += 3)
    for (int c = 0; c < 3; ++c) {
      const uint32_t a = tri[t + c], b = tri[t + (c + 1) % 3];
      if (a != b) k.edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(k.edges.begin(), k.edges.end());
  k.edges.erase(std::unique(k.edges.begin(), k.edges.end()), k.edges.end());
  k.walk_reach = kWalkReach * mean_edge_length(key.positions, tri);
  return k;
}

Result<FitResult> fit_to_frame(const Target& frame, const Mesh& key, const FitKey& fit_key, const SurfaceWalk& key_walk,
                               const std::vector<std::array<double, 3>>& turned,
                               const std::vector<uint32_t>& vertex_triangle, const std::vector<uint32_t>& key_near,
                               const std::vector<uint32_t>& frame_hint_in, const FitOptions& o,
                               std::vector<double>* positions) {
  std::vector<double>& x = *positions;
  const std::vector<uint32_t>& tri = key.triangles;
  const size_t n = x.size() / 3;
  const Mesh& fm = *frame.mesh;
  FitResult out;
  std::vector<char> frame_used(fm.vertex_count(), 0);
  for (uint32_t v : fm.triangles) frame_used[v] = 1;
  const std::vector<char>& key_used = fit_key.used;
  const std::vector<std::pair<uint32_t, uint32_t>>& edges = fit_key.edges;

  std::vector<uint32_t> frame_hint = frame_hint_in;            // per key vertex: frame triangle
  std::vector<uint32_t> key_hint(fm.vertex_count(), UINT32_MAX);  // per frame vertex: key triangle
  // Every search but a frame vertex with no key vertex landed near it starts
  // next to its answer (last round's, or the projection's): walks, not trees.
  const double key_reach = fit_key.walk_reach;
  Mesh deformed;
  deformed.triangles = tri;
  deformed.positions.resize(x.size());
  for (int round = 0; round < o.rounds; ++round) {
    for (size_t i = 0; i < x.size(); ++i) deformed.positions[i] = static_cast<float>(x[i]);
    std::unique_ptr<SurfaceQuery> key_surface;  // built on the first search a walk cannot answer
    Status tree_status;

    // Frame vertices to the key's surface: sum_k w_k (x_k + d_k) should be q.
    std::vector<PointRow> rows_b;
    auto frame_vertices = [&] {
      for (size_t v = 0; v < fm.vertex_count(); ++v) {
        if (!frame_used[v]) continue;
        const double q[3] = {fm.positions[3 * v], fm.positions[3 * v + 1], fm.positions[3 * v + 2]};
        uint32_t start = key_hint[v];
        if (start == UINT32_MAX && key_near[v] != UINT32_MAX) start = vertex_triangle[key_near[v]];
        SurfaceQuery::Hit hit;
        if (start != UINT32_MAX) hit = key_walk.closest(deformed.positions.data(), q, start);
        if (start == UINT32_MAX || !(hit.squared_distance <= key_reach * key_reach)) {
          if (!key_surface) {
            Result<std::unique_ptr<SurfaceQuery>> built = SurfaceQuery::build(deformed, false);
            if (!built.ok()) {
              tree_status = built.status();
              return;
            }
            key_surface = std::move(built).value();
          }
          hit = start != UINT32_MAX ? key_surface->closest(q, hint_on(x, tri, start)) : key_surface->closest(q);
        }
        key_hint[v] = hit.triangle;
        const uint32_t* f = &tri[3 * size_t(hit.triangle)];
        double w[3];
        barycentric(hit.point.data(), &deformed.positions[3 * size_t(f[0])], &deformed.positions[3 * size_t(f[1])],
                    &deformed.positions[3 * size_t(f[2])], w);
        double total = 0;
        for (double& wk : w) total += (wk = std::max(0.0, wk));
        if (!(total > 0)) continue;
        for (double& wk : w) wk /= total;
        rows_b.push_back({{f[0], f[1], f[2]}, {w[0], w[1], w[2]}, {q[0], q[1], q[2]}});
      }
    };
    // Key vertices and triangle centres to the frame, along its normal.
    std::vector<PlaneRow> rows_f;
    auto key_vertices = [&] {
      const double one = 1.0;
      for (uint32_t v = 0; v < n; ++v) {
        if (!key_used[v] || vertex_triangle[v] == UINT32_MAX) continue;
        rows_f.push_back(plane_row(frame, x, &v, &one, 1, frame_hint[v], &frame_hint[v]));
      }
    };
    // The centres go in chunks of triangles to whichever core is free (on a
    // capture the frame vertices take three times the key vertices: their
    // walks miss more often and the key's tree is built for them), each
    // chunk's rows kept apart and joined in chunk order.
    const size_t triangle_count = tri.size() / 3;
    std::vector<std::vector<PlaneRow>> rows_centre((triangle_count + kCentreChunk - 1) / kCentreChunk);
    std::atomic<size_t> next_chunk{0};
    auto key_centres = [&] {
      const double third[3] = {1.0 / 3, 1.0 / 3, 1.0 / 3};
      uint32_t unused;
      for (size_t chunk; (chunk = next_chunk++) < rows_centre.size();) {
        const size_t last = std::min(triangle_count, (chunk + 1) * kCentreChunk);
        for (size_t t = chunk * kCentreChunk; t < last; ++t) {
          const uint32_t* f = &tri[3 * t];
          if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;
          rows_centre[chunk].push_back(plane_row(frame, x, f, third, 3, frame_hint[f[0]], &unused));
        }
      }
    };
    // The searches share nothing but read-only trees (CGAL builds its lazy
    // parts under a lock) and each writes its own rows, joined in a fixed
    // order, so the result does not depend on the timing. The centres start
    // from the frame triangles the key vertices found this round.
    std::promise<void> key_vertices_done;
    std::shared_future<void> key_hints_ready = key_vertices_done.get_future().share();
    on_two_cores(
        [&] {
          key_vertices();
          key_vertices_done.set_value();
          key_centres();
        },
        [&] {
          frame_vertices();
          key_hints_ready.wait();
          key_centres();
        });
    if (!tree_status.ok()) return tree_status;
    for (const std::vector<PlaneRow>& chunk : rows_centre) rows_f.insert(rows_f.end(), chunk.begin(), chunk.end());
    if (rows_b.empty() || rows_f.empty()) break;

    // Normal equations, each direction weighted as the mean the metric takes,
    // solved by conjugate gradients without forming the matrix: applying it
    // is one pass over the rows, assembling it cost 50 times the solve.
    const double wb = 1.0 / double(rows_b.size()), wf = 1.0 / double(rows_f.size());
    const double ws = o.smoothness / double(std::max<size_t>(1, edges.size()));
    const double wa = o.anchor / double(n);
    std::vector<double> g(3 * n, 0.0), diag(3 * n, wa);
    for (const PointRow& r : rows_b) {
      const uint32_t* f = r.v;
      for (int c = 0; c < 3; ++c) {
        double res = r.q[c];
        for (int k = 0; k < 3; ++k) res -= r.w[k] * x[3 * size_t(f[k]) + c];
        for (int k = 0; k < 3; ++k) {
          g[3 * f[k] + c] += wb * r.w[k] * res;
          diag[3 * f[k] + c] += wb * r.w[k] * r.w[k];
        }
      }
    }
    for (const PlaneRow& r : rows_f)
      for (int k = 0; k < r.count; ++k)
        for (int c = 0; c < 3; ++c) {
          g[3 * r.v[k] + c] += wf * r.c[k] * r.normal[c] * r.offset;
          diag[3 * r.v[k] + c] += wf * r.c[k] * r.c[k] * r.normal[c] * r.normal[c];
        }
    for (const auto& [a, b] : edges)
      for (int c = 0; c < 3; ++c) diag[3 * a + c] += ws, diag[3 * b + c] += ws;
    // Applying the matrix is the solve's cost: the frame vertices' rows and
    // the membrane on one core, the key's plane rows on the other into a
    // vector of their own, added after (the sum does not depend on timing).
    std::vector<double> res_f(3 * n);
    auto apply = [&](const std::vector<double>& in, std::vector<double>& res) {
      auto frame_rows_and_membrane = [&] {
        for (size_t i = 0; i < 3 * n; ++i) res[i] = wa * in[i];
        for (const PointRow& r : rows_b) {
          const uint32_t* f = r.v;
          for (int c = 0; c < 3; ++c) {
            double sum = 0;
            for (int k = 0; k < 3; ++k) sum += r.w[k] * in[3 * size_t(f[k]) + c];
            for (int k = 0; k < 3; ++k) res[3 * f[k] + c] += wb * r.w[k] * sum;
          }
        }
        for (const auto& [a, b] : edges)
          for (int c = 0; c < 3; ++c) {
            const double diff = ws * (in[3 * a + c] - in[3 * b + c]);
            res[3 * a + c] += diff;
            res[3 * b + c] -= diff;
          }
      };
      auto key_rows = [&] {
        std::fill(res_f.begin(), res_f.end(), 0.0);
        for (const PlaneRow& r : rows_f) {
          double sum = 0;
          for (int k = 0; k < r.count; ++k)
            for (int c = 0; c < 3; ++c) sum += r.c[k] * r.normal[c] * in[3 * size_t(r.v[k]) + c];
          for (int k = 0; k < r.count; ++k)
            for (int c = 0; c < 3; ++c) res_f[3 * r.v[k] + c] += wf * r.c[k] * r.normal[c] * sum;
        }
      };
      on_two_cores(frame_rows_and_membrane, key_rows);
      for (size_t i = 0; i < 3 * n; ++i) res[i] += res_f[i];
    };
    const std::vector<double> d = conjugate_gradients(apply, g, diag, o.max_cg_iterations);
    bool finite = true;
    for (double v : d) finite = finite && std::isfinite(v);
    if (!finite) break;
    const std::vector<double> before = x;
    std::vector<char> moved(n, 0);
    for (size_t v = 0; v < n; ++v) {
      if (!key_used[v]) continue;
      for (int c = 0; c < 3; ++c) x[3 * v + c] += d[3 * v + c];
      moved[v] = 1;
    }
    if (count_bad_triangles(key, turned, x) > o.max_bad_triangles) {
      out.reverted += undo_flips(before, tri, &moved, &x);
      out.reverted += undo_new_bad_triangles(key, turned, before, &moved, &x);
    }
  }
  return out;
}

}  // namespace ultron::tracking
