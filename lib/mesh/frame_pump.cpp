#include "ultron/frame_pump.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

namespace ultron {

struct FramePump::Impl {
  std::unique_ptr<FrameSource> source;
  FramePumpOptions options;
  StopSignal& stop;
  std::string description;

  mutable std::mutex mutex;
  std::condition_variable changed;  // a frame or the end was queued, or room was made
  std::deque<PumpedFrame> queue;
  bool ended = false;               // no frame follows those queued
  bool closing = false;             // the consumer went away
  Status end;
  uint64_t read = 0, dropped = 0;
  size_t most = 0;
  std::thread thread;

  Impl(std::unique_ptr<FrameSource> s, FramePumpOptions o, StopSignal& st)
      : source(std::move(s)), options(std::move(o)), stop(st), description(source->describe()) {
    options.queue_frames = std::max<size_t>(1, options.queue_frames);
  }

  void finish(Status status) {
    std::lock_guard<std::mutex> lock(mutex);
    ended = true;
    end = std::move(status);
    changed.notify_all();
  }

  // Queues a frame; false when the consumer has gone.
  bool offer(PumpedFrame&& f) {
    std::unique_lock<std::mutex> lock(mutex);
    if (options.overflow == OverflowPolicy::kBlock) {
      changed.wait(lock, [&] { return closing || queue.size() < options.queue_frames; });
    } else if (!closing && queue.size() >= options.queue_frames) {
      const uint64_t total = ++dropped;
      lock.unlock();
      if (options.on_drop) options.on_drop(total);
      return true;
    }
    if (closing) return false;
    queue.push_back(std::move(f));
    most = std::max(most, queue.size());
    changed.notify_all();
    return true;
  }

  void run() {
    for (;;) {
      if (stop.requested()) return finish(StopSignal::cancelled(description));
      auto frame = source->next();
      if (!frame.ok()) return finish(frame.status());
      if (!*frame) return finish(ok_status());
      PumpedFrame f;
      f.arrival = std::chrono::steady_clock::now();
      f.frame = std::move(**frame);
      {
        std::lock_guard<std::mutex> lock(mutex);
        f.sequence = read++;
      }
      if (!offer(std::move(f))) return finish(StopSignal::cancelled(description));
    }
  }
};

FramePump::FramePump(std::unique_ptr<FrameSource> source, FramePumpOptions options, StopSignal& stop)
    : impl_(std::make_unique<Impl>(std::move(source), std::move(options), stop)) {
  impl_->thread = std::thread([this] { impl_->run(); });
}

FramePump::~FramePump() {
  bool reading;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->closing = true;
    reading = !impl_->ended;
    impl_->changed.notify_all();
  }
  // A reader still inside source->next() (a silent producer) is woken by the
  // stop request; once the input has ended there is nobody to wake.
  if (reading) impl_->stop.request();
  impl_->thread.join();
}

FramePump::Wait FramePump::next(PumpedFrame* out, std::chrono::steady_clock::time_point deadline) {
  Impl& s = *impl_;
  std::unique_lock<std::mutex> lock(s.mutex);
  auto ready = [&] { return !s.queue.empty() || s.ended; };
  if (deadline == std::chrono::steady_clock::time_point::max()) s.changed.wait(lock, ready);
  else if (!s.changed.wait_until(lock, deadline, ready)) return Wait::kTimeout;
  if (s.queue.empty()) return Wait::kEnd;
  *out = std::move(s.queue.front());
  s.queue.pop_front();
  s.changed.notify_all();
  return Wait::kFrame;
}

Status FramePump::end_status() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->end;
}
uint64_t FramePump::frames_read() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->read;
}
uint64_t FramePump::dropped() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->dropped;
}
size_t FramePump::most_queued() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->most;
}
std::string FramePump::describe() const { return impl_->description; }

}  // namespace ultron
