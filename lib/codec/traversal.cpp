#include "traversal.h"

#include <algorithm>

namespace ultron::codec {

namespace {

// Only edges with exactly two triangles give a parallelogram: on a manifold
// surface that is every inner edge, and a fan of many triangles on one edge
// (bad input) costs nothing more than its triangles.
void add_parallelograms(const std::vector<uint32_t>& triangles, const std::vector<uint32_t>& rank, Traversal* tr) {
  struct EdgeSide {
    uint64_t edge;  // (smaller position << 32) | larger
    uint32_t third;
  };
  auto edge_of = [](uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a; };
  std::vector<EdgeSide> sides;
  sides.reserve(triangles.size());
  for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
    const uint32_t x = rank[triangles[t]], y = rank[triangles[t + 1]], z = rank[triangles[t + 2]];
    if (x == y || y == z || x == z) continue;
    sides.push_back({edge_of(x, y), z});
    sides.push_back({edge_of(y, z), x});
    sides.push_back({edge_of(z, x), y});
  }
  // Sorted by (edge, third): bucketed by the edge's smaller end first (a
  // counting sort, linear), then each bucket's few sides sorted alone. One
  // sort of all 6 sides per vertex took most of a key frame's decoding.
  const size_t n = rank.size();
  {
    std::vector<uint32_t> bucket(n + 1, 0);
    for (const EdgeSide& e : sides) ++bucket[(e.edge >> 32) + 1];
    for (size_t i = 0; i < n; ++i) bucket[i + 1] += bucket[i];
    std::vector<EdgeSide> sorted(sides.size());
    std::vector<uint32_t> next(bucket.begin(), bucket.end() - 1);
    for (const EdgeSide& e : sides) sorted[next[e.edge >> 32]++] = e;
    for (size_t i = 0; i < n; ++i)
      std::sort(sorted.begin() + bucket[i], sorted.begin() + bucket[i + 1], [](const EdgeSide& l, const EdgeSide& r) {
        return l.edge != r.edge ? l.edge < r.edge : l.third < r.third;
      });
    sides.swap(sorted);
  }
  std::vector<uint32_t> count(n + 1, 0);
  // The two triangles of a manifold edge {a, b} with thirds o < v: v closes
  // the parallelogram (its triangle is the one coded last).
  auto each = [&](auto&& emit) {
    for (size_t s = 0; s < sides.size();) {
      size_t e = s + 1;
      while (e < sides.size() && sides[e].edge == sides[s].edge) ++e;
      if (e - s == 2 && sides[s].third != sides[s + 1].third) {
        const uint32_t a = static_cast<uint32_t>(sides[s].edge >> 32), b = static_cast<uint32_t>(sides[s].edge);
        const uint32_t o = sides[s].third, v = sides[s + 1].third;
        if (v > b) emit(v, a, b, o);
      }
      s = e;
    }
  };
  each([&](uint32_t v, uint32_t, uint32_t, uint32_t) { ++count[v + 1]; });
  tr->para_begin.assign(n + 1, 0);
  for (size_t i = 0; i < n; ++i) tr->para_begin[i + 1] = tr->para_begin[i] + count[i + 1];
  tr->para.assign(3 * size_t(tr->para_begin[n]), 0);
  std::vector<uint32_t> fill(tr->para_begin.begin(), tr->para_begin.end() - 1);
  each([&](uint32_t v, uint32_t a, uint32_t b, uint32_t o) {
    uint32_t* q = &tr->para[3 * size_t(fill[v]++)];
    q[0] = a, q[1] = b, q[2] = o;
  });
}

}  // namespace

Traversal make_traversal(size_t n, const std::vector<uint32_t>& triangles) {
  // Point adjacency (CSR, sorted, unique).
  std::vector<uint32_t> degree(n + 1, 0);
  for (size_t t = 0; t + 2 < triangles.size(); t += 3)
    for (int k = 0; k < 3; ++k) degree[triangles[t + k]] += 2;
  std::vector<uint32_t> begin(n + 1, 0);
  for (size_t i = 0; i < n; ++i) begin[i + 1] = begin[i] + degree[i];
  std::vector<uint32_t> adj(begin[n]);
  std::vector<uint32_t> fill(begin.begin(), begin.end() - 1);
  for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = triangles[t + k], b = triangles[t + (k + 1) % 3];
      adj[fill[a]++] = b;
      adj[fill[b]++] = a;
    }
  }
  std::vector<uint32_t> ubegin(n + 1, 0), uadj;
  uadj.reserve(adj.size() / 2);
  for (size_t i = 0; i < n; ++i) {
    auto first = adj.begin() + begin[i], last = adj.begin() + begin[i + 1];
    std::sort(first, last);
    last = std::unique(first, last);
    for (auto it = first; it != last; ++it)
      if (*it != i) uadj.push_back(*it);
    ubegin[i + 1] = static_cast<uint32_t>(uadj.size());
  }

  Traversal tr;
  std::vector<uint32_t> rank(n, UINT32_MAX);
  tr.order.reserve(n);
  for (size_t seed = 0; seed < n; ++seed) {
    if (rank[seed] != UINT32_MAX) continue;
    size_t head = tr.order.size();
    rank[seed] = static_cast<uint32_t>(tr.order.size());
    tr.order.push_back(static_cast<uint32_t>(seed));
    while (head < tr.order.size()) {
      const uint32_t v = tr.order[head++];
      for (uint32_t e = ubegin[v]; e < ubegin[v + 1]; ++e) {
        const uint32_t u = uadj[e];
        if (rank[u] != UINT32_MAX) continue;
        rank[u] = static_cast<uint32_t>(tr.order.size());
        tr.order.push_back(u);
      }
    }
  }

  tr.all_begin.assign(n + 1, 0);
  tr.causal_begin.assign(n + 1, 0);
  tr.all.reserve(uadj.size());
  tr.causal.reserve(uadj.size() / 2);
  std::vector<uint32_t> ranks;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t v = tr.order[i];
    ranks.clear();
    for (uint32_t e = ubegin[v]; e < ubegin[v + 1]; ++e) ranks.push_back(rank[uadj[e]]);
    std::sort(ranks.begin(), ranks.end());
    for (uint32_t r : ranks) {
      tr.all.push_back(r);
      if (r < i) tr.causal.push_back(r);
    }
    tr.all_begin[i + 1] = static_cast<uint32_t>(tr.all.size());
    tr.causal_begin[i + 1] = static_cast<uint32_t>(tr.causal.size());
  }
  add_parallelograms(triangles, rank, &tr);
  return tr;
}

}  // namespace ultron::codec
