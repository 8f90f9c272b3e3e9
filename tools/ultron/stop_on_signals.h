// Ctrl-C and SIGTERM ask a command to stop cleanly (the encoder closes its
// open segment and finalizes the file); a second one ends the process the
// usual way, for when the clean stop itself cannot finish (a consumer that
// never reads).
#pragma once

#include "ultron/stop_signal.h"

namespace ultron::cli {

// Installs the handlers (once) and returns the signal they raise.
StopSignal& stop_on_signals();
// A signal (not the program itself) asked to stop.
bool stopped_by_signal();

}  // namespace ultron::cli
