// The online key-frame state machine (design.md §1): on each frame it either
// appends the frame to the open segment or closes the segment and starts a new
// one with this frame as key. Pure: it decides from facts the caller measured,
// so every rule is unit-testable, and it records why.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace ultron {

struct MachineOptions {
  uint32_t max_segment_frames = 30;           // seek granularity and latency bound
  std::optional<double> max_segment_seconds;  // alternative bound, on frame times
  // Tracked frames (replaced by the deformed key frame) are accepted when
  // their distortion is at most this; without a tolerance only frames with
  // the key's connectivity join.
  std::optional<double> tolerance;
  // With a tolerance, frames that carry colours (as the key does) are also
  // held to this colour RMS over 255 (ultron eval's colour error); none:
  // colours are not measured against a bound.
  std::optional<double> color_tolerance;
};

// What a tracker measured of a deformed or simplified key against a frame.
struct Distortion {
  double geometry = 0;          // in the units of MachineOptions::tolerance (+inf: ill-behaved)
  std::optional<double> color;  // in those of color_tolerance, when both meshes carry colours
};

// Both terms within their tolerances (a colour term only counts when both
// it and its tolerance are there).
bool within_tolerance(const MachineOptions& options, const Distortion& d);

// What the caller knows about the frame relative to the open segment's key.
struct FrameFacts {
  double time_seconds = 0;
  bool same_connectivity = false;  // same vertex count and triangle list as the key
  bool compatible = true;          // same attribute layout (and UVs) as the key
  bool on_grid = true;             // inside the open segment's quantization grid
  // The registered key frame's distortion against this frame (same units as
  // the tolerance), when the caller tracked it.
  std::optional<double> distortion;
  std::optional<double> color_distortion;  // with it, when both carry colours
};

enum class FrameRole { kKey, kSameConnectivity, kTracked };

struct Decision {
  FrameRole role = FrameRole::kKey;
  bool closes_previous = false;  // a segment was open and ends before this frame
  std::string reason;
};

class KeyframeMachine {
 public:
  explicit KeyframeMachine(MachineOptions options) : options_(options) {}

  // Would a frame at `time_seconds` still fit in the open segment? (The
  // caller skips tracking when not.)
  bool has_room(double time_seconds) const;
  Decision on_frame(const FrameFacts& facts);
  // End of stream: closes the open segment, if any.
  bool finish();

  bool open() const { return open_length_ > 0; }
  uint32_t open_length() const { return open_length_; }
  const MachineOptions& options() const { return options_; }

 private:
  MachineOptions options_;
  uint32_t open_length_ = 0;
  double segment_start_ = 0;
  uint64_t frames_seen_ = 0;
  uint32_t closed_length_ = 0;  // of the segment finish() closed last
};

const char* role_name(FrameRole role);

}  // namespace ultron
