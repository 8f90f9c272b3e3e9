// Plain POSIX sockets on 127.0.0.1 for the other end of the tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ultron::test {

// A listening socket on 127.0.0.1 and a free port (the system's choice).
struct Listener {
  int fd = -1;
  uint16_t port = 0;
  Listener();
  ~Listener();
  int accept_one() const;  // blocks
};

int connect_loopback(uint16_t port);  // -1 on failure
bool send_all(int fd, const uint8_t* data, size_t size);
std::vector<uint8_t> receive_all(int fd);  // until the peer closes
std::vector<uint8_t> pattern_bytes(size_t n, uint32_t seed);

}  // namespace ultron::test
