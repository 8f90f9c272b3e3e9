#include "fan_search.h"

#include <CGAL/Kd_tree.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <boost/property_map/property_map.hpp>
#include <limits>

namespace ultron::tracking {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;

// Vertex index -> its point, for the kd-tree to hold indices.
struct PointOfVertex {
  using key_type = uint32_t;
  using value_type = Point;
  using reference = const Point&;
  using category = boost::lvalue_property_map_tag;
  const std::vector<Point>* points = nullptr;
  friend reference get(const PointOfVertex& m, key_type v) { return (*m.points)[v]; }
};

using Traits = CGAL::Search_traits_adapter<uint32_t, PointOfVertex, CGAL::Search_traits_3<Kernel>>;
using Distance = CGAL::Distance_adapter<uint32_t, PointOfVertex, CGAL::Euclidean_distance<CGAL::Search_traits_3<Kernel>>>;
using Search = CGAL::Orthogonal_k_neighbor_search<Traits, Distance>;
using Tree = Search::Tree;

}  // namespace

VertexFans vertex_fans(const std::vector<uint32_t>& triangles, size_t vertex_count) {
  VertexFans fans;
  fans.first.assign(vertex_count + 1, 0);
  auto usable = [&](size_t t) {
    const uint32_t* f = &triangles[3 * t];
    return f[0] != f[1] && f[1] != f[2] && f[0] != f[2] && f[0] < vertex_count && f[1] < vertex_count &&
           f[2] < vertex_count;
  };
  const size_t count = triangles.size() / 3;
  for (size_t t = 0; t < count; ++t)
    if (usable(t))
      for (int k = 0; k < 3; ++k) ++fans.first[triangles[3 * t + k] + 1];
  for (size_t v = 0; v < vertex_count; ++v) fans.first[v + 1] += fans.first[v];
  fans.triangles.resize(fans.first[vertex_count]);
  std::vector<uint32_t> next(fans.first.begin(), fans.first.end() - 1);
  for (size_t t = 0; t < count; ++t)
    if (usable(t))
      for (int k = 0; k < 3; ++k) fans.triangles[next[triangles[3 * t + k]]++] = static_cast<uint32_t>(t);
  return fans;
}

struct FanSearch::Impl {
  const VertexFans& fans;
  const std::vector<uint32_t>& triangles;
  int nearest;
  std::vector<Point> points;  // the positions, as the kd-tree and the projections take them
  std::unique_ptr<Tree> tree;
  Impl(const VertexFans& f, const std::vector<uint32_t>& t, int k) : fans(f), triangles(t), nearest(k) {}
};

FanSearch::FanSearch(const VertexFans& fans, const std::vector<uint32_t>& triangles,
                     const std::vector<double>& positions, int nearest_vertices)
    : impl_(std::make_unique<Impl>(fans, triangles, std::max(1, nearest_vertices))) {
  Impl& s = *impl_;
  const size_t n = fans.first.empty() ? 0 : fans.first.size() - 1;
  s.points.reserve(n);
  std::vector<uint32_t> used;
  for (uint32_t v = 0; v < n; ++v) {
    s.points.emplace_back(positions[3 * size_t(v)], positions[3 * size_t(v) + 1], positions[3 * size_t(v) + 2]);
    if (fans.first[v + 1] > fans.first[v]) used.push_back(v);
  }
  // CGAL asserts on building an empty tree: no tree, no hits.
  if (used.empty()) return;
  PointOfVertex map;
  map.points = &s.points;
  s.tree = std::make_unique<Tree>(used.begin(), used.end(), Tree::Splitter(), Traits(map));
  // Built here, not lazily on the first query: queries may come from
  // another thread than the one that made the search.
  s.tree->build();
}

FanSearch::~FanSearch() = default;

SurfaceQuery::Hit FanSearch::closest(const double query[3]) const {
  const Impl& s = *impl_;
  SurfaceQuery::Hit best;
  best.point = {0, 0, 0};
  best.triangle = UINT32_MAX;
  best.squared_distance = std::numeric_limits<double>::infinity();
  if (!s.tree) return best;
  const Point q(query[0], query[1], query[2]);
  PointOfVertex map;
  map.points = &s.points;
  const Search search(*s.tree, q, static_cast<unsigned>(s.nearest), 0, true, Distance(map));
  const Kernel::Construct_projected_point_3 project;
  for (auto it = search.begin(); it != search.end(); ++it) {
    const uint32_t v = it->first;
    for (uint32_t i = s.fans.first[v]; i < s.fans.first[v + 1]; ++i) {
      const uint32_t t = s.fans.triangles[i];
      const uint32_t* f = &s.triangles[3 * size_t(t)];
      const Kernel::Triangle_3 tri(s.points[f[0]], s.points[f[1]], s.points[f[2]]);
      // CGAL's projection is not defined on collinear corners.
      if (tri.is_degenerate()) continue;
      const Point p = project(tri, q);
      const double d2 = CGAL::squared_distance(p, q);
      if (d2 < best.squared_distance) {
        best.squared_distance = d2;
        best.point = {p.x(), p.y(), p.z()};
        best.triangle = t;
      }
    }
  }
  return best;
}

}  // namespace ultron::tracking
