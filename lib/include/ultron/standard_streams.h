// A process started with stdin, stdout or stderr closed (`cmd 0<&-`) hands
// the next descriptor it opens the closed number: the stop signal's pipe
// became "stdin" and `-i -` waited on it for good (QA), and an output file or
// a client's socket would take the place of stderr. Tools call this first.
#pragma once

namespace ultron {

// Opens /dev/null, read-only, on each of descriptors 0-2 that is closed:
// reading a closed stdin then ends at once, writing to a closed stdout or
// stderr fails as it did (EBADF), and nothing else can take their numbers.
void occupy_closed_standard_streams();

}  // namespace ultron
