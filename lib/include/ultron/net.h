// TCP for live streams. Frames come in from a producer as a PLY stream
// (TcpByteSource: libuv on a thread of its own, handing bytes over through a
// bounded buffer, so a slow encoder slows the producer down through TCP
// instead of growing memory); a .ult stream goes out to a listener
// (connect_tcp_sink).
#pragma once

#include <sys/socket.h>

#include <cstdint>
#include <memory>
#include <string>

#include "ultron/byte_source.h"
#include "ultron/container.h"
#include "ultron/stop_signal.h"

namespace ultron {

// "tcp://HOST:PORT" and "tcp-connect://HOST:PORT". HOST is a name, an IPv4
// address or a bracketed IPv6 address ([::1]); PORT 0 (listening only) lets
// the system choose.
struct TcpEndpoint {
  enum class Mode { kListen, kConnect } mode = Mode::kListen;
  std::string host;
  uint16_t port = 0;
  std::string url;  // as given
};
bool is_tcp_url(const std::string& text);
// For an input, tcp:// listens for one producer and tcp-connect:// connects to
// one; for an output both connect (the .ult goes to a listener).
Result<TcpEndpoint> parse_tcp_url(const std::string& text);

// The address to listen on (`passive`) or connect to: getaddrinfo's, an
// IPv4 one when there is one. Errors read "cannot resolve HOST: why".
Result<sockaddr_storage> resolve_tcp_address(const std::string& host, uint16_t port, bool passive);

struct TcpSourceOptions {
  // Reading from the socket pauses (uv_read_stop) while this many bytes wait
  // for the parser, and resumes when half of them have been taken.
  size_t buffer_bytes = 1 << 20;
  // Raising it makes a waiting read() return kCancelled at once.
  const StopSignal* stop = nullptr;
};

class TcpByteSource : public ByteSource {
 public:
  // Binds and listens (errors such as a port in use are returned here), or
  // starts connecting (a refused connection is the first read()'s error).
  // The producer that connects first is the only one served.
  static Result<std::unique_ptr<TcpByteSource>> open(const TcpEndpoint& endpoint, TcpSourceOptions options = {});
  ~TcpByteSource() override;

  // Waits for bytes; 0 when the producer has closed (or reset) the connection.
  Result<size_t> read(uint8_t* dst, size_t capacity) override;
  // The URL, with the port the system chose when it was 0.
  std::string name() const override;
  // How many times reading was paused because the buffer was full.
  uint64_t pauses() const;

 private:
  TcpByteSource();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Connects to HOST:PORT; each write() is complete when it returns (it blocks
// while the listener does not read).
Result<std::unique_ptr<ByteSink>> connect_tcp_sink(const TcpEndpoint& endpoint);

}  // namespace ultron
