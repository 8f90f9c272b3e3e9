// The varying-topology sample: each frame's implicit creature surface meshed
// on its own grid, shifted by a per-frame jitter, so no two frames share
// connectivity (as with per-frame capture reconstruction).
#include <cmath>

#include "creature.h"
#include "marching_tetrahedra.h"
#include "sample_internal.h"

namespace ultron::sample {
namespace {

double jitter(uint64_t frame, int axis) {
  uint64_t x = frame * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(axis + 1) * 0xD1B54A32D192ED03ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  x ^= x >> 31;
  return static_cast<double>(x >> 11) / 9007199254740992.0;
}

}  // namespace

Mesh varying_sample_frame(double t, uint64_t frame, double detail) {
  const CreaturePose pose = creature_pose(t, 40);
  Vec3 lo = {1e30, 1e30, 1e30}, hi = {-1e30, -1e30, -1e30};
  auto grow = [&](const Vec3& c, double r) {
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], c[k] - r), hi[k] = std::max(hi[k], c[k] + r);
  };
  grow(pose.body_center, pose.body_radius);
  for (const Arm& arm : pose.arms)
    for (size_t i = 0; i < arm.spine.size(); ++i) grow(arm.spine[i], arm.radius[i]);
  Grid g;
  g.cell = 0.034 / std::sqrt(detail);
  for (int k = 0; k < 3; ++k) {
    g.origin[k] = lo[k] - 2 * g.cell - jitter(frame, k) * g.cell;
  }
  g.nx = static_cast<int>(std::ceil((hi[0] - g.origin[0]) / g.cell)) + 2;
  g.ny = static_cast<int>(std::ceil((hi[1] - g.origin[1]) / g.cell)) + 2;
  g.nz = static_cast<int>(std::ceil((hi[2] - g.origin[2]) / g.cell)) + 2;
  return marching_tetrahedra([&](const Vec3& p) { return creature_sdf(pose, p); }, g);
}

}  // namespace ultron::sample
