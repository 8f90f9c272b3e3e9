// One address for a host and port, as listening and connecting with libuv
// take it (the server's --listen, tcp:// and tcp-connect:// of the encoder).
#include <netdb.h>
#include <sys/socket.h>

#include <cstring>

#include "ultron/net.h"

namespace ultron {

Result<sockaddr_storage> resolve_tcp_address(const std::string& host, uint16_t port, bool passive) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  if (passive) hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  if (const int r = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &found); r != 0)
    // gai_strerror says it all; errno is not getaddrinfo's answer.
    return Status(ErrorCode::kIoError, "cannot resolve " + host + ": " + gai_strerror(r));
  // IPv4 first: "localhost" then means the address most producers and
  // clients use.
  const addrinfo* chosen = found;
  for (const addrinfo* a = found; a; a = a->ai_next) {
    if (a->ai_family == AF_INET) {
      chosen = a;
      break;
    }
  }
  sockaddr_storage address{};
  std::memcpy(&address, chosen->ai_addr, chosen->ai_addrlen);
  ::freeaddrinfo(found);
  return address;
}

}  // namespace ultron
