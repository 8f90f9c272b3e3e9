// Least-squares fit of the predictor weights (encoder only): the weights that
// minimise the squared prediction error over a segment, per coordinate.
#pragma once

#include "position_predictor.h"

namespace ultron::codec {

class PredictorFit {
 public:
  // One observation: features of coordinate c and the target offset
  // (grid value in 1/256 steps minus the base state).
  void add(int c, const int64_t* features, double target);
  // Solved weights in fixed point, clamped to +-kMaxWeight.
  PredictorParams solve(int32_t state_margin) const;

 private:
  double ata_[3][kFeatures][kFeatures] = {};
  double atb_[3][kFeatures] = {};
};

}  // namespace ultron::codec
