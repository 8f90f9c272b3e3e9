#include "segment_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "segment_format.h"

namespace ultron::codec {

namespace {

float through_draco_options(float x) { return static_cast<float>(std::atof(std::to_string(x).c_str())); }

// The largest value not above x that Draco's options keep as it is.
float draco_value_at_most(double x) {
  float f = through_draco_options(static_cast<float>(x));
  for (int i = 0; i < 64 && f > x; ++i) {
    const float down = std::min(static_cast<float>(double(f) - 1e-6), std::nextafter(f, -INFINITY));
    f = through_draco_options(down);
  }
  return f;
}

}  // namespace

int32_t SegmentGrid::draco_quantize(float x, int axis) const {
  float v = x - origin[axis];
  v *= static_cast<float>(max_value()) / range;
  return static_cast<int32_t>(std::floor(v + 0.5f));
}

int32_t SegmentGrid::quantize(float x, int axis) const {
  const double q = std::floor((static_cast<double>(x) - origin[axis]) / delta() + 0.5);
  return static_cast<int32_t>(std::clamp(q, 0.0, static_cast<double>(max_value())));
}

Result<SegmentGrid> choose_grid(const SegmentBounds& b, int position_bits, GridMode mode) {
  if (position_bits < 1 || position_bits > 24) return invalid_argument("--qp must be in 1..24");
  const double levels = static_cast<double>((1u << position_bits) - 1);
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k) lo[k] = b.min[k], hi[k] = b.max[k];
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  // Draco's per-frame step at this qp is a frame's largest extent over 2^qp - 1.
  double step = mode == GridMode::kSegmentBox ? extent / levels : b.finest_extent / levels;
  if (!(step > 0) || !std::isfinite(step)) step = (extent > 0 ? extent : 1.0) / levels;  // every vertex in one place

  SegmentGrid g;
  double reach = 0;  // farthest coordinate from the origin
  for (int k = 0; k < 3; ++k) {
    g.origin[k] = draco_value_at_most(lo[k]);
    reach = std::max(reach, hi[k] - g.origin[k]);
  }
  // Enough bits that the grid spans the segment's box, never fewer than asked
  // for. The far corner may lie a quarter step past the last grid value: it
  // still rounds to it with less than half a step of error.
  // Six decimals cannot hold the step of a tiny model precisely (a range of
  // 0 is a model under a millionth, which no number of bits helps).
  // A step Draco cannot hold is a tiny model's, unless the step is large:
  // then float ran out at the other end (QA: a span of 2e38 was told to
  // scale up).
  const Status unquantizable =
      step < 1.0 ? invalid_argument(
                       "coordinates span less than Draco's six-decimal options can quantize at this --qp; scale the model up")
                 : invalid_argument("coordinates span more than Draco's float options can quantize at this --qp; "
                                    "scale the model down");
  // A range that six decimals round by more than 1% of a step (a model of
  // a few hundred-thousandths) takes more bits of the same step, until the
  // range is long enough to round finely: else whether a tiny model encoded
  // depended on where its range fell between two millionths, a coarser --qp
  // failing where a finer one passed (QA).
  bool rounded_off = false;  // the last bits tried failed on six decimals, not on the box
  for (g.bits = position_bits; g.bits <= 30; ++g.bits) {
    rounded_off = false;
    if (step * double(g.max_value()) < reach - 0.25 * step) continue;
    g.range = draco_value_at_most(step * double(g.max_value()));
    rounded_off = true;
    if (g.range > 0 && double(g.range) >= reach - 0.25 * double(g.delta()) &&
        std::fabs(double(g.delta()) - step) <= 0.01 * step)
      break;
    // More bits for the rounding's sake only as far as a segment may have
    // them: past that the model is too small, whatever --qp is.
    if (g.bits >= kMaxGridBits) return unquantizable;
  }
  // The origin too is six decimals: a model whose 30 bits of steps do not
  // reach across one millionth cannot have its origin placed.
  if (g.bits > 30)
    return rounded_off || step * double(1u << 30) < 2e-6 ? unquantizable
                                                          : invalid_argument("segment too large for a 30-bit grid");
  return g;
}

std::vector<int32_t> quantize_positions(const Mesh& mesh, const SegmentGrid& grid) {
  std::vector<int32_t> q(mesh.positions.size());
  for (size_t i = 0; i < q.size(); ++i) q[i] = grid.quantize(mesh.positions[i], static_cast<int>(i % 3));
  return q;
}

}  // namespace ultron::codec
