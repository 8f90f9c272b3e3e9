#include "traversal.h"

#include <algorithm>

namespace ultron::codec {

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
  return tr;
}

}  // namespace ultron::codec
