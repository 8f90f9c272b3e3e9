// A small blocking HTTP/1.1 client for `ultron decode -i http://...`: one
// GET per connection ("Connection: close"), an optional Range, the body
// de-framed (Content-Length, chunked, or to the close) as it arrives. No TLS
// and no redirects: it talks to ultron-server or a static server on a trusted
// network.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ultron/status.h"

namespace ultron::cli {

bool is_http_url(const std::string& s);

struct HttpUrl {
  std::string host;
  std::string port = "80";
  std::string path = "/";  // with the query, if any
  std::string path_only() const { return path.substr(0, path.find('?')); }
  std::string text() const { return "http://" + host + ":" + port + path; }
};
// http://HOST[:PORT][/PATH]; HOST may be [V6].
Result<HttpUrl> parse_http_url(const std::string& s);

// Incremental response parser: the head, then the body by its framing. Any
// chunking of the input gives the same result.
class HttpResponseParser {
 public:
  // Consumes all of `data`; body bytes are appended to `body`. Bytes after
  // the end of the response are an error (we send one request).
  Status feed(const uint8_t* data, size_t size, std::vector<uint8_t>& body);
  // The connection ended: an error unless the body is complete (or runs to the close).
  Status finish();
  bool head_done() const { return state_ != State::kHead; }
  bool done() const { return state_ == State::kDone; }
  int status() const { return status_; }
  const std::string* header(std::string_view lowercase_name) const;

 private:
  enum class State { kHead, kLength, kChunkSize, kChunkData, kChunkDataEnd, kTrailers, kToClose, kDone };
  Status parse_head();                        // pending_ holds the whole head
  Status framing_line(const std::string& line);  // a chunk size line, the CRLF after data, a trailer
  State state_ = State::kHead;
  std::string pending_;  // the head, or a framing line, so far
  int status_ = 0;
  std::vector<std::pair<std::string, std::string>> headers_;
  uint64_t remaining_ = 0;  // kLength: body bytes; kChunkData: bytes of this chunk
};

// One GET: connects, sends the request, reads the head.
class HttpGet {
 public:
  // `range`: a Range header value ("bytes=0-99"), or empty. `timeout_s`
  // bounds the connect and every read and write.
  static Result<std::unique_ptr<HttpGet>> open(const HttpUrl& url, const std::string& range, double timeout_s);
  ~HttpGet();
  HttpGet(const HttpGet&) = delete;
  HttpGet& operator=(const HttpGet&) = delete;

  int status() const { return parser_.status(); }
  const std::string* header(std::string_view lowercase_name) const { return parser_.header(lowercase_name); }
  // Body bytes, at most `capacity`; 0 at the end of the body.
  Result<size_t> read(uint8_t* dst, size_t capacity);
  // The whole body; an error past `max_bytes`.
  Result<std::vector<uint8_t>> read_all(size_t max_bytes);
  std::string what() const { return url_; }

 private:
  HttpGet() = default;
  Status fill();  // reads from the socket until body bytes are available or the response ended

  int fd_ = -1;
  std::string url_;
  HttpResponseParser parser_;
  std::vector<uint8_t> body_;  // de-framed, not yet handed out
  size_t body_pos_ = 0;
  bool eof_ = false;
};

}  // namespace ultron::cli
