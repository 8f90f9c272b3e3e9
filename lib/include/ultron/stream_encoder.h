// The encoder side of a stream: frames in, self-contained segments out to a
// .ult writer the moment each closes. Holds only the open segment, so memory
// is bounded by --max-segment whatever the stream's length.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "ultron/codec.h"
#include "ultron/container.h"
#include "ultron/keyframe_machine.h"
#include "ultron/mesh.h"

namespace ultron {

// Deforms the open segment's key frame onto new frames (lib/tracking).
class FrameTracker {
 public:
  virtual ~FrameTracker() = default;
  // A new segment starts with `key` (the frame given to the encoder, or its
  // simplification with StreamEncoderOptions::key_error); `frame_vertices`
  // is the vertex count of that frame, the key's own when it is whole.
  virtual void start_segment(const Mesh& key, size_t frame_vertices) = 0;
  struct Tracked {
    Mesh deformed;       // the key frame's connectivity, moved onto the target
    double distortion;   // in the units of MachineOptions::tolerance; infinite when
                         // the deformation folds or collapses more triangles than allowed
    int iterations = 0;
    std::optional<double> color_distortion;  // MachineOptions::color_tolerance's units, when both carry colours
  };
  virtual Result<Tracked> track(const Mesh& target) = 0;
  // `target` where the key's vertices are known without registration (a
  // frame of the connectivity a simplified key came from, on the kept
  // vertices: `known`, the key's triangles): measured as track() measures,
  // and followed as the key's motion.
  virtual Result<Tracked> measure(const Mesh& target, Mesh known) = 0;
  // The key as started, measured the same way against `frame`, the frame it
  // was simplified from (`kept`: per key vertex, its vertex in `frame`); the
  // tracker's motion stays as it was.
  virtual Result<Distortion> key_distortion(const Mesh& frame, const std::vector<uint32_t>& kept) = 0;
};

struct StreamEncoderOptions {
  CodecOptions codec;
  MachineOptions machine;
  std::string metadata_json;  // written as a metadata chunk when not empty
  // Key frames simplified onto their own vertices while meshoptimizer's error
  // estimate stays within this distance relative to the bounding-box
  // diagonal (key_simplification.h), and less while the key measures over
  // the tolerance; 0 keeps them whole. Needs tracking (a tracker and
  // machine.tolerance): frames of the key's input connectivity are measured
  // on the kept vertices like tracked ones. (`ultron encode --key-error
  // auto`, its default, passes half the tolerance.)
  double key_error = 0;
  // The time between frames when known (--fps). With a seconds bound, a
  // segment is closed as soon as the next frame could not join it, not when
  // that frame arrives; without it the last interval seen is the guess.
  std::optional<double> frame_interval_seconds;
};

// The largest --key-error: at 0.1 of the diagonal the sample's key kept 4 of
// its 4564 vertices; past a few percent a key is no longer the frame's surface.
constexpr double kMaxKeyError = 0.05;
// `ultron encode --color-tolerance auto`: a colour RMS of 30 dB (8.1 of
// 255) under the peak.
constexpr double kDefaultColorTolerance = 0.031622776601683794;
// Frame times beyond this many seconds either way (about 31 years) are
// refused: their ticks would not fit the container's 64-bit timestamps.
constexpr double kMaxFrameSeconds = 1e9;

// One line of --log-decisions.
struct DecisionRecord {
  uint64_t frame = 0;
  uint64_t segment = 0;
  FrameRole role = FrameRole::kKey;
  std::string reason;
  std::optional<double> distortion;
  std::optional<double> color_distortion;
  int registration_iterations = 0;
  // Spent in add_frame for this frame: tracking and coding (a segment's
  // flush counts on the frame that closes it; a key's Draco coding runs beside
  // the next frame's tracking and counts on the frame that waits for it).
  double milliseconds = 0;
};

// Reported when a segment's bytes have been written and flushed.
struct SegmentWritten {
  uint64_t number = 0;
  uint64_t first_frame = 0;
  uint32_t frames = 0;
  size_t bytes = 0;
  SegmentStats stats;
  double encode_milliseconds = 0;
};

struct EncoderTotals {
  uint64_t frames = 0;
  uint64_t segments = 0;
  uint64_t key_frames = 0;
  uint64_t tracked_frames = 0;
  uint64_t input_vertices = 0;  // sum over the input frames (for bits/vertex/frame)
  uint64_t input_bytes_estimate = 0;  // as binary PLY, for the ratio vs input
  uint64_t bytes_written = 0;
};

class StreamEncoder {
 public:
  // Writes the stream header (and metadata) at once: a reader sees a valid
  // .ult before the first segment closes.
  static Result<std::unique_ptr<StreamEncoder>> create(ByteSink& sink, const StreamEncoderOptions& options,
                                                       FrameTracker* tracker = nullptr);
  ~StreamEncoder();

  // Adds a frame (time in seconds; times are kept non-decreasing). A frame
  // that is not a valid mesh, or could not be coded as a key frame
  // (check_key_frame), is refused with the reason, the stream is left as it
  // was: later frames are taken, and finish() still writes everything before.
  Status add_frame(const Mesh& mesh, double time_seconds);
  // Closes the open segment now and writes it (a live source went quiet for
  // longer than the segment's time bound); the next frame starts a new one.
  Status close_segment();
  // Closes the open segment and writes the index and footer. Asked again, it
  // returns what it returned the first time. A StreamEncoder destroyed without
  // finish() writes nothing more: the open segment is lost and the stream has
  // no footer (readers still read every segment written before).
  Status finish();
  // Frames in the open segment (0: none open).
  size_t open_frames() const;
  // Waits for the open segment's key frame, coded on another core since the
  // add_frame that made it a key, and returns that coding's error: Draco
  // itself failed, on a frame check_key_frame let through. The stream then
  // stops there: its segment is dropped, every later add_frame returns that
  // error again, and finish() writes the index and footer of what was
  // written before it (and returns ok: those bytes are a complete stream).
  Status wait_for_key_frame();

  void on_decision(std::function<void(const DecisionRecord&)> callback);
  void on_segment(std::function<void(const SegmentWritten&)> callback);
  const EncoderTotals& totals() const;

 private:
  StreamEncoder();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ultron
