// ultron-server --root DIR [--listen 127.0.0.1:8080] [limits...]
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>

#include "cli_checks.h"
#include "server.h"
#include "ultron/standard_streams.h"

namespace {

// "HOST:PORT", "[V6]:PORT" or "PORT" (on 127.0.0.1).
bool parse_listen(const std::string& s, std::string* host, int* port) {
  std::string h = "127.0.0.1", p = s;
  if (!s.empty() && s.front() == '[') {
    const size_t close = s.find("]:");
    if (close == std::string::npos) return false;
    h = s.substr(1, close - 1);
    p = s.substr(close + 2);
  } else if (const size_t colon = s.rfind(':'); colon != std::string::npos) {
    h = s.substr(0, colon);
    p = s.substr(colon + 1);
  }
  if (h.empty() || p.empty() || p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos) return false;
  *port = std::stoi(p);
  *host = h;
  return *port <= 65535;
}

}  // namespace

int main(int argc, char** argv) {
  // Before the first socket: a closed stderr's number would go to a client.
  ultron::occupy_closed_standard_streams();
  ultron::server::ServerOptions o;
  std::string listen = "127.0.0.1:8080";
  CLI::App app{"ultron-server: serves the .ult files under a directory over HTTP/1.1 (ranges, splices from a "
               "segment, index.json, live files as they grow)"};
  app.option_defaults()->always_capture_default();
  // Durations in seconds from `least` to 1e6.
  const auto seconds_from = [](double least) { return ultron::cli::number_in(least, 1e6, "seconds"); };
  const CLI::Validator seconds = seconds_from(0);
  // A timeout of 0 let no connection live long enough for a request (QA:
  // --idle-timeout 0 closed each one before its answer), as a limit of 0
  // refused every request: refused at the start, like --max-connections 0.
  // The timers count milliseconds, so less than one is one anyway.
  const CLI::Validator positive_seconds = seconds_from(0.001);
  app.add_option("--root", o.root, "Directory whose .ult files are served")->required();
  app.add_option("--listen", listen, "HOST:PORT (a name or an address), [V6]:PORT or PORT; port 0 picks a free one (printed on stderr)");
  app.add_option("--max-connections", o.max_connections, "More connections are answered 503")
      ->transform(ultron::cli::integer_in(1, 1000000));
  app.add_option("--header-timeout", o.header_timeout_s, "Seconds from a request's first byte to its last header")
      ->check(positive_seconds);
  app.add_option("--idle-timeout", o.idle_timeout_s,
                 "Seconds a kept-alive connection may wait for a request, and a write may make no progress")
      ->check(positive_seconds);
  app.add_option("--refresh-interval", o.refresh_interval_s, "Seconds between catalogue rescans (0: never)")->check(seconds);
  app.add_option("--poll-interval", o.poll_interval_s, "Seconds between checks of live files")->check(seconds);
  app.add_option("--live-timeout", o.live_timeout_s,
                 "A file without footer is live while modified this recently; a live response ends after this long "
                 "without growth")->check(seconds);
  app.add_option("--shutdown-timeout", o.shutdown_timeout_s, "Seconds responses get to finish after SIGTERM")->check(seconds);
  app.add_option("--chunk-size", o.chunk_size, "Bytes read and written at a time per connection")
      ->transform(ultron::cli::integer_in(4096, uint64_t{16} << 20));
  // "GET / HTTP/1.1" needs a target of 1 byte. curl's own headers (Host,
  // User-Agent, Accept) come to about 80 bytes, a Range or two more: below
  // 256 a plain client would be refused.
  app.add_option("--max-target", o.limits.max_target, "Longest request target (414 beyond)")
      ->transform(ultron::cli::integer_in(1, uint64_t{1} << 30));
  app.add_option("--max-header-bytes", o.limits.max_header_bytes, "Most header bytes (431 beyond)")
      ->transform(ultron::cli::integer_in(256, uint64_t{1} << 30));
  app.add_option("--log", o.log, "Request log: - (stderr), none, or a file to append to");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help prints as CLI11 does; a bad command line is one line and exit
    // 2, as for `ultron` (CLI11's own would be two lines and exit 105).
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "ultron-server: %s (--help lists the options)\n", e.what());
    return 2;
  }
  if (!parse_listen(listen, &o.host, &o.port)) {
    std::fprintf(stderr, "ultron-server: --listen %s: want HOST:PORT\n", listen.c_str());
    return 2;
  }
  const ultron::Status s = ultron::server::run_server(o);
  if (!s.ok()) {
    std::fprintf(stderr, "ultron-server: %s\n", ultron::printable(s.message()).c_str());
    return 1;
  }
  return 0;
}
