#include "stop_on_signals.h"

#include <csignal>
#include <ctime>

namespace ultron::cli {
namespace {

StopSignal* g_stop = nullptr;
volatile std::sig_atomic_t g_signals = 0;
timespec g_first{};  // when the first signal came

// A signal this soon after the first is the same request delivered twice, not
// a user's second Ctrl-C: GNU timeout (and other supervisors) relay a signal
// to the process and then to its whole group, microseconds apart (QA: the
// encoder under `timeout` died at once and lost its open segment).
constexpr double kSameRequestSeconds = 1.0;

// Async-signal-safe only: request() is a store and a write(); signal(),
// raise() and clock_gettime() are on the POSIX list.
void on_signal(int sig) {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  if (g_signals > 0) {
    const double since = double(now.tv_sec - g_first.tv_sec) + 1e-9 * double(now.tv_nsec - g_first.tv_nsec);
    if (since < kSameRequestSeconds) return;
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  // The time first: another signal arriving in between sees no signal yet
  // and only requests the stop again.
  g_first = now;
  g_signals = 1;
  g_stop->request();
}

}  // namespace

StopSignal& stop_on_signals() {
  static StopSignal stop;
  if (!g_stop) {
    g_stop = &stop;
    struct sigaction action {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    // Blocking waits watch stop.fd(), so restarting interrupted calls is safe
    // and keeps EINTR out of the rest of the program.
    action.sa_flags = SA_RESTART;
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
  }
  return stop;
}

bool stopped_by_signal() { return g_signals > 0; }

}  // namespace ultron::cli
