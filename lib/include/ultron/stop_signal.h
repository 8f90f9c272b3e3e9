// A one-way "stop now" request that blocking waits can observe. A signal
// handler may raise it (request() is async-signal-safe); a thread blocked on a
// pipe, a socket or an event loop sees it because fd() becomes readable, so
// Ctrl-C is noticed even while no byte arrives.
#pragma once

#include <atomic>

#include "ultron/status.h"

namespace ultron {

class StopSignal {
 public:
  StopSignal();
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  // Async-signal-safe: an atomic store and one write() to a pipe.
  void request();
  bool requested() const { return requested_.load(std::memory_order_acquire); }
  // Readable (POLLIN) once requested, and stays so: add it to a poll() set
  // (-1 if the process was out of descriptors; poll() ignores it).
  int fd() const { return fds_[0]; }
  // kCancelled naming what was interrupted.
  static Status cancelled(const std::string& what);

 private:
  std::atomic<bool> requested_{false};
  int fds_[2] = {-1, -1};
};

}  // namespace ultron
