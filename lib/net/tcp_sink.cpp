// The .ult stream pushed to a listener: a plain blocking socket behind an
// FdByteSink. Blocking is the back-pressure: while the listener does not read,
// the encoder waits, its frame queue fills, and the producer is slowed down.
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "ultron/net.h"

namespace ultron {

Result<std::unique_ptr<ByteSink>> connect_tcp_sink(const TcpEndpoint& endpoint) {
  if (endpoint.port == 0) return invalid_argument(endpoint.url + ": an output needs a port to connect to");
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(endpoint.port);
  if (const int r = ::getaddrinfo(endpoint.host.c_str(), port.c_str(), &hints, &found); r != 0)
    // gai_strerror says it all; errno is not getaddrinfo's answer.
    return Status(ErrorCode::kIoError, endpoint.url + ": cannot resolve " + endpoint.host + ": " + gai_strerror(r));
  int fd = -1;
  int last_errno = 0;
  for (addrinfo* a = found; a && fd < 0; a = a->ai_next) {
    fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      last_errno = errno;
      continue;
    }
    int r;
    do r = ::connect(fd, a->ai_addr, a->ai_addrlen);
    while (r != 0 && errno == EINTR);
    if (r != 0) {
      last_errno = errno;
      ::close(fd);
      fd = -1;
    }
  }
  ::freeaddrinfo(found);
  if (fd < 0) {
    errno = last_errno;
    return io_error(endpoint.url + ": cannot connect");
  }
  // Segments are written whole and flushed at once: no reason to wait for more.
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return std::unique_ptr<ByteSink>(std::make_unique<FdByteSink>(fd, endpoint.url, true));
}

}  // namespace ultron
