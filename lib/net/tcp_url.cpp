// tcp://HOST:PORT and tcp-connect://HOST:PORT.
#include <charconv>

#include "ultron/net.h"

namespace ultron {
namespace {

constexpr const char kListen[] = "tcp://";
constexpr const char kConnect[] = "tcp-connect://";

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

bool is_tcp_url(const std::string& text) { return starts_with(text, kListen) || starts_with(text, kConnect); }

Result<TcpEndpoint> parse_tcp_url(const std::string& text) {
  TcpEndpoint e;
  e.url = text;
  std::string rest;
  if (starts_with(text, kConnect)) {
    e.mode = TcpEndpoint::Mode::kConnect;
    rest = text.substr(sizeof kConnect - 1);
  } else if (starts_with(text, kListen)) {
    rest = text.substr(sizeof kListen - 1);
  } else {
    return invalid_argument("'" + text + "' is not tcp://HOST:PORT or tcp-connect://HOST:PORT");
  }
  const auto bad = [&](const std::string& why) { return invalid_argument("'" + text + "': " + why); };
  size_t colon;
  if (!rest.empty() && rest[0] == '[') {
    const size_t close = rest.find(']');
    if (close == std::string::npos) return bad("unterminated [IPv6 address]");
    e.host = rest.substr(1, close - 1);
    if (close + 1 >= rest.size() || rest[close + 1] != ':') return bad("expected :PORT after the address");
    colon = close + 1;
  } else {
    colon = rest.rfind(':');
    if (colon == std::string::npos) return bad("expected HOST:PORT");
    e.host = rest.substr(0, colon);
    if (e.host.find(':') != std::string::npos) return bad("write an IPv6 address in brackets: [::1]:PORT");
  }
  if (e.host.empty()) return bad("no host (use 0.0.0.0 to listen on every interface)");
  const std::string port = rest.substr(colon + 1);
  unsigned value = 0;
  auto r = std::from_chars(port.data(), port.data() + port.size(), value);
  if (port.empty() || r.ec != std::errc() || r.ptr != port.data() + port.size() || value > 65535)
    return bad("the port must be a number from 0 to 65535");
  e.port = static_cast<uint16_t>(value);
  return e;
}

}  // namespace ultron
