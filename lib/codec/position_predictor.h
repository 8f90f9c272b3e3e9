// Prediction of a segment's positions, frame after frame, in integer
// arithmetic so that every decoder computes exactly what the encoder did.
//
// Each coded vertex keeps a *state*: its position in 1/256 grid steps, the
// prediction pulled into the grid cell the decoded value says it lies in
// (at most kStateMargin from the cell edge). States are closer to the true
// positions than the rounded grid values, and predictions are made from them.
//
// The prediction of vertex v at frame t is  S[t-1](v) + sum_j w_j f_j / 256
// with features (means over the causal neighbours D, already coded in
// frame t, and over all neighbours A; frames before 0 read as frame 0):
//   f0 = mean_D (S[t](u) - S[t-1](u))      the neighbours' motion now
//   f1 = S[t-1](v) - S[t-2](v)             own last motion
//   f2 = mean_D (S[t-1](u) - S[t-2](u))
//   f3 = S[t-2](v) - S[t-3](v)
//   f4 = mean_D (S[t-2](u) - S[t-3](u))
//   f5 = mean_A (S[t-1](u) - S[t-2](u))
//   f6 = mean_A (S[t-2](u) - S[t-3](u))
//   f7 = w x (S[t-1](v) - c)               the causal neighbourhood's rotation
//   f8 = mean_P (m(a) + m(b) - m(o))        the motion parallelograms, with
//        m(u) = S[t](u) - S[t-1](u), P the triangles (a, b, o) across
//        which v closes a parallelogram (exact for an affine motion field,
//        where f0 only is for a constant one)
//   f9 = the affine motion field fitted to the causal neighbours' motion
//        now (offsets at t-1, affine_weights without the vertex),
//        evaluated at the vertex: f0 corrected by the motion's gradient
//        (version 4: 1.5% fewer bytes on vlasic-samba, 4.3% on
//        sumner-horse-gallop, 0.3% more on chicken-crossing)
// (without causal neighbours f0, f2, f9 fall back to f1, f4 to f3 and f7 is
// 0; without parallelograms f8 falls back to f0).
// f7: c is the causal neighbours' centroid at t-1 and w the small rotation
// (rotation vector) that best carries their offsets from c at t-1 to those
// from their centroid at t, regularised towards no rotation; it is computed
// in IEEE binary64 without fused multiply-add and rounded to 1/256 step.
// The weights are fitted by the encoder for each frame and coordinate.
//
// Once a frame is decoded, its states are refined (refine_vertex): each
// state's motion is replaced by the affine motion field that best fits its
// own and all its neighbours' motions (those coded after it too), evaluated
// at the vertex, and clamped into its cell again. Motion is smooth over the
// surface and the grid's rounding noise is not, so this brings the states
// closer to the true positions the next frame is predicted from. An affine
// field rather than the neighbours' mean: the mean is off by the motion's
// gradient times the neighbours' offset from the vertex, which an irregular
// mesh makes large. Against version 2's average of own and mean motion
// (bench/compare.sh, --qp 10): 9.5% fewer bytes on vlasic-samba, 3.3% on
// sumner-horse-gallop, 4.6% on chicken-crossing; that average itself was
// 3.6%, 2.7% and 6.7% fewer than no refinement.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "residual_model.h"
#include "traversal.h"

