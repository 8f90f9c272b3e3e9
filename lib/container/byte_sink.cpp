// Sinks for the writer: a file descriptor (file, pipe, socket) or memory.
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>

#include "ultron/container.h"

namespace ultron {

FdByteSink::~FdByteSink() {
  if (owns_ && fd_ >= 0) ::close(fd_);
}

Status FdByteSink::write(const uint8_t* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) {
        // A non-blocking socket: wait until it drains rather than drop bytes.
        pollfd p{fd_, POLLOUT, 0};
        if (::poll(&p, 1, -1) < 0 && errno != EINTR) return io_error("cannot write " + name_);
        continue;
      }
      return io_error("cannot write " + name_);
    }
    data += n;
    size -= static_cast<size_t>(n);
  }
  return ok_status();
}

// Every write() already reached the operating system: there is no user-space
// buffer, so a tailing reader sees each segment as soon as it is written.
Status FdByteSink::flush() { return ok_status(); }

Result<std::unique_ptr<FdByteSink>> create_file_sink(const std::string& path) {
  errno = 0;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return io_error("cannot create " + path);
  return std::make_unique<FdByteSink>(fd, path, true);
}

}  // namespace ultron
