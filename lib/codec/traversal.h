// The order in which a segment's vertices are coded and who their neighbours
// are. Breadth-first over the decoded key frame's edges, so that every vertex
// but the first of each component follows some of its neighbours: those
// ("causal" neighbours) are known when it is predicted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ultron::codec {

struct Traversal {
  std::vector<uint32_t> order;         // order[i] = point coded i-th
  // Neighbours as positions in `order` (CSR), all of them and the causal
  // subset (smaller position), each sorted.
  std::vector<uint32_t> all_begin, all;
  std::vector<uint32_t> causal_begin, causal;
  // Parallelograms of each vertex i (CSR over triples a, b, o of
  // positions): i closes a triangle (a, b, i) across a manifold edge whose
  // other triangle (a, b, o) is already known (a, b, o all before i).
  std::vector<uint32_t> para_begin, para;
  size_t size() const { return order.size(); }
};

Traversal make_traversal(size_t point_count, const std::vector<uint32_t>& triangles);

}  // namespace ultron::codec
