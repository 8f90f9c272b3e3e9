#include "ultron/keyframe_machine.h"

#include <cmath>
#include <cstdio>

namespace ultron {

const char* role_name(FrameRole role) {
  switch (role) {
    case FrameRole::kKey: return "key";
    case FrameRole::kSameConnectivity: return "same";
    case FrameRole::kTracked: return "tracked";
  }
  return "?";
}

bool within_tolerance(const MachineOptions& options, const Distortion& d) {
  if (!options.tolerance || !(d.geometry <= *options.tolerance)) return false;
  return !d.color || !options.color_tolerance || *d.color <= *options.color_tolerance;
}

bool KeyframeMachine::has_room(double time_seconds) const {
  if (open_length_ == 0) return false;
  if (open_length_ >= options_.max_segment_frames) return false;
  // A segment lasts from its first frame's time to its last one's, so a
  // frame fits while it is less than the bound after the first frame.
  if (options_.max_segment_seconds && time_seconds - segment_start_ >= *options_.max_segment_seconds) return false;
  return true;
}

Decision KeyframeMachine::on_frame(const FrameFacts& facts) {
  Decision d;
  d.closes_previous = open_length_ > 0;
  char buf[160];
  if (open_length_ == 0 && frames_seen_ == 0) {
    d.reason = "first frame";
  } else if (open_length_ == 0) {
    // The previous segment was closed when its last frame came (QA: the
    // next key was logged as the "first frame").
    if (closed_length_ >= options_.max_segment_frames) {
      std::snprintf(buf, sizeof buf, "the previous segment was full (%u frames)", options_.max_segment_frames);
    } else if (options_.max_segment_seconds) {
      std::snprintf(buf, sizeof buf, "the previous segment was closed at its duration (%.3f s) or when the input went quiet",
                    *options_.max_segment_seconds);
    } else {
      std::snprintf(buf, sizeof buf, "the previous segment was closed");
    }
    d.reason = buf;
  } else if (open_length_ >= options_.max_segment_frames) {
    std::snprintf(buf, sizeof buf, "segment full (%u frames)", options_.max_segment_frames);
    d.reason = buf;
  } else if (!has_room(facts.time_seconds)) {
    std::snprintf(buf, sizeof buf, "segment duration reached (%.3f s)", *options_.max_segment_seconds);
    d.reason = buf;
  } else if (!facts.compatible) {
    d.reason = "attributes differ from the key frame (normals or colours, or texture coordinates, which are the key's for its whole segment)";
  } else if (!facts.on_grid) {
    d.reason = "off the segment's quantization grid (outside it, or too small for its step)";
  } else if (facts.same_connectivity) {
    d.role = FrameRole::kSameConnectivity;
    d.closes_previous = false;
    d.reason = "same connectivity as the key frame";
  } else if (!options_.tolerance) {
    d.reason = "connectivity changed";
  } else if (!facts.distortion) {
    d.reason = "connectivity changed and the frame was not tracked";
  } else if (within_tolerance(options_, Distortion{*facts.distortion, facts.color_distortion})) {
    d.role = FrameRole::kTracked;
    d.closes_previous = false;
    std::snprintf(buf, sizeof buf, "tracked: distortion %.6g within tolerance %.6g", *facts.distortion,
                  *options_.tolerance);
    d.reason = buf;
    if (facts.color_distortion && options_.color_tolerance) {
      std::snprintf(buf, sizeof buf, ", colour %.6g within %.6g", *facts.color_distortion, *options_.color_tolerance);
      d.reason += buf;
    }
  } else if (!std::isfinite(*facts.distortion)) {
    d.reason = "the deformation folded or collapsed more triangles than allowed";
  } else if (*facts.distortion <= *options_.tolerance) {
    std::snprintf(buf, sizeof buf, "colour distortion %.6g over colour tolerance %.6g (distortion %.6g within %.6g)",
                  *facts.color_distortion, *options_.color_tolerance, *facts.distortion, *options_.tolerance);
    d.reason = buf;
  } else {
    std::snprintf(buf, sizeof buf, "distortion %.6g over tolerance %.6g", *facts.distortion, *options_.tolerance);
    d.reason = buf;
  }
  ++frames_seen_;
  if (d.role == FrameRole::kKey) {
    open_length_ = 1;
    segment_start_ = facts.time_seconds;
  } else {
    ++open_length_;
  }
  return d;
}

bool KeyframeMachine::finish() {
  const bool was_open = open_length_ > 0;
  if (was_open) closed_length_ = open_length_;
  open_length_ = 0;
  return was_open;
}

}  // namespace ultron
