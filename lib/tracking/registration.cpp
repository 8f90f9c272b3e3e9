#include "registration.h"

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <memory>

#include "block_cholesky.h"
#include "fan_search.h"
#include "surface_walk.h"
#include "surface_transfer.h"
#include "two_cores.h"

namespace ultron::tracking {
namespace {

constexpr int kParams = 6;  // rotation update (3), then translation (3)
// Every this many iterations (from the first) the samples of both sides
// search the whole other surface; in between each walks on from its last
// answer (surface_walk.h). The global searches find another part that came
// closer, the walks cost a fraction: on the six varying captures at
// --tolerance 0.0003, every 3 iterations keeps every key frame and changes
// bytes by -0.2 to +0.3% against every iteration; every 6 with the key side
// walking too made one more key frame on tvm-thomas.
constexpr int kGlobalSearchEvery = 3;
// Key samples per chunk of searches handed to a free core.
constexpr size_t kKeySearchChunk = 128;
using Block = BlockCholesky::Block;
static_assert(BlockCholesky::kSize == kParams);

double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The data term never takes two neighbouring vertices in a row: on
// tvm-collision (3k vertices) every vertex instead of every other made the
// same key frames at --tolerance 0.0003 and 0.00025 for 0.7-0.8% fewer bytes
// and a quarter more encoding time.
constexpr size_t kMinSampleStride = 2;

// Every stride-th vertex that a triangle uses, the stride chosen so that at
// most `max` are taken: an even spread over the surface (the data term's
// samples, on the key and on the frame alike).
std::vector<uint32_t> strided_used_vertices(const Mesh& m, size_t max) {
  std::vector<char> used(m.vertex_count(), 0);
  for (uint32_t v : m.triangles) used[v] = 1;
  size_t count = 0;
  for (char u : used) count += u;
  const size_t stride = std::max(kMinSampleStride, (count + max - 1) / std::max<size_t>(1, max));
  std::vector<uint32_t> out;
  size_t k = 0;
  for (uint32_t v = 0; v < m.vertex_count(); ++v)
    if (used[v] && k++ % stride == 0) out.push_back(v);
  return out;
}

}  // namespace

namespace {

// Everything of a Target but its surface query.
Target target_without_surface(const Mesh& mesh) {
  Target t;
  t.mesh = &mesh;
  auto fans = std::make_shared<VertexFans>(vertex_fans(mesh.triangles, mesh.vertex_count()));
  t.near_vertices = std::make_shared<const FanSearch>(
      *fans, mesh.triangles, std::vector<double>(mesh.positions.begin(), mesh.positions.end()));
  t.fans = std::move(fans);
  t.walk = std::make_shared<const SurfaceWalk>(mesh.triangles, mesh.vertex_count());
  t.diagonal = compute_bounds(mesh).diagonal();
  t.mean_edge_length = tracking::mean_edge_length(mesh.positions, mesh.triangles);
  t.triangle_normals.resize(mesh.triangle_count());
  for (size_t i = 0; i < mesh.triangle_count(); ++i) {
    const float* a = &mesh.positions[3 * mesh.triangles[3 * i]];
    const float* b = &mesh.positions[3 * mesh.triangles[3 * i + 1]];
    const float* c = &mesh.positions[3 * mesh.triangles[3 * i + 2]];
    const double u[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
    const double v[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
    double x[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double l = std::sqrt(dot3(x, x));
    if (l > 0) x[0] /= l, x[1] /= l, x[2] /= l;
    t.triangle_normals[i] = {x[0], x[1], x[2]};
  }
  t.vertex_normals = vertex_normals(mesh.positions, mesh.triangles);
  return t;
}

}  // namespace

Target make_target(const Mesh& mesh, const SurfaceQuery& surface) {
  Target t = target_without_surface(mesh);
  t.surface = &surface;
  return t;
}

Result<Target> build_target(const Mesh& mesh, std::unique_ptr<SurfaceQuery>* surface) {
  Target t;
  Result<std::unique_ptr<SurfaceQuery>> built = invalid_argument("no surface query");
  on_two_cores([&] { built = SurfaceQuery::build(mesh, false); }, [&] { t = target_without_surface(mesh); });
  if (!built.ok()) return built.status();
  *surface = std::move(built).value();
  t.surface = surface->get();
  return t;
}

SurfaceQuery::Hit closest_anywhere(const Target& target, const double p[3]) {
  if (!target.near_vertices) return target.surface->closest(p);
  const SurfaceQuery::Hit start = target.near_vertices->closest(p);
  return start.triangle != UINT32_MAX ? target.surface->closest(p, start) : target.surface->closest(p);
}

SurfaceQuery::Hit closest_near(const Target& target, const double p[3], uint32_t start, const SurfaceQuery::Hit* hint) {
  if (start == UINT32_MAX) return closest_anywhere(target, p);
  const double reach = kWalkReach * target.mean_edge_length;
  const SurfaceQuery::Hit walked = target.walk->closest(target.mesh->positions.data(), p, start);
  if (walked.squared_distance <= reach * reach) return walked;
  return target.surface->closest(p, hint ? *hint : hint_on(target.mesh->positions, target.mesh->triangles, start));
}

std::array<double, 3> normal_at(const Target& target, const SurfaceQuery::Hit& hit) {
  const Mesh& m = *target.mesh;
  const uint32_t* f = &m.triangles[3 * size_t(hit.triangle)];
  double w[3];
  barycentric(hit.point.data(), &m.positions[3 * size_t(f[0])], &m.positions[3 * size_t(f[1])],
              &m.positions[3 * size_t(f[2])], w);
  double n[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k)
    for (int c = 0; c < 3; ++c) n[c] += std::max(0.0, w[k]) * target.vertex_normals[f[k]][c];
  const double l = std::sqrt(dot3(n, n));
  if (!(l > 0)) return target.triangle_normals[hit.triangle];
  return {n[0] / l, n[1] / l, n[2] / l};
}

struct Registrar::Impl {
  const Mesh& key;
  const DeformationGraph& graph;
  RegistrationOptions options;
  std::vector<uint32_t> samples;
  // Block structure of the normal matrix: node pairs (j <= k) that share a
  // vertex or a graph edge, and for each sample the block of each of its
  // node pairs.
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> block_of;
  std::vector<std::pair<uint32_t, uint32_t>> block_nodes;
  // Per key vertex (any vertex can carry a frame-to-key pair).
  std::vector<std::array<uint32_t, kNodesPerVertex * kNodesPerVertex>> vertex_blocks;
  std::vector<std::pair<uint32_t, uint32_t>> edges;  // j < k
  std::vector<std::array<uint32_t, 3>> edge_blocks;  // per edge: the blocks (j, j), (k, k), (j, k)
  SurfaceWalk walk;  // for the frame's searches on the deformed key
  // The normal matrix's pattern is the graph's, the same in every
  // iteration of every frame of the segment: analysed on the first solve.
  BlockCholesky cholesky;
  bool analysed = false;

  Impl(const Mesh& k, const DeformationGraph& g, RegistrationOptions o)
      : key(k), graph(g), options(o), walk(key.triangles, key.vertex_count()) {
    const size_t n = key.vertex_count();
    std::vector<char> referenced(n, 0);
    for (uint32_t v : key.triangles) referenced[v] = 1;
    samples = strided_used_vertices(key, options.max_samples);
    auto block = [&](uint32_t a, uint32_t b) {
      if (a > b) std::swap(a, b);
      auto it = block_of.find({a, b});
      if (it != block_of.end()) return it->second;
      const uint32_t id = static_cast<uint32_t>(block_nodes.size());
      block_of[{a, b}] = id;
      block_nodes.push_back({a, b});
      return id;
    };
    for (uint32_t j = 0; j < graph.size(); ++j) block(j, j);
    for (uint32_t j = 0; j < graph.size(); ++j)
      for (uint32_t k2 : graph.neighbours[j]) {
        block(j, k2);
        if (j < k2) edges.push_back({j, k2});
      }
    for (const auto& [j, k2] : edges) edge_blocks.push_back({block(j, j), block(k2, k2), block(j, k2)});
    vertex_blocks.resize(n);
    for (uint32_t v = 0; v < n; ++v) {
      if (!referenced[v]) continue;
      const auto& nodes = graph.vertex_nodes[v];
      for (int a = 0; a < kNodesPerVertex; ++a)
        for (int b = 0; b < kNodesPerVertex; ++b) vertex_blocks[v][a * kNodesPerVertex + b] = block(nodes[a], nodes[b]);
    }
  }
};

Registrar::Registrar(const Mesh& key, const DeformationGraph& graph, RegistrationOptions options)
    : impl_(std::make_unique<Impl>(key, graph, options)) {}
Registrar::~Registrar() = default;
const std::vector<uint32_t>& Registrar::samples() const { return impl_->samples; }
const SurfaceWalk& Registrar::key_walk() const { return impl_->walk; }
const std::vector<std::pair<uint32_t, uint32_t>>& Registrar::normal_blocks() const { return impl_->block_nodes; }

namespace {

// R <- exp([w]x) R (Rodrigues), keeping R a rotation.
void rotate_by(const double w[3], std::array<double, 9>& r) {
  const double theta = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  double e[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  if (theta > 1e-12) {
    const double k[3] = {w[0] / theta, w[1] / theta, w[2] / theta};
    const double c = std::cos(theta), s = std::sin(theta), v = 1 - c;
    e[0] = c + k[0] * k[0] * v;
    e[1] = k[0] * k[1] * v - k[2] * s;
    e[2] = k[0] * k[2] * v + k[1] * s;
    e[3] = k[1] * k[0] * v + k[2] * s;
    e[4] = c + k[1] * k[1] * v;
    e[5] = k[1] * k[2] * v - k[0] * s;
    e[6] = k[2] * k[0] * v - k[1] * s;
    e[7] = k[2] * k[1] * v + k[0] * s;
    e[8] = c + k[2] * k[2] * v;
  }
  std::array<double, 9> out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[3 * i + j] = e[3 * i] * r[j] + e[3 * i + 1] * r[3 + j] + e[3 * i + 2] * r[6 + j];
  r = out;
}

void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

}  // namespace

RegistrationResult Registrar::solve(const Target& target, std::vector<NodeTransform>& tr,
                                    const std::vector<double>* prior) {
  Impl& s = *impl_;
  const DeformationGraph& g = s.graph;
  const RegistrationOptions& o = s.options;
  const size_t nodes = g.size();
  const size_t unknowns = kParams * nodes;
  RegistrationResult result;
  result.samples = s.samples;
  result.hits.resize(s.samples.size());
  std::vector<char> have_hit(s.samples.size(), 0);
  // The frame side's rows go into blocks of their own, added to the key
  // side's once both are done (each side on a core).
  std::vector<Block> blocks(s.block_nodes.size()), frame_blocks(o.frame_pairs > 0 ? blocks.size() : 0);
  Eigen::VectorXd rhs(unknowns), frame_rhs(o.frame_pairs > 0 ? unknowns : 0);
  std::vector<double> deformed;
  // Work in units of the node spacing so the weights mean the same at any scale.
  const double unit = g.spacing > 0 ? g.spacing : 1.0;
  const double inv_unit2 = 1.0 / (unit * unit);

  // The frame's side of the data term: as many evenly strided vertices as the
  // key has samples (the target's vertex normals for the rejection test).
  std::vector<uint32_t> frame_samples;
  std::vector<SurfaceQuery::Hit> frame_hits;
  if (o.frame_pairs > 0) frame_samples = strided_used_vertices(*target.mesh, o.max_samples);

  for (int it = 0; it < o.iterations; ++it) {
    const double f = o.iterations > 1 ? double(it) / (o.iterations - 1) : 1.0;
    auto blend = [f](double a, double b) { return a * std::pow(b / a, f); };
    const double w_smooth = blend(o.smooth_start, o.smooth_end);
    const double w_prior = prior ? blend(o.prior_start, o.prior_end) : 0.0;
    // Pairs farther than this are not the same surface point.
    const double reject = unit * (o.reject_start + (o.reject_end - o.reject_start) * f);

    deform_vertices(g, tr, s.key, &deformed);
    const auto normals = vertex_normals(deformed, s.key.triangles);
    for (auto& b : blocks) b.setZero();
    for (auto& b : frame_blocks) b.setZero();
    rhs.setZero();
    frame_rhs.setZero();
    double data_sq = 0;
    size_t pairs = 0;
    const double data_weight = inv_unit2 / std::max<size_t>(1, s.samples.size());

    // Rows r + n.(v' - v) on one key vertex v. For node k of the vertex, with
    // q = R_k (p - g_k), a row has derivatives w_k (q x n) for the rotation
    // update and w_k n for the translation.
    struct Row {
      double n[3];
      double r;
      double w;
    };
    auto add_rows = [&](uint32_t v, const Row* rows, int nrows, std::vector<Block>& to_blocks, Eigen::VectorXd& to_rhs) {
      const float* p = &s.key.positions[3 * v];
      double q[kNodesPerVertex][3], w[kNodesPerVertex];
      for (int k = 0; k < kNodesPerVertex; ++k) {
        const uint32_t j = g.vertex_nodes[v][k];
        const auto& gn = g.nodes[j];
        const auto& r = tr[j].a;
        const double dp[3] = {p[0] - gn[0], p[1] - gn[1], p[2] - gn[2]};
        for (int m = 0; m < 3; ++m) q[k][m] = r[3 * m] * dp[0] + r[3 * m + 1] * dp[1] + r[3 * m + 2] * dp[2];
        w[k] = g.vertex_weights[v][k];
      }
      // A row's derivatives for node k are A_k n, A_k = w_k [[q_k]x; I]
      // (6x3), so all the vertex's rows add A_a N A_b^T to a node pair's
      // block and A_a m to the gradient, with N = sum w n n^T and
      // m = sum w r n: one 3x3 sum instead of a 6x6 product per row. With
      // P_k = [q_k]x N (N is symmetric) the block is
      // w_a w_b [[P_a [q_b]x^T, P_a], [P_b^T, N]]: cross products, not
      // 6x3 matrix products.
      Eigen::Matrix3d nn = Eigen::Matrix3d::Zero();
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      for (int ri = 0; ri < nrows; ++ri) {
        const Eigen::Vector3d n(rows[ri].n[0], rows[ri].n[1], rows[ri].n[2]);
        nn.noalias() += rows[ri].w * (n * n.transpose());
        m += (rows[ri].w * rows[ri].r) * n;
      }
      double pn[kNodesPerVertex][3][3];  // P_k by row and column
      for (int k = 0; k < kNodesPerVertex; ++k)
        for (int c = 0; c < 3; ++c) {
          const double column[3] = {nn(0, c), nn(1, c), nn(2, c)};
          double x[3];
          cross(q[k], column, x);
          for (int r = 0; r < 3; ++r) pn[k][r][c] = x[r];
        }
      const double mv[3] = {m[0], m[1], m[2]};
      for (int a = 0; a < kNodesPerVertex; ++a) {
        const uint32_t ja = g.vertex_nodes[v][a];
        double qm[3];
        cross(q[a], mv, qm);
        for (int c = 0; c < 3; ++c) {
          to_rhs[kParams * ja + c] -= w[a] * qm[c];
          to_rhs[kParams * ja + 3 + c] -= w[a] * mv[c];
        }
        for (int b = 0; b < kNodesPerVertex; ++b) {
          // A vertex's nodes are distinct; unused slots (weight 0) repeat one.
          const uint32_t jb = g.vertex_nodes[v][b];
          if (w[a] == 0 || w[b] == 0 || ja > jb || (ja == jb && a != b)) continue;
          Block& block = to_blocks[s.vertex_blocks[v][a * kNodesPerVertex + b]];
          const double wab = w[a] * w[b];
          for (int r = 0; r < 3; ++r) {
            double x[3];
            cross(q[b], pn[a][r], x);  // row r of P_a [q_b]x^T
            for (int c = 0; c < 3; ++c) {
              block(r, c) += wab * x[c];
              block(r, 3 + c) += wab * pn[a][r][c];
              block(3 + r, c) += wab * pn[b][c][r];
              block(3 + r, 3 + c) += wab * nn(r, c);
            }
          }
        }
      }
    };
    // A point-to-plane row along n and the point-to-point share, for the
    // vertex moving by what it is off the point `to` (through `from`).
    auto pair_rows = [&](const double* from, const double* to, const double* n, double weight, Row* rows) {
      rows[0] = {{n[0], n[1], n[2]}, (from[0] - to[0]) * n[0] + (from[1] - to[1]) * n[1] + (from[2] - to[2]) * n[2], weight};
      for (int m = 0; m < 3; ++m) {
        rows[1 + m] = Row{{0, 0, 0}, from[m] - to[m], weight * o.point_to_point};
        rows[1 + m].n[m] = 1;
      }
      return 4;
    };

    // The closest-point searches of the two directions are independent: one
    // direction per core, then the rows in a fixed order. The key side's
    // searches (each from its own last answer) go in chunks to whichever
    // core is free: on tvm-basketball they took 4.6 ms an iteration against
    // the frame side's 1.9.
    const bool global = it % kGlobalSearchEvery == 0;
    std::atomic<size_t> next_key_chunk{0};
    auto key_searches = [&] {
      for (size_t chunk; (chunk = next_key_chunk++) * kKeySearchChunk < s.samples.size();) {
        const size_t last = std::min(s.samples.size(), (chunk + 1) * kKeySearchChunk);
        for (size_t si = chunk * kKeySearchChunk; si < last; ++si) {
          const double* x = &deformed[3 * s.samples[si]];
          if (have_hit[si] && !global) {
            const SurfaceQuery::Hit walked =
                target.walk->closest(target.mesh->positions.data(), x, result.hits[si].triangle);
            if (walked.squared_distance < HUGE_VAL) {
              result.hits[si] = walked;
              continue;
            }
          }
          result.hits[si] = have_hit[si] ? target.surface->closest(x, result.hits[si]) : closest_anywhere(target, x);
          have_hit[si] = 1;
        }
      }
    };
    bool frame_searched = false;
    const bool frame_side = o.frame_pairs > 0 && !frame_samples.empty();
    frame_hits.resize(frame_samples.size());
    auto frame_point = [&](size_t fi) {
      const float* fp = &target.mesh->positions[3 * size_t(frame_samples[fi])];
      return std::array<double, 3>{fp[0], fp[1], fp[2]};
    };
    // The key moves every iteration: its global search is a kd-tree over
    // its vertices, rebuilt for a fraction of a triangle tree's cost
    // (fan_search.h), also when a walk has no usable start.
    auto key_tree = [&] { return std::make_unique<FanSearch>(s.walk.fans(), s.key.triangles, deformed); };
    if (global) {
      // The kd-tree is built beside the key samples' searches (each about
      // half of the frame side's work), then both cores search it.
      std::unique_ptr<FanSearch> key_surface;
      on_two_cores(key_searches, [&] {
        if (frame_side) key_surface = key_tree();
        key_searches();
      });
      if (frame_side) {
        split_on_two_cores(frame_samples.size(), [&](size_t first, size_t last) {
          for (size_t fi = first; fi < last; ++fi) {
            // The fans of the nearest key vertices miss the closest
            // triangle where triangles are large against the gap to
            // another part: tvm-collision's two balls with a simplified key
            // (--key-error 0.0001) registered to 0.0024 of the diagonal
            // instead of 0.00005. A walk from the fans' answer goes on
            // downhill to it.
            const std::array<double, 3> f = frame_point(fi);
            frame_hits[fi] = key_surface->closest(f.data());
            if (frame_hits[fi].triangle == UINT32_MAX) continue;
            const SurfaceQuery::Hit walked = s.walk.closest(deformed.data(), f.data(), frame_hits[fi].triangle);
            if (walked.squared_distance < frame_hits[fi].squared_distance) frame_hits[fi] = walked;
          }
        });
        frame_searched = true;
      }
    } else {
      on_two_cores(key_searches, [&] {
        if (!frame_side) return key_searches();
        std::unique_ptr<FanSearch> key_surface;
        for (size_t fi = 0; fi < frame_samples.size(); ++fi) {
          const std::array<double, 3> f = frame_point(fi);
          if (!key_surface) {
            const SurfaceQuery::Hit walked = s.walk.closest(deformed.data(), f.data(), frame_hits[fi].triangle);
            if (walked.squared_distance < HUGE_VAL) {
              frame_hits[fi] = walked;
              continue;
            }
            key_surface = key_tree();
          }
          frame_hits[fi] = key_surface->closest(f.data());
        }
        frame_searched = true;
        key_searches();
      });
    }

    // Key to frame: each sample vertex towards its closest point on the frame.
    auto key_rows = [&] {
      for (size_t si = 0; si < s.samples.size(); ++si) {
        const uint32_t v = s.samples[si];
        const double* x = &deformed[3 * v];
        const SurfaceQuery::Hit& hit = result.hits[si];
        const double d = std::sqrt(hit.squared_distance);
        const auto tn = normal_at(target, hit);
        const bool accept = d <= reject && dot3(normals[v].data(), tn.data()) >= o.reject_normal_cos;
        Row rows[7];
        int nrows = 0;
        if (accept) {
          nrows += pair_rows(x, hit.point.data(), tn.data(), data_weight, rows);
          data_sq += d * d;
          ++pairs;
        }
        if (w_prior > 0) {
          for (int m = 0; m < 3; ++m) {
            Row rr{{0, 0, 0}, x[m] - (*prior)[3 * v + m], data_weight * w_prior};
            rr.n[m] = 1;
            rows[nrows++] = rr;
          }
        }
        add_rows(v, rows, nrows, blocks, rhs);
      }
    };

    // Frame to key: each frame sample pulls the deformed key's closest point
    // towards itself (through the nearest corner of its triangle). Closest
    // points from the key alone lose a fast limb whose key copy lies nearer
    // another part of the frame; the frame's own points of that limb still
    // find the key's copy.
    auto frame_rows = [&] {
      const double rev_weight = o.frame_pairs * inv_unit2 / double(frame_samples.size());
      for (size_t fi = 0; fi < frame_samples.size(); ++fi) {
        const uint32_t fv = frame_samples[fi];
        const float* fp = &target.mesh->positions[3 * size_t(fv)];
        const double f[3] = {fp[0], fp[1], fp[2]};
        const SurfaceQuery::Hit& hit = frame_hits[fi];
        const double d = std::sqrt(hit.squared_distance);
        if (!(d <= reject) || hit.triangle == UINT32_MAX) continue;
        const uint32_t* corners = &s.key.triangles[3 * size_t(hit.triangle)];
        uint32_t nearest = corners[0];
        double best = 1e300;
        for (int k = 0; k < 3; ++k) {
          const double* x = &deformed[3 * corners[k]];
          const double dd = (x[0] - hit.point[0]) * (x[0] - hit.point[0]) + (x[1] - hit.point[1]) * (x[1] - hit.point[1]) +
                            (x[2] - hit.point[2]) * (x[2] - hit.point[2]);
          if (dd < best) best = dd, nearest = corners[k];
        }
        // The plane is the nearest corner's (the vertex the row moves), not
        // the hit triangle's: where the closest point is on an edge or a
        // corner, which of the triangles there the search names is chance.
        const double* kn = normals[nearest].data();
        if (dot3(kn, target.vertex_normals[fv].data()) < o.reject_normal_cos) continue;
        Row rows[4];
        add_rows(nearest, rows, pair_rows(hit.point.data(), f, kn, rev_weight, rows), frame_blocks, frame_rhs);
      }
    };
    // The two sides' rows are independent too: each side adds into its own
    // blocks, the frame's added to the key's after, in that order.
    if (frame_searched) {
      on_two_cores(key_rows, frame_rows);
      for (size_t b = 0; b < blocks.size(); ++b) blocks[b] += frame_blocks[b];
      rhs += frame_rhs;
    } else {
      key_rows();
    }
    result.data_rms = pairs ? std::sqrt(data_sq / pairs) : 0;
    result.pairs = pairs;

    // Smoothness: R_j (g_k - g_j) + g_j + t_j - (g_k + t_k) over both
    // directions of every edge; derivatives (q x e_m) for node j's rotation,
    // e_m for t_j and -e_m for t_k.
    const double smooth_weight = w_smooth * inv_unit2 / std::max<size_t>(1, s.edges.size());
    for (size_t ei = 0; ei < s.edges.size(); ++ei) {
      const auto [j0, k0] = s.edges[ei];
      const auto& eb = s.edge_blocks[ei];
      for (int dir = 0; dir < 2; ++dir) {
        const uint32_t j = dir ? k0 : j0, k = dir ? j0 : k0;
        const auto& gj = g.nodes[j];
        const auto& gk = g.nodes[k];
        const double e[3] = {gk[0] - gj[0], gk[1] - gj[1], gk[2] - gj[2]};
        const auto& r = tr[j].a;
        double q[3];
        for (int m = 0; m < 3; ++m) q[m] = r[3 * m] * e[0] + r[3 * m + 1] * e[1] + r[3 * m + 2] * e[2];
        const uint32_t bjj = eb[dir], bkk = eb[1 - dir], bjk = eb[2];
        for (int m = 0; m < 3; ++m) {
          const double res = q[m] + gj[m] + tr[j].t[m] - gk[m] - tr[k].t[m];
          const double unit_m[3] = {m == 0 ? 1.0 : 0.0, m == 1 ? 1.0 : 0.0, m == 2 ? 1.0 : 0.0};
          double jj[kParams];
          cross(q, unit_m, jj);
          for (int c = 0; c < 3; ++c) jj[3 + c] = unit_m[c];
          // Node k only through t_k[m], with -1.
          for (int c = 0; c < kParams; ++c) {
            rhs[kParams * j + c] -= smooth_weight * jj[c] * res;
            for (int c2 = 0; c2 < kParams; ++c2) blocks[bjj](c, c2) += smooth_weight * jj[c] * jj[c2];
          }
          rhs[kParams * k + 3 + m] += smooth_weight * res;
          blocks[bkk](3 + m, 3 + m) += smooth_weight;
          for (int c = 0; c < kParams; ++c) {
            if (j < k) blocks[bjk](c, 3 + m) -= smooth_weight * jj[c];
            else blocks[bjk](3 + m, c) -= smooth_weight * jj[c];
          }
        }
      }
    }

    // Assemble and solve; Levenberg damping keeps unconstrained nodes put.
    // Rotations and translations each get their own share of their own
    // curvature: the rotations' grows with the square of the model's size,
    // the translations' does not, and one damping from their sum made the
    // result depend on the units (QA: a capture in millimetres twice the
    // key frames of the same in metres).
    double trace_rotation = 0, trace_translation = 0;
    for (size_t b = 0; b < blocks.size(); ++b)
      if (s.block_nodes[b].first == s.block_nodes[b].second) {
        trace_rotation += blocks[b].topLeftCorner<3, 3>().trace();
        trace_translation += blocks[b].bottomRightCorner<3, 3>().trace();
      }
    const auto damping_of = [&](double trace) {
      return trace > 0 ? 1e-4 * trace / double(std::max<size_t>(1, unknowns)) : 1e-12;
    };
    const double damping_rotation = damping_of(trace_rotation), damping_translation = damping_of(trace_translation);
    for (size_t b = 0; b < blocks.size(); ++b)
      if (s.block_nodes[b].first == s.block_nodes[b].second) {
        blocks[b].diagonal().head<3>().array() += damping_rotation;
        blocks[b].diagonal().tail<3>().array() += damping_translation;
      }
    if (!s.analysed) {
      if (!s.cholesky.analyze(nodes, s.block_nodes).ok()) break;
      s.analysed = true;
    }
    Eigen::VectorXd step;
    if (!s.cholesky.factorize(blocks).ok() || !s.cholesky.solve(rhs, &step).ok() || !step.allFinite()) break;
    for (uint32_t j = 0; j < nodes; ++j) {
      const double w[3] = {step[kParams * j], step[kParams * j + 1], step[kParams * j + 2]};
      rotate_by(w, tr[j].a);
      for (int m = 0; m < 3; ++m) tr[j].t[m] += step[kParams * j + 3 + m];
    }
    result.iterations = it + 1;
  }
  deform_vertices(g, tr, s.key, &result.positions);
  return result;
}

}  // namespace ultron::tracking
