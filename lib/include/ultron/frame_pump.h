// Reads frames on a thread of its own while the caller encodes them, through
// a bounded queue: a live producer's frames are parsed (and time-stamped) as
// they arrive, and memory stays bounded whatever the producer does. When the
// queue is full the reader either waits (kBlock: the producer is slowed down
// through the pipe or the socket) or drops the new frame (kDrop: counted).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>

#include "ultron/frame_source.h"
#include "ultron/stop_signal.h"

namespace ultron {

enum class OverflowPolicy { kBlock, kDrop };

struct FramePumpOptions {
  size_t queue_frames = 4;  // at least 1
  OverflowPolicy overflow = OverflowPolicy::kBlock;
  // Called on the reading thread after each dropped frame with the total so far.
  std::function<void(uint64_t dropped)> on_drop;
};

struct PumpedFrame {
  Frame frame;
  uint64_t sequence = 0;  // position in the input, dropped frames included
  std::chrono::steady_clock::time_point arrival;  // when its last byte had been parsed
};

class FramePump {
 public:
  // Starts reading at once. `stop` ends the reading: raised by a signal
  // handler, or by the pump itself when it is destroyed early (the source's
  // blocking reads must watch it, see FdByteSource), so the thread always joins.
  FramePump(std::unique_ptr<FrameSource> source, FramePumpOptions options, StopSignal& stop);
  ~FramePump();
  FramePump(const FramePump&) = delete;
  FramePump& operator=(const FramePump&) = delete;

  enum class Wait { kFrame, kEnd, kTimeout };
  // The next frame in input order, waiting until `deadline` at most. kEnd
  // comes after every queued frame: the input ended or failed (end_status()).
  Wait next(PumpedFrame* out, std::chrono::steady_clock::time_point deadline);
  Wait next(PumpedFrame* out) { return next(out, std::chrono::steady_clock::time_point::max()); }

  // After kEnd: ok for a clean end, kCancelled when stopped, else why the
  // input failed (the frames before it were all delivered).
  Status end_status() const;
  uint64_t frames_read() const;  // dropped ones included
  uint64_t dropped() const;
  size_t most_queued() const;    // the queue's high-water mark
  std::string describe() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ultron
