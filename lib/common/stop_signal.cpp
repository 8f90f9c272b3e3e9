#include "ultron/stop_signal.h"

#include <fcntl.h>
#include <unistd.h>

namespace ultron {

StopSignal::StopSignal() {
  // Non-blocking both ways: request() from a signal handler must never block,
  // and nobody ever reads the byte, so the read end stays readable for good.
  // Without descriptors fd() is -1, which poll() skips: waits then see the
  // request only through requested(), when they next wake up.
  if (::pipe2(fds_, O_CLOEXEC | O_NONBLOCK) != 0) {
    fds_[0] = fds_[1] = -1;
    return;
  }
  // Never on 0-2: in a process started with stdin closed the pipe had
  // become stdin (QA: `ultron decode -i - 0<&-` waited on it for good).
  for (int& fd : fds_) {
    if (fd > 2) continue;
    const int moved = ::fcntl(fd, F_DUPFD_CLOEXEC, 3);
    ::close(fd);
    fd = moved;
  }
  // Half a pipe is worse than none (a read end that always polls ready, a
  // write end with no reader): out of descriptors, neither.
  if (fds_[0] < 0 || fds_[1] < 0) {
    for (int& fd : fds_) {
      if (fd >= 0) ::close(fd);
      fd = -1;
    }
  }
}

StopSignal::~StopSignal() {
  if (fds_[0] >= 0) ::close(fds_[0]);
  if (fds_[1] >= 0) ::close(fds_[1]);
}

void StopSignal::request() {
  if (requested_.exchange(true, std::memory_order_acq_rel)) return;
  if (fds_[1] < 0) return;
  const char byte = 1;
  ssize_t ignored = ::write(fds_[1], &byte, 1);
  (void)ignored;
}

Status StopSignal::cancelled(const std::string& what) { return Status(ErrorCode::kCancelled, what + ": stopped on request"); }

}  // namespace ultron
