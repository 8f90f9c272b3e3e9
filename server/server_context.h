// What every connection shares: the loop, the options, the catalogue, the
// live tail, the log, and whether the server is shutting down.
#pragma once

#include <uv.h>

#include <cstddef>
#include <string>

#include "catalogue.h"
#include "http_request.h"
#include "live_tail.h"
#include "request_log.h"

namespace ultron::server {

struct ServerOptions {
  std::string root;
  std::string host = "127.0.0.1";
  int port = 8080;                  // 0: any free port (printed at start)
  size_t max_connections = 1024;    // more are answered 503 and closed
  double header_timeout_s = 10;     // from the first byte of a request to the end of its headers
  double idle_timeout_s = 60;       // a kept-alive connection without a request; a write without progress
  double refresh_interval_s = 2;    // catalogue rescans
  double poll_interval_s = 0.1;     // live files
  double live_timeout_s = 10;       // a live body ends when its file has not grown for this long
  double shutdown_timeout_s = 10;   // SIGTERM: responses in progress get this long to finish
  size_t chunk_size = 64 * 1024;    // bytes of a file read and written at a time, per connection
  RequestLimits limits;
  std::string log = "-";
};

class Connection;

struct ServerContext {
  ServerContext(uv_loop_t* l, const ServerOptions& o) : loop(l), options(o), live(l, o.poll_interval_s) {}
  uv_loop_t* loop;
  const ServerOptions& options;
  Catalogue catalogue;
  LiveTail live;
  RequestLog log;
  bool stopping = false;
  size_t connections = 0;
  Connection* first = nullptr;  // intrusive list of open connections
  char read_buffer[64 * 1024];  // uv_read lands here; each read is consumed before the next
  void add(Connection* c);
  void remove(Connection* c);   // from the connection's close; the server may finish stopping
  void (*on_last_closed)(ServerContext*) = nullptr;
  void* owner = nullptr;  // the server, for on_last_closed
};

}  // namespace ultron::server
