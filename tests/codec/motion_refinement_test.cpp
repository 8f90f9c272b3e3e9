// The refinement's motion estimate (and feature f9) is the affine field
// through the vertex's neighbourhood, not the neighbours' mean: on an
// irregular neighbourhood the mean is off by the field's gradient times the
// neighbours' offset.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "position_predictor.h"

namespace ultron::codec {
namespace {

void affine_motion_estimate(const uint32_t* neighbours, uint32_t count, size_t vertex, const int32_t* s1,
                            const int32_t* motion, int64_t out[3]) {
  std::vector<double> weights(size_t(count) + 1);
  affine_weights(neighbours, count, vertex, s1, true, weights.data());
  affine_estimate(weights.data(), neighbours, count, vertex, motion, out);
}

// Vertex 0 at the origin of a lopsided one-ring (every neighbour on the +x
// side), states and motions in 1/256 step.
struct Neighbourhood {
  std::vector<int32_t> s1, motion;
  std::vector<uint32_t> neighbours;
};

Neighbourhood lopsided(double (*field)(const double d[3], int c)) {
  const double offsets[][3] = {{0, 0, 0}, {60, 10, 0}, {40, -50, 5}, {90, 30, -20}, {20, 70, 10}, {70, -10, 40}};
  Neighbourhood n;
  for (uint32_t v = 0; v < 6; ++v) {
    for (int c = 0; c < 3; ++c) {
      n.s1.push_back(int32_t(std::lround((1000 + offsets[v][c]) * 256)));
      n.motion.push_back(int32_t(std::lround(field(offsets[v], c))));
    }
    if (v > 0) n.neighbours.push_back(v);
  }
  return n;
}

TEST(MotionRefinement, AffineFieldIsRecoveredWhereTheMeanIsNot) {
  // m(d) = b + G d in 1/256 step, d in steps: a shear and a stretch.
  auto field = [](const double d[3], int c) {
    const double b[3] = {300, -120, 45};
    const double g[3][3] = {{2.0, 0.5, 0}, {-1.0, 1.5, 0.25}, {1.0, 0.75, -2.0}};
    return b[c] + g[c][0] * d[0] + g[c][1] * d[1] + g[c][2] * d[2];
  };
  const Neighbourhood n = lopsided(field);
  int64_t estimate[3];
  affine_motion_estimate(n.neighbours.data(), 5, 0, n.s1.data(), n.motion.data(), estimate);
  const double zero[3] = {0, 0, 0};
  for (int c = 0; c < 3; ++c) {
    double mean = 0;
    for (uint32_t u : n.neighbours) mean += n.motion[3 * u + c];
    mean /= 5;
    const double truth = field(zero, c);
    // The ridge pulls the gradient a little towards zero: a few 1/256 of a
    // step off, where the mean misses by tens.
    EXPECT_NEAR(double(estimate[c]), truth, 3.0) << "coordinate " << c;
    EXPECT_GT(std::abs(mean - truth), 20.0) << "coordinate " << c;
  }
}

TEST(MotionRefinement, CausalFeatureExtrapolatesTheNeighboursField) {
  // f9 sees only the neighbours (the vertex's own motion is what is being
  // predicted): the same field, at the vertex, from their motions alone.
  auto field = [](const double d[3], int c) {
    const double b[3] = {-200, 80, 500};
    const double g[3][3] = {{1.5, 0, -0.5}, {0.25, -2.0, 1.0}, {2.0, 1.0, 0}};
    return b[c] + g[c][0] * d[0] + g[c][1] * d[1] + g[c][2] * d[2];
  };
  const Neighbourhood n = lopsided(field);
  std::vector<int32_t> s0(n.s1.size());
  for (size_t i = 0; i < s0.size(); ++i) s0[i] = n.s1[i] + n.motion[i];
  s0[0] = s0[1] = s0[2] = -12345;  // the vertex's own state now: not read
  int64_t f9[3];
  double weights[5];
  affine_weights(n.neighbours.data(), 5, 0, n.s1.data(), false, weights);
  apply_causal_affine(weights, n.neighbours.data(), 5, n.s1.data(), s0.data(), f9);
  const double zero[3] = {0, 0, 0};
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(double(f9[c]), field(zero, c), 3.0) << "coordinate " << c;
}

TEST(MotionRefinement, ConstantMotionStaysExact) {
  const Neighbourhood n = lopsided([](const double*, int c) { return double(100 * (c + 1)); });
  int64_t estimate[3];
  affine_motion_estimate(n.neighbours.data(), 5, 0, n.s1.data(), n.motion.data(), estimate);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(estimate[c], 100 * (c + 1));
}

TEST(MotionRefinement, LoneNeighbourGivesTheMeanOfTheTwo) {
  // One neighbour: the ridge leaves no gradient to speak of, so the estimate
  // is near the mean of the vertex's and the neighbour's motions.
  const std::vector<int32_t> s1 = {0, 0, 0, 256, 0, 0};
  const std::vector<int32_t> motion = {100, 0, -50, 300, 40, -10};
  const uint32_t neighbour = 1;
  int64_t estimate[3];
  affine_motion_estimate(&neighbour, 1, 0, s1.data(), motion.data(), estimate);
  EXPECT_NEAR(double(estimate[0]), 200 - 100.0 / 21, 1.0);  // ridge 10 against 0.5 square steps of spread
  EXPECT_NEAR(double(estimate[1]), 20 - 20.0 / 21, 1.0);
  EXPECT_NEAR(double(estimate[2]), -30 - 20.0 / 21, 1.0);
}

}  // namespace
}  // namespace ultron::codec