namespace ultron::codec {

constexpr int kFeatures = 10;
constexpr int kWeightShift = 8;
constexpr int kStateShift = 8;
constexpr int32_t kDefaultStateMargin = 90;  // 0.35 of a step
// Refinement: passes, how far from its cell's edge a refined state stays
// (1/256 step), and the ridge on the fitted field's gradient (square steps:
// with few or nearly coplanar neighbours the fit falls back towards their
// mean motion). Tuned on vlasic-samba, sumner-horse-gallop, chicken-crossing.
constexpr int kRefinePasses = 2;
constexpr int32_t kRefineMargin = 30;
constexpr double kRefineRidge = 10.0;
constexpr int32_t kMaxWeight = 4 << kWeightShift;  // weights in [-4, 4]

struct PredictorParams {
  int32_t weights[3][kFeatures] = {};
  int32_t state_margin = kDefaultStateMargin;  // in 1/256 step, 0..128
};

// Reciprocals for means: mean = (sum * reciprocal(k) + 2^23) >> 24.
inline int64_t reciprocal(uint32_t k) { return ((int64_t(1) << 24) + k / 2) / k; }
inline int64_t mean_of(int64_t sum, int64_t recip) { return (sum * recip + (int64_t(1) << 23)) >> 24; }

// f7 of one vertex (3 coordinates, 1/256 step), in two steps: what frame
// t-1 alone sets (the causal neighbours' centroid and the adjugate of the
// normal matrix over its determinant), then the rest from frame t.
// `neighbours` are positions in traversal order of the k causal neighbours;
// s1/s0 the states at t-1 and t; sum1/sum0 their sums over the neighbours
// (3 components each).
struct RotationSystem {
  double cp[3];
  double m00, m01, m02, m11, m12, m22;
  double inv_det;
};
RotationSystem rotation_system(const uint32_t* neighbours, uint32_t count, const int32_t* s1, const int64_t* sum1);
void rotation_feature(const RotationSystem& system, const uint32_t* neighbours, uint32_t count, const int32_t* s1,
                      const int32_t* s0, const int64_t* sum0, const int32_t* own_s1, int64_t out[3]);

// The refinement's motion estimate at one vertex (3 coordinates, 1/256
// step): the affine field m(d) = b + G d fitted by least squares (ridge
// kRefineRidge on G) to the vertex's own motion at d = 0 and each
// neighbour's at its offset d from the vertex, evaluated at d = 0 (b). b is a
// fixed combination of the motions whose weights the offsets alone set (the
// same in every pass): affine_weights writes count + 1 of them (the vertex's
// own first, then each neighbour's) from the states at t-1, affine_estimate
// applies them to the motions S[t] - S[t-1] as the pass has them.
// `neighbours`: positions in traversal order of the count neighbours.
// Without `with_vertex` (feature f9, whose own motion is not known yet) the
// fit is over the neighbours alone and writes count weights.
void affine_weights(const uint32_t* neighbours, uint32_t count, size_t vertex, const int32_t* s1, bool with_vertex,
                    double* weights);
void affine_estimate(const double* weights, const uint32_t* neighbours, uint32_t count, size_t vertex,
                     const int32_t* motion, int64_t out[3]);
// The same with the motions in two arrays, as a pass reads them: the first
// `earlier` neighbours (those before the vertex) from `updated`, the vertex
// itself and the rest from `previous`.
void affine_estimate(const double* weights, const uint32_t* neighbours, uint32_t count, uint32_t earlier,
                     size_t vertex, const int32_t* updated, const int32_t* previous, int64_t out[3]);
// f9 of one vertex: the neighbours' affine field now, at the vertex, from
// its weights (affine_weights without the vertex, from the states at t-1)
// and the motions s0 - s1 of the k causal neighbours.
void apply_causal_affine(const double* weights, const uint32_t* neighbours, uint32_t count, const int32_t* s1,
                         const int32_t* s0, int64_t out[3]);

// What a frame's coding sees of one coordinate of one vertex.
struct Prediction {
  int64_t value;        // predicted state, 1/256 step
  int32_t rounded;      // nearest grid value
  int fraction;         // 0..7: where the prediction fell in its cell
  int activity;         // 0..kActivityContexts-1
  int64_t features[kFeatures];
  int64_t base;         // S[t-1](v)
};

class PositionPredictor {
 public:
  // grid values of frame 0 (in traversal order, 3 per vertex) start the states.
  PositionPredictor(const Traversal& traversal, const std::vector<int32_t>& frame0);
  ~PositionPredictor();
  PositionPredictor(const PositionPredictor&) = delete;
  PositionPredictor& operator=(const PositionPredictor&) = delete;

  // Codes the next frame (number frames_done()) vertex by vertex:
  // `decide(i, c, prediction)` returns the grid value of coordinate c of the
  // i-th vertex (the encoder knows it, the decoder reads it), or INT32_MIN to
  // stop (bad input). The values go to `out` (3 per vertex). Only with
  // `commit` does the frame become history for the next one: the encoder
  // runs trial passes (to fit weights) before the committed one. A committed
  // pass stopped by bad input leaves the predictor unusable (it returns
  // false from then on).
  template <class Decide>
  bool code_frame(const PredictorParams& params, Decide&& decide, std::vector<int32_t>* out, bool commit);

  uint32_t frames_done() const { return frames_; }

 private:
  // Frame t's states and neighbour-state sums live in slot t % 4: every
  // feature is a difference of two of these sums, so each neighbour is read
  // once per frame, not once per feature. Frame t's slot holds its refined
  // states; while frame t is coded its states as the state update leaves
  // them go to coded_[t % 2] and its grid values to values_[t % 2].
  std::vector<int32_t>& states(uint32_t t) { return states_[t & 3]; }
  std::vector<int64_t>& causal_sums(uint32_t t) { return causal_sum_[t & 3]; }
  std::vector<int64_t>& ring_sums(uint32_t t) { return ring_sum_[t & 3]; }

