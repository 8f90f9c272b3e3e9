#include "socket_address.h"

#include <uv.h>

namespace ultron::server {

std::string address_text(const sockaddr_storage& address) {
  char ip[64] = "?";
  if (address.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&address);
    uv_ip6_name(a, ip, sizeof ip);
    return std::string("[") + ip + "]:" + std::to_string(ntohs(a->sin6_port));
  }
  const auto* a = reinterpret_cast<const sockaddr_in*>(&address);
  uv_ip4_name(a, ip, sizeof ip);
  return std::string(ip) + ":" + std::to_string(ntohs(a->sin_port));
}

}  // namespace ultron::server
