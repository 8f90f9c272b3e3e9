// Waiting for live files to grow: one poll timer for the whole server, one
// fstat per watched file per tick (however many responses wait on it), and a
// wake-up for every response waiting on a file that changed. Waiters are
// also woken about once a second regardless, so a stalled writer's readers
// notice the live timeout.
#pragma once

#include <uv.h>

#include <memory>
#include <unordered_map>
#include <vector>

#include "served_file.h"

namespace ultron::server {

class LiveWaiter {
 public:
  virtual void on_file_changed() = 0;

 protected:
  ~LiveWaiter() = default;
};

class LiveTail {
 public:
  LiveTail(uv_loop_t* loop, double poll_interval_s);
  LiveTail(const LiveTail&) = delete;
  LiveTail& operator=(const LiveTail&) = delete;

  // Wakes `w` once, at the next change of `file` (or the next periodic tick).
  void wait(const std::shared_ptr<ServedFile>& file, LiveWaiter* w);
  void cancel(LiveWaiter* w);
  // Wakes every waiter now (shutdown: live bodies end).
  void wake_all();
  size_t waiting() const { return waiting_.size(); }
  // Closes the timer; the object must outlive the close callback (it lives as long as the loop).
  void close();

 private:
  struct Watch {
    std::shared_ptr<ServedFile> file;
    FileStat seen;
    uint64_t last_wake_ms = 0;
    std::vector<LiveWaiter*> waiters;
  };
  static void on_tick(uv_timer_t* t);
  void tick();
  void wake(std::vector<LiveWaiter*> list);

  uv_loop_t* loop_;
  uv_timer_t timer_;
  uint64_t interval_ms_;
  bool running_ = false;
  std::unordered_map<ServedFile*, Watch> watches_;
  std::unordered_map<LiveWaiter*, ServedFile*> waiting_;
};

}  // namespace ultron::server
