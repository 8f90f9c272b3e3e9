// Tracking a key frame through frames of another connectivity (the Ultron
// method, steps 1-3): predict the key's vertices forward with their velocity
// and acceleration, register the key frame (as deformed so far) onto the new
// frame through an embedded deformation graph, project the result onto the
// frame's surface where that is safe, check the deformation is well behaved,
// and measure it against the frame with ultron eval's symmetric metric.
#pragma once

#include <memory>

#include "ultron/stream_encoder.h"

namespace ultron {

struct TrackerOptions {
  // Deformation graph size: one node per this many key vertices (bounded).
  size_t vertices_per_node = 50;
  size_t min_nodes = 24, max_nodes = 600;
  // Gauss-Newton iterations (closest points each) and the stiffness of the
  // deformation (smoothness weight against the data term) from the first
  // iteration to the last. Measured on vlasic-samba-remeshed at --tolerance
  // 0.0003 (with frame_pairs): 6 iterations down to 0.3 keep 16 of 60 frames
  // as keys (756476 bytes), 12 down to 0.05 keep 10 (612963 bytes); fast
  // limbs need the longer, softer schedule.
  int iterations = 12;
  double stiffness_start = 20, stiffness_end = 0.05;
  // Key vertices (and as many frame vertices) in the data term, evenly
  // strided. Measured on the six varying captures at --tolerance 0.0003 and
  // 0.00025 (bench/compare.sh's sequences): 2000 -> 4000 made no sequence
  // worse at either and took key frames off at 0.0003 (tvm-basketball 6 ->
  // 5, vlasic-samba-remeshed 10 -> 7) and 0.00025 (tvm-dancer 6 -> 5), for
  // about 12-16% more tracking time; 1400, 2500, 3000 and 5000 each made a
  // sequence worse at one of the two (a key frame more, or moved later at
  // 0.7-0.8 dB less), and so did 10 Gauss-Newton iterations with 4000.
  size_t max_samples = 4000;
  double reject_spacings = 3;   // pairs farther than this many node spacings are dropped (first iteration)
  // Weight of the frame-to-key pairs in registration (0: key-to-frame only).
  // A limb that moved farther than the gap to another part loses the key's
  // closest points but not the frame's: at the settings above 14 key frames
  // without them, 10 with them (704495 vs 612963 bytes, same sequence).
  double frame_pairs = 1.0;
  // The metric (ultron eval's, on its samples) is first bounded by walks
  // over the surfaces; a distortion whose bound is over this (relative to
  // the diagonal, as a tolerance) is measured again exactly. A decision
  // against a tolerance needs exactness only over it, so `ultron encode`
  // passes its tolerance; at 0 every distortion is exact (on a 20.7k-vertex
  // tvm-basketball frame exactness costs about 40 ms). Decisions, and so
  // bytes, are the same either way; only logged distortions under it differ.
  double measure_exactly_over = 0;
  bool project = true;          // final per-vertex projection onto the frame
  // After projection, how far each vertex moves towards the frame vertices
  // its triangles are closest to (0: not at all, 1: all the way); measured on
  // vlasic-samba-remeshed frame 1: eval PSNR 67.6 -> 71.8 dB at 0.5.
  double pull_rate = 0.5;
  // Instead of the pull: this many least-squares fits of the deformed key's
  // surface to the frame's, both directions at once (tracking/surface_fit.h;
  // 0: the pull). Measured on vlasic-samba-remeshed (bench/compare.sh, with
  // the 6-iteration registration of before): at --tolerance 0.0003, 1.96x
  // smaller than Draco at 72.55 dB against 1.59x at 72.91 dB with the pull;
  // the fit costs 216 ms per 20k-vertex frame (tracking_bench TrackFrame/2
  // against /0, the fit's searches on both cores).
  int fit_rounds = 2;
  double fit_smoothness = 1.0;  // membrane weight against the mean data term
  // More folded or collapsed triangles than this (share of the key's
  // triangles; folded: facing away from the key normal turned with the
  // registration) and the deformation is refused: the frame becomes a key.
  // The surface fit spends the same budget: within it, it keeps moves that
  // fold triangles, which is how a flap of the key that the frame lacks
  // (fingers or cloth the frame merged) comes to lie on the frame's surface.
  double max_bad_triangles = 0.002;
};

// What MeshTracker::track measured, in addition to FrameTracker::Tracked.
struct TrackingReport {
  double rms = 0;            // symmetric RMS point-to-surface distance (ultron eval's metric and samples)
  double psnr_db = 0;        // with the frame's bounding-box diagonal as peak
  double to_frame_rms = 0;    // the deformed key's samples to the frame's surface (an upper bound after a pull)
  double from_frame_rms = 0;  // the frame's samples to the deformed key's surface
  double registration_rms = 0;
  size_t bad_triangles = 0;
  size_t projected = 0;      // vertices moved onto the frame's surface
  size_t fit_reverted = 0;   // fitted moves undone because they flipped or spoilt a triangle
  size_t graph_nodes = 0;    // of the segment's deformation graph
  // When the key and the frame carry colours: ultron eval's colour RMS
  // (0-255, the worse direction) on the same samples.
  std::optional<double> color_rms;
};

// distortion (FrameTracker::Tracked) = rms / bounding-box diagonal of the
// frame, so a tolerance is a relative distance; +inf when the deformation is
// ill-behaved. color_distortion = color_rms / 255.
class MeshTracker : public FrameTracker {
 public:
  explicit MeshTracker(TrackerOptions options = {});
  ~MeshTracker() override;
  // The deformation graph has as many nodes as `frame_vertices` would give
  // (TrackerOptions::vertices_per_node): a simplified key moves with the
  // freedom of the frame it came from. Against a node per 50 of the
  // simplified key's own vertices, at --tolerance 0.0003 --key-error 0.0002:
  // tvm-collision 30 key frames instead of 32, vlasic-samba-remeshed 8
  // instead of 11, the other four within 0.6% of the bytes.
  void start_segment(const Mesh& key, size_t frame_vertices) override;
  void start_segment(const Mesh& key) { start_segment(key, key.vertex_count()); }
  Result<Tracked> track(const Mesh& target) override;
  Result<Tracked> measure(const Mesh& target, Mesh known) override;
  Result<Distortion> key_distortion(const Mesh& frame, const std::vector<uint32_t>& kept) override;
  const TrackingReport& last_report() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ultron