  // Frame t's refinement, its neighbour sums and what frame t+1 needs of
  // frame t alone (f9's weights, f7's systems, the refinement's weights)
  // were 40% of a decoder's time, a quarter of it on the coding thread (perf
  // of codec_bench on vlasic-samba). All of it now runs on a second thread,
  // vertex by vertex behind the coding of frame t: each step of vertex i
  // waits only until the step before it has passed the last neighbour of
  // every vertex up to i (reach_). The coding of frame t+1 then waits,
  // vertex by vertex, for what it reads. Progress is published as
  // (frame << 32 | vertices) with release/acquire, every kPublishEvery
  // vertices. The operations and their order are those of the passes one
  // after the other, so the bits do not depend on the timing.
  void follow_frame(uint32_t t);  // refines frame t (t > 0) and prepares t + 1
  void request_follow(uint32_t t);
  void follow_requests();         // the second thread's loop
  void refine_vertex(uint32_t t, int pass, size_t i);
  void sum_and_prepare_vertex(uint32_t t, size_t i);
  static uint64_t progress(uint32_t frame, size_t count) { return uint64_t(frame) << 32 | uint64_t(count); }
  // How many vertices of frame t the counter says are done.
  size_t done_of(const std::atomic<uint64_t>& counter, uint32_t t) const;
  size_t wait_for(const std::atomic<uint64_t>& counter, uint32_t t, size_t count) const;

  static constexpr size_t kPublishEvery = 32;

