// The animated creature both samples are made of: a body sphere and five
// arms, each a spine of points with a radius, at time t seconds.
#pragma once

#include <array>
#include <vector>

namespace ultron::sample {

using Vec3 = std::array<double, 3>;

struct Arm {
  std::vector<Vec3> spine;      // base to tip
  std::vector<double> radius;   // per spine point
  std::vector<Vec3> side;       // unit vector normal to the spine, per point (for ring orientation)
};

struct CreaturePose {
  Vec3 body_center;
  double body_radius;
  std::vector<Arm> arms;
};

constexpr int kArmCount = 5;

CreaturePose creature_pose(double t, int spine_points);

// Signed distance (approximately: smooth union) to the creature's surface,
// negative inside.
double creature_sdf(const CreaturePose& pose, const Vec3& p);

inline Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

}  // namespace ultron::sample
