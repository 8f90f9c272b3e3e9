// The only CGAL in the metrics module: an AABB tree over a mesh's triangles.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>

#include "ultron/metrics.h"

namespace ultron {
namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Traits = CGAL::AABB_traits<Kernel, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;
}  // namespace

struct SurfaceQuery::Impl {
  std::vector<Triangle> triangles;
  std::vector<uint32_t> source_index;  // tree triangle -> mesh triangle
  Tree tree;
};

SurfaceQuery::SurfaceQuery() : impl_(std::make_unique<Impl>()) {}
SurfaceQuery::~SurfaceQuery() = default;

Result<std::unique_ptr<SurfaceQuery>> SurfaceQuery::build(const Mesh& mesh, bool accelerate) {
  std::unique_ptr<SurfaceQuery> q(new SurfaceQuery());
  const size_t n = mesh.vertex_count();
  q->impl_->triangles.reserve(mesh.triangle_count());
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    const uint32_t* f = &mesh.triangles[3 * t];
    if (f[0] >= n || f[1] >= n || f[2] >= n) return invalid_argument("triangle index out of range");
    const float* a = &mesh.positions[3 * f[0]];
    const float* b = &mesh.positions[3 * f[1]];
    const float* c = &mesh.positions[3 * f[2]];
    Triangle tri(Point(a[0], a[1], a[2]), Point(b[0], b[1], b[2]), Point(c[0], c[1], c[2]));
    // CGAL's projection is not defined on collinear corners.
    if (tri.is_degenerate()) continue;
    q->impl_->triangles.push_back(tri);
    q->impl_->source_index.push_back(static_cast<uint32_t>(t));
  }
  if (q->impl_->triangles.empty()) return invalid_argument("mesh has no non-degenerate triangle");
  q->impl_->tree.insert(q->impl_->triangles.cbegin(), q->impl_->triangles.cend());
  q->impl_->tree.build();
  if (accelerate) q->impl_->tree.accelerate_distance_queries();
  return q;
}

namespace {

template <class Found, class Triangles>
SurfaceQuery::Hit make_hit(const Point& query, const Found& found, const Triangles& triangles,
                           const std::vector<uint32_t>& source_index) {
  SurfaceQuery::Hit h;
  h.point = {found.first.x(), found.first.y(), found.first.z()};
  h.triangle = source_index[static_cast<size_t>(found.second - triangles.cbegin())];
  h.squared_distance = CGAL::squared_distance(query, found.first);
  return h;
}

}  // namespace

SurfaceQuery::Hit SurfaceQuery::closest(const double query[3]) const {
  const Point p(query[0], query[1], query[2]);
  return make_hit(p, impl_->tree.closest_point_and_primitive(p), impl_->triangles, impl_->source_index);
}

SurfaceQuery::Hit SurfaceQuery::closest(const double query[3], const Hit& hint) const {
  const Point p(query[0], query[1], query[2]);
  // The hint's triangle as a tree primitive: the tree index of a mesh triangle.
  auto it = std::lower_bound(impl_->source_index.begin(), impl_->source_index.end(), hint.triangle);
  if (it == impl_->source_index.end() || *it != hint.triangle) return closest(query);
  const auto primitive = impl_->triangles.cbegin() + (it - impl_->source_index.begin());
  // The search keeps to boxes within the start's distance: start from the
  // hint triangle's own closest point, not the point the caller had (often a
  // corner, an edge length away, whose wider sphere meets many more boxes).
  const Tree::Point_and_primitive_id start(Kernel::Construct_projected_point_3()(*primitive, p), primitive);
  return make_hit(p, impl_->tree.closest_point_and_primitive(p, start), impl_->triangles, impl_->source_index);
}

double SurfaceQuery::squared_distance(const double query[3]) const {
  return impl_->tree.squared_distance(Point(query[0], query[1], query[2]));
}

}  // namespace ultron
