#include "response.h"

#include <cstdio>
#include <ctime>

namespace ultron::server {

Framing framing_of(const ResponseHead& head, int http_minor) {
  if (head.content_length) return Framing::kLength;
  return http_minor >= 1 ? Framing::kChunked : Framing::kUntilClose;
}

const char* reason_phrase(int status) {
  switch (status) {
    case 200: return "OK";
    case 206: return "Partial Content";
    case 304: return "Not Modified";
    case 400: return "Bad Request";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 408: return "Request Timeout";
    case 414: return "URI Too Long";
    case 416: return "Range Not Satisfiable";
    case 422: return "Unprocessable Content";
    case 431: return "Request Header Fields Too Large";
    case 500: return "Internal Server Error";
    case 503: return "Service Unavailable";
    default: return "Unknown";
  }
}

std::string http_date(int64_t unix_seconds) {
  const time_t t = static_cast<time_t>(unix_seconds);
  struct tm tm;
  gmtime_r(&t, &tm);
  static const char* const kDays[] = {"Sun", "Mon", "Tue", "Wed", "Thu", "Fri", "Sat"};
  static const char* const kMonths[] = {"Jan", "Feb", "Mar", "Apr", "May", "Jun",
                                        "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};
  char buf[40];
  std::snprintf(buf, sizeof buf, "%s, %02d %s %04d %02d:%02d:%02d GMT", kDays[tm.tm_wday], tm.tm_mday,
                kMonths[tm.tm_mon], tm.tm_year + 1900, tm.tm_hour, tm.tm_min, tm.tm_sec);
  return buf;
}

std::string render_head(ResponseHead& head, int http_minor, int64_t now_unix) {
  // A 304 has no body and says nothing of one.
  const Framing framing = head.status == 304 ? Framing::kLength : framing_of(head, http_minor);
  if (framing == Framing::kUntilClose) head.keep_alive = false;
  std::string s = "HTTP/1." + std::to_string(http_minor >= 1 ? 1 : 0) + " " + std::to_string(head.status) + " " +
                  reason_phrase(head.status) + "\r\n";
  s += "Date: " + http_date(now_unix) + "\r\nServer: ultron-server\r\n";
  for (const auto& [name, value] : head.headers) s += name + ": " + value + "\r\n";
  if (framing == Framing::kLength && head.status != 304) s += "Content-Length: " + std::to_string(*head.content_length) + "\r\n";
  if (framing == Framing::kChunked) s += "Transfer-Encoding: chunked\r\n";
  if (!head.keep_alive) {
    s += "Connection: close\r\n";
  } else if (http_minor == 0) {
    s += "Connection: keep-alive\r\n";
  }
  s += "\r\n";
  return s;
}

std::string error_body(int status, const std::string& why) {
  return std::to_string(status) + " " + reason_phrase(status) + (why.empty() ? "" : ": " + why) + "\n";
}

std::string chunk_size_line(uint64_t n) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%llx\r\n", static_cast<unsigned long long>(n));
  return buf;
}

}  // namespace ultron::server
