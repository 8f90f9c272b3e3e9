// The constant-connectivity sample: a fixed tessellation of the creature (a
// UV sphere and five capped tubes) whose vertices follow the animated pose.
#include <cmath>

#include "creature.h"
#include "sample_internal.h"

namespace ultron::sample {
namespace {

constexpr double kPi = 3.14159265358979323846;

void add_vertex(Mesh& m, const Vec3& p) {
  for (int k = 0; k < 3; ++k) m.positions.push_back(static_cast<float>(p[k]));
}

void add_quad(Mesh& m, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  m.triangles.insert(m.triangles.end(), {a, b, c, a, c, d});
}

void add_sphere(Mesh& m, const Vec3& center, double radius, int rings, int around) {
  const uint32_t base = static_cast<uint32_t>(m.vertex_count());
  add_vertex(m, add(center, {0, radius, 0}));
  for (int r = 1; r < rings; ++r) {
    const double theta = kPi * r / rings;
    for (int j = 0; j < around; ++j) {
      const double phi = 2 * kPi * j / around;
      add_vertex(m, add(center, {radius * std::sin(theta) * std::cos(phi), radius * std::cos(theta),
                                 radius * std::sin(theta) * std::sin(phi)}));
    }
  }
  add_vertex(m, add(center, {0, -radius, 0}));
  const uint32_t south = static_cast<uint32_t>(m.vertex_count() - 1);
  auto ring_vertex = [&](int r, int j) { return base + 1 + static_cast<uint32_t>((r - 1) * around + (j % around)); };
  for (int j = 0; j < around; ++j) m.triangles.insert(m.triangles.end(), {base, ring_vertex(1, j + 1), ring_vertex(1, j)});
  for (int r = 1; r + 1 < rings; ++r)
    for (int j = 0; j < around; ++j)
      add_quad(m, ring_vertex(r, j), ring_vertex(r, j + 1), ring_vertex(r + 1, j + 1), ring_vertex(r + 1, j));
  for (int j = 0; j < around; ++j)
    m.triangles.insert(m.triangles.end(), {south, ring_vertex(rings - 1, j), ring_vertex(rings - 1, j + 1)});
}

void add_tube(Mesh& m, const Arm& arm, int around) {
  const uint32_t base = static_cast<uint32_t>(m.vertex_count());
  const size_t n = arm.spine.size();
  // Rings are oriented by parallel transport along the spine, so they never
  // twist or flip where the arm curls.
  Vec3 side = arm.side[0];
  for (size_t i = 0; i < n; ++i) {
    const Vec3 tangent = sub(arm.spine[std::min(i + 1, n - 1)], arm.spine[i > 0 ? i - 1 : 0]);
    const double tl = std::sqrt(dot(tangent, tangent));
    const Vec3 t = scale(tangent, 1.0 / tl);
    side = sub(side, scale(t, dot(side, t)));
    side = scale(side, 1.0 / std::sqrt(dot(side, side)));
    const Vec3 binormal = cross(t, side);
    for (int j = 0; j < around; ++j) {
      const double phi = 2 * kPi * j / around;
      add_vertex(m, add(arm.spine[i], add(scale(side, arm.radius[i] * std::cos(phi)),
                                          scale(binormal, arm.radius[i] * std::sin(phi)))));
    }
  }
  const Vec3 d0 = sub(arm.spine[0], arm.spine[1]);
  const Vec3 d1 = sub(arm.spine[n - 1], arm.spine[n - 2]);
  add_vertex(m, add(arm.spine[0], scale(d0, arm.radius[0] / std::sqrt(dot(d0, d0)))));
  add_vertex(m, add(arm.spine[n - 1], scale(d1, arm.radius[n - 1] / std::sqrt(dot(d1, d1)))));
  const uint32_t cap0 = static_cast<uint32_t>(m.vertex_count() - 2), cap1 = cap0 + 1;
  auto v = [&](size_t i, int j) { return base + static_cast<uint32_t>(i * around + (j % around)); };
  for (size_t i = 0; i + 1 < n; ++i)
    for (int j = 0; j < around; ++j) add_quad(m, v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
  for (int j = 0; j < around; ++j) {
    m.triangles.insert(m.triangles.end(), {cap0, v(0, j), v(0, j + 1)});
    m.triangles.insert(m.triangles.end(), {cap1, v(n - 1, j + 1), v(n - 1, j)});
  }
}

}  // namespace

Mesh constant_sample_frame(double t, double detail) {
  const double s = std::sqrt(detail);
  const int spine = std::max(8, static_cast<int>(60 * s));
  const CreaturePose pose = creature_pose(t, spine);
  Mesh m;
  add_sphere(m, pose.body_center, pose.body_radius, std::max(6, static_cast<int>(40 * s)),
             std::max(8, static_cast<int>(64 * s)));
  for (const Arm& arm : pose.arms) add_tube(m, arm, std::max(6, static_cast<int>(24 * s)));
  return m;
}

}  // namespace ultron::sample
