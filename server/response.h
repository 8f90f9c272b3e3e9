// Response heads: status line, the headers every response carries (Date,
// Server, Connection) and the body framing (Content-Length, or chunked for a
// body whose end is not known yet, or to the close for HTTP/1.0).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ultron::server {

struct ResponseHead {
  int status = 200;
  std::vector<std::pair<std::string, std::string>> headers;  // besides the framing and Connection
  std::optional<uint64_t> content_length;                    // nullopt: the body's length is not known yet
  bool keep_alive = true;
  void add(std::string name, std::string value) { headers.emplace_back(std::move(name), std::move(value)); }
};

// How the body is framed on the wire, from the head and the client's version.
enum class Framing { kLength, kChunked, kUntilClose };
Framing framing_of(const ResponseHead& head, int http_minor);

// The head as sent. An unknown length makes a HTTP/1.0 response end at the
// close (keep_alive is then turned off).
std::string render_head(ResponseHead& head, int http_minor, int64_t now_unix);

const char* reason_phrase(int status);
// IMF-fixdate (RFC 9110 §5.6.7): "Sun, 06 Nov 1994 08:49:37 GMT".
std::string http_date(int64_t unix_seconds);
// A plain-text error response: "<status> <reason>: <why>\n".
std::string error_body(int status, const std::string& why);

// Chunked transfer coding: the size line before `n` bytes of data ("1a2b\r\n").
std::string chunk_size_line(uint64_t n);
constexpr const char* kChunkEnd = "\r\n";
constexpr const char* kLastChunk = "0\r\n\r\n";

}  // namespace ultron::server
