#include "position_predictor.h"

#include <algorithm>
#include <cmath>
#include <system_error>

namespace ultron::codec {

// Regularisation of the rotation fit, in square steps: with few neighbours
// (or collinear ones) the fit falls back towards no rotation.
constexpr double kRotationRidge = 10.0;

namespace {

// floor(x + 0.5) of x bounded to +-1e12 (a wild fit on bad input must not
// overflow the integer pipeline), without a libm call.
int64_t round_bounded(double x) {
  x = x > 1e12 ? 1e12 : x < -1e12 ? -1e12 : x;
  const double half_up = x + 0.5;
  int64_t f = static_cast<int64_t>(half_up);
  if (double(f) > half_up) --f;
  return f;
}

// x = A^-1 b for the symmetric positive definite A = [a00 a01 a02; a01 a11
// a12; a02 a12 a22], by its adjugate over its determinant (in the order of
// operations codec.md gives for the rotation feature and the affine fits).
void solve_symmetric3(double a00, double a11, double a22, double a01, double a02, double a12, const double b[3],
                      double x[3]) {
  const double m00 = a11 * a22 - a12 * a12, m01 = a02 * a12 - a01 * a22, m02 = a01 * a12 - a02 * a11;
  const double m11 = a00 * a22 - a02 * a02, m12 = a01 * a02 - a00 * a12, m22 = a00 * a11 - a01 * a01;
  const double inv_det = 1.0 / (a00 * m00 + a01 * m01 + a02 * m02);
  x[0] = (m00 * b[0] + m01 * b[1] + m02 * b[2]) * inv_det;
  x[1] = (m01 * b[0] + m11 * b[1] + m12 * b[2]) * inv_det;
  x[2] = (m02 * b[0] + m12 * b[1] + m22 * b[2]) * inv_det;
}

}  // namespace

RotationSystem rotation_system(const uint32_t* neighbours, uint32_t count, const int32_t* s1, const int64_t* sum1) {
  constexpr double kUnit = 1.0 / (1 << kStateShift);
  const double n = count;
  RotationSystem r;
  for (int c = 0; c < 3; ++c) r.cp[c] = double(sum1[c]) * kUnit / n;
  // Normal equations of min_w sum |q - p - w x p|^2 + ridge |w|^2:
  // (ridge I + sum (|p|^2 I - p p^T)) w = sum p x (q - p).
  double a00 = kRotationRidge, a11 = kRotationRidge, a22 = kRotationRidge, a01 = 0, a02 = 0, a12 = 0;
  for (uint32_t e = 0; e < count; ++e) {
    const size_t u = 3 * size_t(neighbours[e]);
    const double p0 = s1[u] * kUnit - r.cp[0], p1 = s1[u + 1] * kUnit - r.cp[1], p2 = s1[u + 2] * kUnit - r.cp[2];
    const double q00 = p0 * p0, q11 = p1 * p1, q22 = p2 * p2;
    a00 += q11 + q22;
    a11 += q00 + q22;
    a22 += q00 + q11;
    a01 -= p0 * p1;
    a02 -= p0 * p2;
    a12 -= p1 * p2;
  }
  // Symmetric 3x3, positive definite (the ridge): solve_symmetric3's
  // adjugate and determinant.
  r.m00 = a11 * a22 - a12 * a12, r.m01 = a02 * a12 - a01 * a22, r.m02 = a01 * a12 - a02 * a11;
  r.m11 = a00 * a22 - a02 * a02, r.m12 = a01 * a02 - a00 * a12, r.m22 = a00 * a11 - a01 * a01;
  r.inv_det = 1.0 / (a00 * r.m00 + a01 * r.m01 + a02 * r.m02);
  return r;
}

void rotation_feature(const RotationSystem& r, const uint32_t* neighbours, uint32_t count, const int32_t* s1,
                      const int32_t* s0, const int64_t* sum0, const int32_t* own_s1, int64_t out[3]) {
  constexpr double kUnit = 1.0 / (1 << kStateShift);
  const double n = count;
  const double cq0 = double(sum0[0]) * kUnit / n, cq1 = double(sum0[1]) * kUnit / n, cq2 = double(sum0[2]) * kUnit / n;
  double b0 = 0, b1 = 0, b2 = 0;
  for (uint32_t e = 0; e < count; ++e) {
    const size_t u = 3 * size_t(neighbours[e]);
    const double p0 = s1[u] * kUnit - r.cp[0], p1 = s1[u + 1] * kUnit - r.cp[1], p2 = s1[u + 2] * kUnit - r.cp[2];
    const double d0 = s0[u] * kUnit - cq0 - p0, d1 = s0[u + 1] * kUnit - cq1 - p1, d2 = s0[u + 2] * kUnit - cq2 - p2;
    b0 += p1 * d2 - p2 * d1;
    b1 += p2 * d0 - p0 * d2;
    b2 += p0 * d1 - p1 * d0;
  }
  double w[3];
  w[0] = (r.m00 * b0 + r.m01 * b1 + r.m02 * b2) * r.inv_det;
  w[1] = (r.m01 * b0 + r.m11 * b1 + r.m12 * b2) * r.inv_det;
  w[2] = (r.m02 * b0 + r.m12 * b1 + r.m22 * b2) * r.inv_det;
  const double o0 = own_s1[0] * kUnit - r.cp[0], o1 = own_s1[1] * kUnit - r.cp[1], o2 = own_s1[2] * kUnit - r.cp[2];
  const double rot[3] = {w[1] * o2 - w[2] * o1, w[2] * o0 - w[0] * o2, w[0] * o1 - w[1] * o0};
  for (int c = 0; c < 3; ++c) out[c] = round_bounded(rot[c] * (1 << kStateShift));
}

void affine_weights(const uint32_t* neighbours, uint32_t count, size_t vertex, const int32_t* s1, bool with_vertex,
                    double* weights) {
  constexpr double kUnit = 1.0 / (1 << kStateShift);
  const int32_t* own = &s1[3 * vertex];
  // Least squares over the vertex (offset 0) and its neighbours, centred on
  // their mean offset dbar: (C + ridge I) G = sum (d - dbar) m^T, and
  // b = mean(m) - G dbar = sum_k (1/W - h . (d_k - dbar)) m_k with
  // h = (C + ridge I)^-1 dbar. The sum of the offsets is an exact integer.
  int64_t offset_sum[3] = {0, 0, 0};
  for (uint32_t e = 0; e < count; ++e)
    for (int c = 0; c < 3; ++c) offset_sum[c] += int64_t(s1[3 * size_t(neighbours[e]) + c]) - own[c];
  const double mean = 1.0 / double(count + (with_vertex ? 1 : 0));
  double dbar[3];
  for (int c = 0; c < 3; ++c) dbar[c] = double(offset_sum[c]) * kUnit * mean;
  auto centred = [&](uint32_t e, double p[3]) {
    for (int c = 0; c < 3; ++c) p[c] = double(int64_t(s1[3 * size_t(neighbours[e]) + c]) - own[c]) * kUnit - dbar[c];
  };
  // The centred offsets are needed twice: kept for the usual valences.
  constexpr uint32_t kKept = 16;
  double kept[kKept][3];
  double c00 = kRefineRidge, c11 = kRefineRidge, c22 = kRefineRidge, c01 = 0, c02 = 0, c12 = 0;
  auto add = [&](const double* p) {
    c00 += p[0] * p[0];
    c11 += p[1] * p[1];
    c22 += p[2] * p[2];
    c01 += p[0] * p[1];
    c02 += p[0] * p[2];
    c12 += p[1] * p[2];
  };
  const double self[3] = {-dbar[0], -dbar[1], -dbar[2]};
  if (with_vertex) add(self);
  for (uint32_t e = 0; e < count; ++e) {
    double p[3];
    centred(e, p);
    add(p);
    if (e < kKept)
      for (int c = 0; c < 3; ++c) kept[e][c] = p[c];
  }
  // Symmetric 3x3, positive definite (the ridge).
  double h[3];
  solve_symmetric3(c00, c11, c22, c01, c02, c12, dbar, h);
  if (with_vertex) *weights++ = mean - (h[0] * self[0] + h[1] * self[1] + h[2] * self[2]);
  for (uint32_t e = 0; e < count; ++e) {
    double p[3];
    if (e < kKept)
      std::copy(kept[e], kept[e] + 3, p);
    else
      centred(e, p);
    weights[e] = mean - (h[0] * p[0] + h[1] * p[1] + h[2] * p[2]);
  }
}

void apply_causal_affine(const double* weights, const uint32_t* neighbours, uint32_t count, const int32_t* s1,
                         const int32_t* s0, int64_t out[3]) {
  double y[3] = {0, 0, 0};
  for (uint32_t e = 0; e < count; ++e) {
    const size_t u = 3 * size_t(neighbours[e]);
    for (int c = 0; c < 3; ++c) y[c] += weights[e] * double(int64_t(s0[u + c]) - s1[u + c]);
  }
  for (int c = 0; c < 3; ++c) out[c] = round_bounded(y[c]);
}

void affine_estimate(const double* weights, const uint32_t* neighbours, uint32_t count, uint32_t earlier,
                     size_t vertex, const int32_t* updated, const int32_t* previous, int64_t out[3]) {
  const int32_t* own = &previous[3 * vertex];
  double y[3] = {weights[0] * double(own[0]), weights[0] * double(own[1]), weights[0] * double(own[2])};
  auto add = [&](uint32_t from, uint32_t to, const int32_t* motion) {
    for (uint32_t e = from; e < to; ++e) {
      const int32_t* m = &motion[3 * size_t(neighbours[e])];
      for (int c = 0; c < 3; ++c) y[c] += weights[1 + e] * double(m[c]);
    }
  };
  add(0, earlier, updated);
  add(earlier, count, previous);
  for (int c = 0; c < 3; ++c) out[c] = round_bounded(y[c]);
}

void affine_estimate(const double* weights, const uint32_t* neighbours, uint32_t count, size_t vertex,
                     const int32_t* motion, int64_t out[3]) {
  affine_estimate(weights, neighbours, count, 0, vertex, motion, motion, out);
}

PositionPredictor::PositionPredictor(const Traversal& traversal, const std::vector<int32_t>& frame0)
    : tr_(traversal), residual_prev_(3 * traversal.size(), 0), residual_cur_(3 * traversal.size(), 0) {
  const size_t n = traversal.size();
  for (auto& v : states_) v.assign(3 * n, 0);
  for (auto& v : causal_sum_) v.assign(3 * n, 0);
  for (auto& v : ring_sum_) v.assign(3 * n, 0);
  for (auto& v : coded_) v.assign(3 * n, 0);
  for (auto& v : values_) v.assign(3 * n, 0);
  for (auto& v : motion_) v.assign(3 * n, 0);
  weights_.resize(tr_.all.size() + n);
  causal_weights_.resize(tr_.causal.size());
  rotation_.resize(n);
  reach_.resize(n);
  uint32_t reach = 0;
  for (size_t i = 0; i < n; ++i) {
    reach = std::max(reach, static_cast<uint32_t>(i));
    // Sorted: the last neighbour is the farthest ahead.
    if (tr_.all_begin[i + 1] > tr_.all_begin[i]) reach = std::max(reach, tr_.all[tr_.all_begin[i + 1] - 1]);
    reach_[i] = reach;
  }
  for (size_t i = 0; i < frame0.size(); ++i) states(0)[i] = frame0[i] * (1 << kStateShift);
  // Handing a frame over (a wake-up, then polling) costs tens of
  // microseconds, about what following a thousand vertices takes: small
  // meshes are followed in place.
  constexpr size_t kThreadFrom = 1024;
  if (n >= kThreadFrom) {
    try {
      follower_ = std::thread([this] { follow_requests(); });
    } catch (const std::system_error&) {
      // no second thread to be had: the same work in place
    }
  }
  if (follower_.joinable())
    request_follow(0);
  else
    follow_frame(0);
}

PositionPredictor::~PositionPredictor() {
  if (!follower_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
  }
  wake_.notify_one();
  follower_.join();
}

void PositionPredictor::request_follow(uint32_t t) {
  if (!follower_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    requested_ = t + 1;
  }
  wake_.notify_one();
}

void PositionPredictor::follow_requests() {
  for (uint32_t next = 0;; ++next) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_.load() || requested_ > next; });
      if (stop_.load()) return;
    }
    follow_frame(next);
  }
}

