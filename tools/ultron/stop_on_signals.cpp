#include "stop_on_signals.h"

#include <atomic>
#include <csignal>
#include <cstdint>
#include <ctime>

namespace ultron::cli {
namespace {

StopSignal* g_stop = nullptr;
// Lock-free atomics (async-signal-safe): the encoder's worker threads may run
// a handler too, and a plain store of the first time could be seen after the
// count by another thread's handler (review).
std::atomic<int> g_signals{0};
std::atomic<int64_t> g_first_ns{0};  // when the first signal came; 0 until it is stored
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<int64_t>::is_always_lock_free);

// A signal this soon after the first is the same request delivered twice, not
// a user's second Ctrl-C: GNU timeout (and other supervisors) relay a signal
// to the process and then to its whole group, microseconds apart (QA: the
// encoder under `timeout` died at once and lost its open segment).
constexpr int64_t kSameRequestNs = 1000000000;

// Async-signal-safe only: request() is a store and a write(); signal(),
// raise() and clock_gettime() are on the POSIX list.
void on_signal(int sig) {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  const int64_t now_ns = int64_t(now.tv_sec) * 1000000000 + now.tv_nsec;
  int none = 0;
  if (g_signals.compare_exchange_strong(none, 1)) {
    g_first_ns.store(now_ns);
    g_stop->request();
    return;
  }
  g_signals.fetch_add(1);
  const int64_t first = g_first_ns.load();
  // The first handler has not stored its time yet: the same moment.
  if (first == 0 || now_ns - first < kSameRequestNs) return;
  std::signal(sig, SIG_DFL);
  std::raise(sig);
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

bool stopped_by_signal() { return g_signals.load() > 0; }

}  // namespace ultron::cli
