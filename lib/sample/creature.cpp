#include "creature.h"

#include <algorithm>
#include <cmath>

namespace ultron::sample {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 normalized(const Vec3& v) {
  const double n = std::sqrt(dot(v, v));
  return n > 0 ? scale(v, 1.0 / n) : Vec3{1, 0, 0};
}

// Polynomial smooth minimum: blends two distances over a band of width k.
double smooth_min(double a, double b, double k) {
  const double h = std::clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
  return b + (a - b) * h - k * h * (1 - h);
}

double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b, double ra, double rb) {
  const Vec3 ab = sub(b, a), ap = sub(p, a);
  const double len2 = dot(ab, ab);
  const double h = len2 > 0 ? std::clamp(dot(ap, ab) / len2, 0.0, 1.0) : 0.0;
  const Vec3 d = sub(ap, scale(ab, h));
  return std::sqrt(dot(d, d)) - (ra + (rb - ra) * h);
}

}  // namespace

CreaturePose creature_pose(double t, int spine_points) {
  CreaturePose pose;
  // Swims forward along x, bobbing and slowly turning.
  pose.body_center = {0.25 * t, 0.08 * std::sin(2 * kPi * 0.7 * t), 0.05 * std::sin(2 * kPi * 0.3 * t)};
  pose.body_radius = 0.32 * (1.0 + 0.04 * std::sin(2 * kPi * 1.1 * t));  // breathing
  const double heading = 0.25 * std::sin(2 * kPi * 0.15 * t);
  for (int a = 0; a < kArmCount; ++a) {
    Arm arm;
    const double azimuth = heading + 2 * kPi * a / kArmCount;
    const Vec3 out = {std::cos(azimuth), 0, std::sin(azimuth)};  // horizontal, away from the body
    const Vec3 up = {0, 1, 0};
    // Arms leave the body slightly below the equator.
    Vec3 dir = normalized(add(out, scale(up, -0.35)));
    Vec3 p = add(pose.body_center, scale(dir, pose.body_radius * 0.8));
    const double length = 1.1;
    const double step = length / (spine_points - 1);
    const double phase = 2 * kPi * (0.9 * t) + a * 1.3;
    for (int i = 0; i < spine_points; ++i) {
      const double s = double(i) / (spine_points - 1);
      arm.spine.push_back(p);
      arm.radius.push_back(0.10 * (1 - 0.6 * s) + 0.02);
      // A bending wave travels from base to tip: the arm curls up and down in
      // its vertical plane, and a little sideways.
      const double bend = 2.4 * std::sin(phase - 3.0 * s) * step * (0.5 + s);
      const double sway = 0.9 * std::cos(phase * 0.7 - 2.0 * s) * step * s;
      const Vec3 side = normalized(cross(up, dir));
      const Vec3 normal = normalized(cross(dir, side));
      dir = normalized(add(dir, add(scale(normal, bend), scale(side, sway))));
      arm.side.push_back(side);
      p = add(p, scale(dir, step));
    }
    pose.arms.push_back(std::move(arm));
  }
  return pose;
}

double creature_sdf(const CreaturePose& pose, const Vec3& p) {
  const Vec3 d = sub(p, pose.body_center);
  double dist = std::sqrt(dot(d, d)) - pose.body_radius;
  for (const Arm& arm : pose.arms) {
    double arm_dist = 1e30;
    for (size_t i = 0; i + 1 < arm.spine.size(); ++i) {
      arm_dist = std::min(arm_dist, segment_distance(p, arm.spine[i], arm.spine[i + 1], arm.radius[i], arm.radius[i + 1]));
    }
    dist = smooth_min(dist, arm_dist, 0.08);
  }
  return dist;
}

}  // namespace ultron::sample