size_t PositionPredictor::done_of(const std::atomic<uint64_t>& counter, uint32_t t) const {
  const uint64_t c = counter.load(std::memory_order_acquire);
  const uint32_t frame = static_cast<uint32_t>(c >> 32);
  if (frame != t) return frame > t ? tr_.size() : 0;
  return static_cast<size_t>(c & 0xffffffffu);
}

size_t PositionPredictor::wait_for(const std::atomic<uint64_t>& counter, uint32_t t, size_t count) const {
  size_t done;
  while ((done = done_of(counter, t)) < count && !stop_.load(std::memory_order_relaxed)) std::this_thread::yield();
  return done;
}

void PositionPredictor::follow_frame(uint32_t t) {
  const size_t n = tr_.size();
  constexpr int kSteps = kRefinePasses + 2;
  // done[0]: motions taken from the coding; done[p]: refinement pass p;
  // done[kSteps - 1]: neighbour sums and frame t + 1's preparation. Frame 0
  // is taken as given.
  size_t done[kSteps] = {};
  if (t == 0)
    for (int step = 0; step < kSteps - 1; ++step) done[step] = n;
  const std::vector<int32_t>& s1 = states(t ? t - 1 : 0);
  const std::vector<int32_t>& s0 = coded_[t & 1];
  size_t& prepared = done[kSteps - 1];
  while (prepared < n) {
    if (stop_.load(std::memory_order_relaxed)) return;  // nobody will read the rest
    bool moved = false;
    if (done[0] < n) {
      const size_t coded = done_of(coded_progress_, t);
      for (; done[0] < coded; ++done[0], moved = true)
        for (size_t v = 3 * done[0]; v < 3 * done[0] + 3; ++v) motion_[0][v] = s0[v] - s1[v];
    }
    for (int pass = 1; pass <= kRefinePasses; ++pass)
      for (; done[pass] < done[pass - 1] && reach_[done[pass]] < done[pass - 1]; ++done[pass], moved = true)
        refine_vertex(t, pass, done[pass]);
    for (const size_t refined = done[kRefinePasses]; prepared < refined && reach_[prepared] < refined;
         ++prepared, moved = true) {
      sum_and_prepare_vertex(t, prepared);
      if (prepared % kPublishEvery == kPublishEvery - 1)
        prepared_.store(progress(t + 1, prepared + 1), std::memory_order_release);
    }
    if (!moved) std::this_thread::yield();
  }
  prepared_.store(progress(t + 1, n), std::memory_order_release);
}

