#include "position_predictor.h"

#include <cmath>

namespace ultron::codec {

// Regularisation of the rotation fit, in square steps: with few neighbours
// (or collinear ones) the fit falls back towards no rotation.
constexpr double kRotationRidge = 10.0;

void rotation_feature(const uint32_t* neighbours, uint32_t count, const int32_t* s1, const int32_t* s0,
                      const int32_t* own_s1, int64_t out[3]) {
  constexpr double kUnit = 1.0 / (1 << kStateShift);
  double cp[3] = {0, 0, 0}, cq[3] = {0, 0, 0};
  for (uint32_t e = 0; e < count; ++e) {
    const size_t u = 3 * size_t(neighbours[e]);
    for (int c = 0; c < 3; ++c) {
      cp[c] += s1[u + c];
      cq[c] += s0[u + c];
    }
  }
  for (int c = 0; c < 3; ++c) {
    cp[c] = cp[c] * kUnit / count;
    cq[c] = cq[c] * kUnit / count;
  }
  // Normal equations of min_w sum |q - p - w x p|^2 + ridge |w|^2:
  // (ridge I + sum (|p|^2 I - p p^T)) w = sum p x (q - p).
  double a00 = kRotationRidge, a11 = kRotationRidge, a22 = kRotationRidge, a01 = 0, a02 = 0, a12 = 0;
  double b0 = 0, b1 = 0, b2 = 0;
  for (uint32_t e = 0; e < count; ++e) {
    const size_t u = 3 * size_t(neighbours[e]);
    const double p0 = s1[u] * kUnit - cp[0], p1 = s1[u + 1] * kUnit - cp[1], p2 = s1[u + 2] * kUnit - cp[2];
    const double d0 = s0[u] * kUnit - cq[0] - p0, d1 = s0[u + 1] * kUnit - cq[1] - p1, d2 = s0[u + 2] * kUnit - cq[2] - p2;
    const double pp = p0 * p0 + p1 * p1 + p2 * p2;
    a00 += pp - p0 * p0;
    a11 += pp - p1 * p1;
    a22 += pp - p2 * p2;
    a01 -= p0 * p1;
    a02 -= p0 * p2;
    a12 -= p1 * p2;
    b0 += p1 * d2 - p2 * d1;
    b1 += p2 * d0 - p0 * d2;
    b2 += p0 * d1 - p1 * d0;
  }
  // Symmetric positive definite 3x3: Cholesky.
  const double l00 = std::sqrt(a00);
  const double l10 = a01 / l00, l20 = a02 / l00;
  const double l11 = std::sqrt(a11 - l10 * l10);
  const double l21 = (a12 - l20 * l10) / l11;
  const double l22 = std::sqrt(a22 - l20 * l20 - l21 * l21);
  const double y0 = b0 / l00, y1 = (b1 - l10 * y0) / l11, y2 = (b2 - l20 * y0 - l21 * y1) / l22;
  const double w2 = y2 / l22, w1 = (y1 - l21 * w2) / l11, w0 = (y0 - l10 * w1 - l20 * w2) / l00;
  const double o0 = own_s1[0] * kUnit - cp[0], o1 = own_s1[1] * kUnit - cp[1], o2 = own_s1[2] * kUnit - cp[2];
  const double r[3] = {w1 * o2 - w2 * o1, w2 * o0 - w0 * o2, w0 * o1 - w1 * o0};
  for (int c = 0; c < 3; ++c) {
    const double x = r[c] * (1 << kStateShift);
    // Bounded: a wild fit on bad input must not overflow the integer pipeline.
    out[c] = static_cast<int64_t>(std::llround(x > 1e12 ? 1e12 : x < -1e12 ? -1e12 : x));
  }
}

PositionPredictor::PositionPredictor(const Traversal& traversal, uint32_t frame_count,
                                     const std::vector<int32_t>& frame0)
    : tr_(traversal),
      values_(frame_count, std::vector<int32_t>(3 * traversal.size())),
      states_(frame_count, std::vector<int32_t>(3 * traversal.size())),
      residual_prev_(3 * traversal.size(), 0),
      residual_cur_(3 * traversal.size(), 0) {
  values_[0] = frame0;
  for (size_t i = 0; i < frame0.size(); ++i) states_[0][i] = frame0[i] << kStateShift;
}

}  // namespace ultron::codec
