#include "stop_on_signals.h"

#include <csignal>

namespace ultron::cli {
namespace {

StopSignal* g_stop = nullptr;
volatile std::sig_atomic_t g_signals = 0;

// Async-signal-safe only: request() is a store and a write(); signal() and
// raise() are on the POSIX list.
void on_signal(int sig) {
  if (g_signals++ > 0) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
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