void PositionPredictor::refine_vertex(uint32_t t, int pass, size_t i) {
  const std::vector<int32_t>& s1 = states(t - 1);
  const std::vector<int32_t>& values = values_[t & 1];
  const int32_t* previous = motion_[pass - 1].data();
  int32_t* updated = motion_[pass].data();
  const size_t v = 3 * i;
  const uint32_t ab = tr_.all_begin[i], ae = tr_.all_begin[i + 1];
  if (ab == ae) {
    for (int c = 0; c < 3; ++c) updated[v + c] = previous[v + c];  // no neighbours: kept
  } else {
    // As the spec's pass in place, in traversal order, reads them: the
    // neighbours before vertex i (the causal ones, first in the sorted
    // list) as this pass left them, the vertex and those after it as the
    // last pass did.
    const int64_t half = 1 << (kStateShift - 1);
    const uint32_t earlier = tr_.causal_begin[i + 1] - tr_.causal_begin[i];
    int64_t estimate[3];
    affine_estimate(&weights_[ab + i], &tr_.all[ab], ae - ab, earlier, i, updated, previous, estimate);
    for (int c = 0; c < 3; ++c) {
      const int64_t refined = s1[v + c] + estimate[c];
      const int64_t centre = int64_t(values[v + c]) * (1 << kStateShift);
      const int64_t lo = centre - half + kRefineMargin, hi = centre + half - kRefineMargin;
      updated[v + c] = static_cast<int32_t>((refined < lo ? lo : refined > hi ? hi : refined) - s1[v + c]);
    }
  }
  if (pass == kRefinePasses) {
    std::vector<int32_t>& s0 = states(t);
    for (int c = 0; c < 3; ++c) s0[v + c] = s1[v + c] + updated[v + c];
  }
}