  const Traversal& tr_;
  uint32_t frames_ = 1;
  std::vector<int32_t> states_[4];
  std::vector<int64_t> causal_sum_[4], ring_sum_[4];
  std::vector<int32_t> coded_[2], values_[2];
  std::vector<int32_t> residual_prev_, residual_cur_;
  // reach_[i]: the largest position among vertices 0..i and their neighbours.
  std::vector<uint32_t> reach_;
  // The refinement's motions after each pass (motion_[0]: before the first),
  // and each vertex's affine weights (vertex i's count + 1 from
  // all_begin[i] + i).
  std::vector<int32_t> motion_[kRefinePasses + 1];
  std::vector<double> weights_;
  // Prepared for the next frame: f9's weights (per causal entry) and f7's
  // systems (per vertex).
  std::vector<double> causal_weights_;
  std::vector<RotationSystem> rotation_;
  // Each counter on a cache line of its own: one thread writes it, the
  // other polls it.
  alignas(64) std::atomic<uint64_t> coded_progress_{0};  // vertices of a frame coded
  alignas(64) std::atomic<uint64_t> prepared_{0};        // vertices of a frame ready to code
  // Set by the destructor, and by a committed coding stopped by bad input
  // (the frame the second thread follows will never be finished).
  alignas(64) std::atomic<bool> stop_{false};
  // Requests to the second thread; without one, follow_frame runs in place
  // once the frame is coded.
  std::mutex mutex_;
  std::condition_variable wake_;
  uint32_t requested_ = 0;  // follow_frame(0 .. requested_ - 1) asked for
  bool failed_ = false;
  std::thread follower_;
};

template <class Decide>
bool PositionPredictor::code_frame(const PredictorParams& params, Decide&& decide, std::vector<int32_t>* out,
                                   bool commit) {
  if (failed_) return false;
  const size_t n = tr_.size();
  const uint32_t t = frames_;
  // Frames before 0 read as frame 0.
  const uint32_t t1 = t - 1, t2 = t >= 2 ? t - 2 : 0, t3 = t >= 3 ? t - 3 : 0;
  const std::vector<int32_t>& s1 = states(t1);
  const std::vector<int32_t>& s2 = states(t2);
  const std::vector<int32_t>& s3 = states(t3);
  std::vector<int32_t>& s0 = coded_[t & 1];
  std::vector<int32_t>& values = values_[t & 1];
  std::vector<int32_t>& x0 = *out;
  x0.resize(3 * n);
  const std::vector<int64_t>& c1 = causal_sums(t1);
  const std::vector<int64_t>& c2 = causal_sums(t2);
  const std::vector<int64_t>& c3 = causal_sums(t3);
  const std::vector<int64_t>& r1 = ring_sums(t1);
  const std::vector<int64_t>& r2 = ring_sums(t2);
  const std::vector<int64_t>& r3 = ring_sums(t3);
  const int32_t half = 1 << (kStateShift - 1);
  if (commit) request_follow(t);
  size_t prepared = 0;
  for (size_t i = 0; i < n; ++i) {
    // Frame t-1's refined states and sums, and frame t's prepared data, of
    // vertex i and those before it.
    if (i >= prepared) prepared = wait_for(prepared_, t, i + 1);
    const uint32_t cb = tr_.causal_begin[i], ce = tr_.causal_begin[i + 1];
    const size_t v = 3 * i;
    int64_t sum_now[3] = {0, 0, 0}, sum_act[3] = {0, 0, 0};
    for (uint32_t e = cb; e < ce; ++e) {
      const size_t u = 3 * size_t(tr_.causal[e]);
      for (int c = 0; c < 3; ++c) {
        sum_now[c] += s0[u + c];
        const int32_t r = residual_cur_[u + c];
        sum_act[c] += r < 0 ? -r : r;
      }
    }
    const uint32_t k = ce - cb, ka = tr_.all_begin[i + 1] - tr_.all_begin[i];
    const int64_t rk = k ? reciprocal(k) : 0, rka = ka ? reciprocal(ka) : 0;
    const uint32_t pb = tr_.para_begin[i], pe = tr_.para_begin[i + 1];
    const int64_t rp = pe > pb ? reciprocal(pe - pb) : 0;
    int64_t para_sum[3] = {0, 0, 0};
    for (uint32_t q = pb; q < pe; ++q) {
      const uint32_t* abo = &tr_.para[3 * size_t(q)];
      const size_t a = 3 * size_t(abo[0]), b = 3 * size_t(abo[1]), o = 3 * size_t(abo[2]);
      for (int c = 0; c < 3; ++c)
        para_sum[c] += (int64_t(s0[a + c]) - s1[a + c]) + (int64_t(s0[b + c]) - s1[b + c]) - (int64_t(s0[o + c]) - s1[o + c]);
    }
    int64_t rotation[3] = {0, 0, 0}, affine[3] = {0, 0, 0};
    if (k) {
      rotation_feature(rotation_[i], &tr_.causal[cb], k, s1.data(), s0.data(), sum_now, &s1[v], rotation);
      apply_causal_affine(&causal_weights_[cb], &tr_.causal[cb], k, s1.data(), s0.data(), affine);
    }
    int32_t previous_coordinate_residual = 0;
    for (int c = 0; c < 3; ++c) {
      Prediction p;
      const int64_t own1 = s1[v + c] - s2[v + c], own2 = s2[v + c] - s3[v + c];
      p.features[0] = k ? mean_of(sum_now[c] - c1[v + c], rk) : own1;
      p.features[1] = own1;
      p.features[2] = k ? mean_of(c1[v + c] - c2[v + c], rk) : own1;
      p.features[3] = own2;
      p.features[4] = k ? mean_of(c2[v + c] - c3[v + c], rk) : own2;
      p.features[5] = ka ? mean_of(r1[v + c] - r2[v + c], rka) : own1;
      p.features[6] = ka ? mean_of(r2[v + c] - r3[v + c], rka) : own2;
      p.features[7] = rotation[c];
      p.features[8] = pe > pb ? mean_of(para_sum[c], rp) : p.features[0];
      p.features[9] = k ? affine[c] : own1;
      int64_t acc = 0;
      for (int j = 0; j < kFeatures; ++j) acc += params.weights[c][j] * p.features[j];
      p.base = s1[v + c];
      p.value = p.base + ((acc + (int64_t(1) << (kWeightShift - 1))) >> kWeightShift);
      const int64_t rounded = (p.value + half) >> kStateShift;
      p.rounded = static_cast<int32_t>(rounded);
      // `rounded` is negative when the prediction falls below the grid: scale
      // by multiplying (a left shift of a negative value is undefined).
      p.fraction = static_cast<int>((p.value + half - rounded * (int64_t(1) << kStateShift)) >> (kStateShift - 3));
      const int32_t rprev = residual_prev_[v + c];
      const uint32_t activity4 = static_cast<uint32_t>(
          (k ? mean_of(4 * sum_act[c], rk) : 0) + 2 * int64_t(rprev < 0 ? -rprev : rprev) +
          2 * int64_t(previous_coordinate_residual < 0 ? -previous_coordinate_residual : previous_coordinate_residual));
      p.activity = activity_context(activity4);
      const int32_t x = decide(i, c, p);
      if (x == INT32_MIN) {
        // The frame the second thread follows will not be finished.
        if (commit) {
          failed_ = true;
          stop_.store(true);
        }
        return false;
      }
      x0[v + c] = x;
      values[v + c] = x;
      const int32_t r = x - p.rounded;
      residual_cur_[v + c] = r;
      previous_coordinate_residual = r;
      const int64_t centre = int64_t(x) * (1 << kStateShift);
      const int64_t lo = centre - half + params.state_margin, hi = centre + half - params.state_margin;
      s0[v + c] = static_cast<int32_t>(p.value < lo ? lo : p.value > hi ? hi : p.value);
    }
    if (commit && (i % kPublishEvery == kPublishEvery - 1 || i + 1 == n))
      coded_progress_.store(progress(t, i + 1), std::memory_order_release);
  }
  if (commit) {
    residual_prev_.swap(residual_cur_);
    if (!follower_.joinable()) follow_frame(t);
    ++frames_;
  }
  return true;
}

}  // namespace ultron::codec
