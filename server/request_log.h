// One line per request: time, peer, method, target, status, body bytes, ms,
// and a note when the response did not complete ("aborted: ...").
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "ultron/status.h"

namespace ultron::server {

struct LogLine {
  std::string peer;
  std::string method;
  std::string target;
  int status = 0;
  uint64_t bytes = 0;  // body bytes sent
  double ms = 0;
  std::string note;
};

// "2026-01-02T03:04:05Z 127.0.0.1:5555 GET /x.ult 200 12345 1.2ms [note]";
// control bytes and spaces in the target are escaped (%XX) and it is cut at
// 512 bytes, so a line is always one line.
std::string format_log_line(const LogLine& line, int64_t unix_seconds);

class RequestLog {
 public:
  RequestLog() = default;
  ~RequestLog();
  RequestLog(const RequestLog&) = delete;
  RequestLog& operator=(const RequestLog&) = delete;
  // "-": stderr; "none": nothing; else a file, appended to.
  Status open(const std::string& where);
  void request(const LogLine& line);
  void message(const std::string& text);  // "ultron-server: <text>" on stderr, and in a log file

 private:
  FILE* out_ = stderr;
  bool owned_ = false;
};

}  // namespace ultron::server
