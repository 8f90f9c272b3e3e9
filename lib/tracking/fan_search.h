// Closest points on a mesh that moves every iteration, without a triangle
// tree: a kd-tree over its vertices finds the few nearest to the query, and
// the answer is the closest point on the triangles around them. Registration
// moves the key and searches it again every iteration; the kd-tree over a
// 20.7k-vertex capture frame builds in 4-7 ms, CGAL's AABB tree in 32-44.
// The answer can miss a closer triangle that none of those vertices uses:
// with 3 vertices, 6 of 2061 frame vertices (tvm-basketball frame 1 against
// frame 0) got a farther point than the tree's, and the RMS distance was
// 0.4% higher. Registration's global iterations walk on from the answer (on
// a simplified key the misses were many and far); the metric keeps its
// exact tree.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "ultron/metrics.h"

namespace ultron::tracking {

// Per vertex, the triangles that use it (compressed rows; triangles with a
// repeated corner left out): the fixed half of a search, built once a key.
struct VertexFans {
  std::vector<uint32_t> first;      // vertex v's triangles: triangles[first[v] .. first[v + 1])
  std::vector<uint32_t> triangles;
};
VertexFans vertex_fans(const std::vector<uint32_t>& triangles, size_t vertex_count);

class FanSearch {
 public:
  // positions: 3 per vertex (the mesh as it is now), copied; fans and
  // triangles are kept by reference for the search's lifetime.
  FanSearch(const VertexFans& fans, const std::vector<uint32_t>& triangles, const std::vector<double>& positions,
            int nearest_vertices = 3);
  ~FanSearch();
  // Hit::triangle indexes `triangles`; squared_distance is +inf when no
  // vertex has a non-degenerate triangle.
  SurfaceQuery::Hit closest(const double query[3]) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ultron::tracking
