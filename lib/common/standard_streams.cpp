#include "ultron/standard_streams.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

namespace ultron {

void occupy_closed_standard_streams() {
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    // open() returns the lowest free descriptor: this one, as the lower
    // ones are open by now. Read-only for all three: a closed stdin reads
    // nothing, and writing to a closed stdout still fails (EBADF), as an
    // answer that cannot be written must.
    const int opened = ::open("/dev/null", O_RDONLY);
    if (opened >= 0 && opened != fd) ::close(opened);
  }
}

}  // namespace ultron