void PositionPredictor::sum_and_prepare_vertex(uint32_t t, size_t i) {
  const std::vector<int32_t>& s = states(t);
  std::vector<int64_t>& causal = causal_sums(t);
  std::vector<int64_t>& ring = ring_sums(t);
  // The causal neighbours (smaller positions) lead the sorted list of all.
  int64_t sum[3] = {0, 0, 0};
  const uint32_t ab = tr_.all_begin[i], ae = tr_.all_begin[i + 1];
  const uint32_t cb = tr_.causal_begin[i], ce = tr_.causal_begin[i + 1];
  uint32_t e = ab;
  for (const uint32_t causal_end = ab + (ce - cb); e < causal_end; ++e) {
    const size_t u = 3 * size_t(tr_.all[e]);
    sum[0] += s[u];
    sum[1] += s[u + 1];
    sum[2] += s[u + 2];
  }
  for (int c = 0; c < 3; ++c) causal[3 * i + c] = sum[c];
  for (; e < ae; ++e) {
    const size_t u = 3 * size_t(tr_.all[e]);
    sum[0] += s[u];
    sum[1] += s[u + 1];
    sum[2] += s[u + 2];
  }
  for (int c = 0; c < 3; ++c) ring[3 * i + c] = sum[c];
  // Frame t + 1's share of vertex i, from frame t alone.
  if (ce != cb) {
    affine_weights(&tr_.causal[cb], ce - cb, i, s.data(), false, &causal_weights_[cb]);
    rotation_[i] = rotation_system(&tr_.causal[cb], ce - cb, s.data(), &causal[3 * i]);
  }
  if (ab != ae) affine_weights(&tr_.all[ab], ae - ab, i, s.data(), true, &weights_[ab + i]);
}

}  // namespace ultron::codec
