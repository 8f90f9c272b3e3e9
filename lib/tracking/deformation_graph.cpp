#include "deformation_graph.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace ultron::tracking {
namespace {

double dist(const float* a, const float* b) {
  const double dx = double(a[0]) - b[0], dy = double(a[1]) - b[1], dz = double(a[2]) - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

size_t graph_nodes_for(size_t frame_vertices, const TrackerOptions& options) {
  return std::clamp(frame_vertices / std::max<size_t>(1, options.vertices_per_node), options.min_nodes,
                    options.max_nodes);
}

DeformationGraph build_deformation_graph(const Mesh& key, size_t target_nodes) {
  const size_t n = key.vertex_count();
  // Vertex adjacency with edge lengths.
  std::vector<std::vector<std::pair<uint32_t, double>>> adj(n);
  for (size_t t = 0; t < key.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = key.triangles[3 * t + k], b = key.triangles[3 * t + (k + 1) % 3];
      if (a == b) continue;
      const double d = dist(&key.positions[3 * a], &key.positions[3 * b]);
      adj[a].push_back({b, d});
      adj[b].push_back({a, d});
    }
  }
  // Surface area sets the node spacing: target_nodes discs of radius spacing/2.
  double area = 0;
  for (size_t t = 0; t < key.triangle_count(); ++t) {
    const float* p = &key.positions[3 * key.triangles[3 * t]];
    const float* q = &key.positions[3 * key.triangles[3 * t + 1]];
    const float* r = &key.positions[3 * key.triangles[3 * t + 2]];
    const double u[3] = {double(q[0]) - p[0], double(q[1]) - p[1], double(q[2]) - p[2]};
    const double v[3] = {double(r[0]) - p[0], double(r[1]) - p[1], double(r[2]) - p[2]};
    const double c[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    area += 0.5 * std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  }
  DeformationGraph g;
  g.spacing = std::sqrt(area / std::max<size_t>(1, target_nodes)) * 1.1;
  const double radius = g.spacing;

  // Greedy geodesic cover: walk vertices in index order; an uncovered vertex
  // becomes a node and covers everything within `radius` along edges.
  std::vector<uint32_t> owner(n, UINT32_MAX);
  std::vector<double> best(n, std::numeric_limits<double>::infinity());
  std::vector<uint32_t> node_vertex;
  using Item = std::pair<double, uint32_t>;
  for (uint32_t seed = 0; seed < n; ++seed) {
    if (owner[seed] != UINT32_MAX || adj[seed].empty()) continue;
    const uint32_t id = static_cast<uint32_t>(node_vertex.size());
    node_vertex.push_back(seed);
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
    best[seed] = 0;
    owner[seed] = id;
    q.push({0, seed});
    while (!q.empty()) {
      auto [d, v] = q.top();
      q.pop();
      if (d > best[v] || d > radius) continue;
      for (auto [u, w] : adj[v]) {
        const double nd = d + w;
        if (nd < best[u] && nd <= radius) {
          best[u] = nd;
          owner[u] = id;
          q.push({nd, u});
        }
      }
    }
  }
  // Unreferenced vertices follow the nearest node (they never reach a face).
  for (const uint32_t v : node_vertex) {
    const float* p = &key.positions[3 * v];
    g.nodes.push_back({p[0], p[1], p[2]});
  }
  g.neighbours.assign(g.nodes.size(), {});
  for (size_t v = 0; v < n; ++v) {
    if (owner[v] == UINT32_MAX) continue;
    for (auto [u, w] : adj[v]) {
      (void)w;
      const uint32_t a = owner[v], b = owner[u];
      if (b == UINT32_MAX || a == b) continue;
      g.neighbours[a].push_back(b);
    }
  }
  for (auto& nb : g.neighbours) {
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
  }
  // Vertex weights: nearest nodes among the vertex's own region and its
  // neighbours, (1 - d / d_max)^2 with d_max the distance to the next one.
  g.vertex_nodes.resize(n);
  g.vertex_weights.resize(n);
  std::vector<std::pair<double, uint32_t>> cand;
  for (size_t v = 0; v < n; ++v) {
    cand.clear();
    const float* p = &key.positions[3 * v];
    auto consider = [&](uint32_t j) {
      const auto& c = g.nodes[j];
      const double dx = p[0] - c[0], dy = p[1] - c[1], dz = p[2] - c[2];
      cand.push_back({std::sqrt(dx * dx + dy * dy + dz * dz), j});
    };
    if (owner[v] == UINT32_MAX) {
      for (uint32_t j = 0; j < g.nodes.size(); ++j) consider(j);
    } else {
      consider(owner[v]);
      for (uint32_t j : g.neighbours[owner[v]]) consider(j);
    }
    std::sort(cand.begin(), cand.end());
    const size_t m = std::min<size_t>(kNodesPerVertex, cand.size());
    const double dmax = cand.size() > m ? cand[m].first : cand.back().first * 1.5 + 1e-12;
    double total = 0;
    std::array<double, kNodesPerVertex> w{};
    std::array<uint32_t, kNodesPerVertex> id{};
    for (size_t k = 0; k < kNodesPerVertex; ++k) {
      if (k < m) {
        const double x = 1.0 - cand[k].first / (dmax + 1e-12);
        w[k] = std::max(x * x, 1e-8);
        id[k] = cand[k].second;
        total += w[k];
      } else {
        w[k] = 0;
        id[k] = cand.empty() ? 0 : cand[0].second;
      }
    }
    for (auto& x : w) x /= total;
    g.vertex_nodes[v] = id;
    g.vertex_weights[v] = w;
  }
  return g;
}

void deform_vertices(const DeformationGraph& g, const std::vector<NodeTransform>& tr, const Mesh& key,
                     std::vector<double>* out) {
  const size_t n = key.vertex_count();
  out->assign(3 * n, 0.0);
  for (size_t v = 0; v < n; ++v) {
    const float* p = &key.positions[3 * v];
    double acc[3] = {0, 0, 0};
    for (int k = 0; k < kNodesPerVertex; ++k) {
      const double w = g.vertex_weights[v][k];
      if (w == 0) continue;
      const uint32_t j = g.vertex_nodes[v][k];
      const auto& c = g.nodes[j];
      const auto& a = tr[j].a;
      const double d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
      for (int r = 0; r < 3; ++r)
        acc[r] += w * (a[3 * r] * d[0] + a[3 * r + 1] * d[1] + a[3 * r + 2] * d[2] + c[r] + tr[j].t[r]);
    }
    for (int r = 0; r < 3; ++r) (*out)[3 * v + r] = acc[r];
  }
}

std::vector<std::array<double, 3>> turned_triangle_normals(const DeformationGraph& g,
                                                           const std::vector<NodeTransform>& tr, const Mesh& key) {
  std::vector<std::array<double, 3>> out(key.triangle_count());
  for (size_t t = 0; t < key.triangle_count(); ++t) {
    const uint32_t* f = &key.triangles[3 * t];
    const float* a = &key.positions[3 * size_t(f[0])];
    const float* b = &key.positions[3 * size_t(f[1])];
    const float* c = &key.positions[3 * size_t(f[2])];
    const double u[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
    const double v[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    double turned[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      const auto& r = tr[g.vertex_nodes[f[k]][0]].a;  // the corner's nearest node
      for (int m = 0; m < 3; ++m) turned[m] += r[3 * m] * n[0] + r[3 * m + 1] * n[1] + r[3 * m + 2] * n[2];
    }
    // Keep the key's area: the collapse test compares against it.
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const double tlen = std::sqrt(turned[0] * turned[0] + turned[1] * turned[1] + turned[2] * turned[2]);
    const double scale = tlen > 0 ? len / tlen : 0.0;
    out[t] = {turned[0] * scale, turned[1] * scale, turned[2] * scale};
  }
  return out;
}

}  // namespace ultron::tracking
