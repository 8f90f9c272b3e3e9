// Requests off the wire: llhttp glue with the server's limits. One request
// at a time: the parser stops after each complete request (pipelined bytes
// that follow are left to the caller for the next one).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ultron::server {

struct RequestLimits {
  size_t max_target = 8 * 1024;        // longer request target: 414
  size_t max_header_bytes = 16 * 1024;  // all header names and values: 431
  size_t max_headers = 100;             // header lines: 431
};

struct HttpRequest {
  std::string method;
  bool get_or_head = false;
  bool head = false;
  std::string target;
  int http_minor = 1;  // HTTP/1.x
  bool keep_alive = true;
  bool has_body = false;  // a body was announced (we read none: the connection closes)
  std::vector<std::pair<std::string, std::string>> headers;  // names lowercased
  const std::string* header(std::string_view lowercase_name) const;
};

class RequestParser {
 public:
  enum class State { kNeedMore, kRequest, kError };
  struct Outcome {
    State state = State::kNeedMore;
    size_t consumed = 0;   // bytes of `data` used; the rest belong to the next request
    int error_status = 0;  // kError: 400, 414 or 431
    std::string error;     // kError: why (the log's note and the body, after the status)
  };

  explicit RequestParser(RequestLimits limits = {});
  ~RequestParser();
  RequestParser(const RequestParser&) = delete;
  RequestParser& operator=(const RequestParser&) = delete;

  // kRequest: take() the request; the parser is ready for the next one. A
  // request that announces a body (or a method other than GET/HEAD) is
  // returned at the end of its headers, and the caller closes after answering;
  // after a request that does not keep the connection alive, the rest of the
  // input is ignored.
  Outcome feed(const char* data, size_t size);
  HttpRequest take();
  // Bytes of a request have arrived (the header timeout runs from here).
  bool started() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ultron::server
