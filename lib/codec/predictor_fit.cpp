#include "predictor_fit.h"

#include <algorithm>
#include <cmath>

namespace ultron::codec {

void PredictorFit::add(int c, const int64_t* f, double target) {
  double x[kFeatures];
  for (int j = 0; j < kFeatures; ++j) x[j] = static_cast<double>(f[j]);
  for (int a = 0; a < kFeatures; ++a) {
    atb_[c][a] += x[a] * target;
    for (int b = 0; b <= a; ++b) ata_[c][a][b] += x[a] * x[b];
  }
}

PredictorParams PredictorFit::solve(int32_t state_margin) const {
  PredictorParams p;
  p.state_margin = state_margin;
  for (int c = 0; c < 3; ++c) {
    // Cholesky of the (ridge-regularised) normal matrix; features that never
    // vary get weight 0 instead of a singular system.
    double a[kFeatures][kFeatures], l[kFeatures][kFeatures] = {}, y[kFeatures], w[kFeatures];
    double trace = 0;
    for (int i = 0; i < kFeatures; ++i) trace += ata_[c][i][i];
    const double ridge = 1e-6 * (trace > 0 ? trace : 1) / kFeatures;
    for (int i = 0; i < kFeatures; ++i)
      for (int j = 0; j < kFeatures; ++j) a[i][j] = (i >= j ? ata_[c][i][j] : ata_[c][j][i]) + (i == j ? ridge : 0);
    bool ok = true;
    for (int i = 0; i < kFeatures && ok; ++i) {
      for (int j = 0; j <= i; ++j) {
        double s = a[i][j];
        for (int k = 0; k < j; ++k) s -= l[i][k] * l[j][k];
        if (i == j) {
          if (!(s > 0)) ok = false;
          else l[i][i] = std::sqrt(s);
        } else {
          l[i][j] = s / l[j][j];
        }
      }
    }
    if (!ok) {
      p.weights[c][0] = 1 << kWeightShift;  // the neighbours' motion alone
      continue;
    }
    for (int i = 0; i < kFeatures; ++i) {
      double s = atb_[c][i];
      for (int k = 0; k < i; ++k) s -= l[i][k] * y[k];
      y[i] = s / l[i][i];
    }
    for (int i = kFeatures - 1; i >= 0; --i) {
      double s = y[i];
      for (int k = i + 1; k < kFeatures; ++k) s -= l[k][i] * w[k];
      w[i] = s / l[i][i];
    }
    for (int j = 0; j < kFeatures; ++j) {
      const double q = std::round(w[j] * (1 << kWeightShift));
      p.weights[c][j] = static_cast<int32_t>(std::clamp(q, double(-kMaxWeight), double(kMaxWeight)));
    }
  }
  return p;
}

}  // namespace ultron::codec
