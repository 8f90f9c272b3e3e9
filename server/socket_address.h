// A socket address as the log and the start line print it.
#pragma once

#include <sys/socket.h>

#include <string>

namespace ultron::server {

// "127.0.0.1:8080" or "[::1]:8080".
std::string address_text(const sockaddr_storage& address);

}  // namespace ultron::server
