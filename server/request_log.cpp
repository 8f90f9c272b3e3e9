#include "request_log.h"

#include <cerrno>
#include <ctime>

namespace ultron::server {

std::string format_log_line(const LogLine& l, int64_t unix_seconds) {
  const time_t t = static_cast<time_t>(unix_seconds);
  struct tm tm;
  gmtime_r(&t, &tm);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
  std::string target;
  for (char c : l.target.substr(0, 512)) {
    const auto u = static_cast<unsigned char>(c);
    if (u <= 0x20 || u >= 0x7f) {
      char esc[4];
      std::snprintf(esc, sizeof esc, "%%%02X", u);
      target += esc;
    } else {
      target += c;
    }
  }
  if (target.empty()) target = "-";
  char tail[96];
  std::snprintf(tail, sizeof tail, " %d %llu %.1fms", l.status, static_cast<unsigned long long>(l.bytes), l.ms);
  std::string s = std::string(when) + " " + (l.peer.empty() ? "-" : l.peer) + " " +
                  (l.method.empty() ? "-" : l.method) + " " + target + tail;
  if (!l.note.empty()) s += " " + l.note;
  return s;
}

RequestLog::~RequestLog() {
  if (owned_) std::fclose(out_);
}

Status RequestLog::open(const std::string& where) {
  if (where == "-") {
    out_ = stderr;
    return ok_status();
  }
  if (where == "none") {
    out_ = nullptr;
    return ok_status();
  }
  errno = 0;
  FILE* f = std::fopen(where.c_str(), "a");
  if (!f) return io_error("cannot open the log " + where);
  out_ = f;
  owned_ = true;
  return ok_status();
}

void RequestLog::request(const LogLine& line) {
  if (!out_) return;
  const std::string s = format_log_line(line, static_cast<int64_t>(std::time(nullptr)));
  std::fprintf(out_, "%s\n", s.c_str());
  std::fflush(out_);
}

// The server's own state (where it listens, that it stops) is for whoever
// started it, on stderr, and in the log file too when there is one, where the
// requests around it are.
void RequestLog::message(const std::string& text) {
  for (std::FILE* f : {stderr, out_ == stderr ? nullptr : out_}) {
    if (!f) continue;
    std::fprintf(f, "ultron-server: %s\n", printable(text).c_str());
    std::fflush(f);
  }
}

}  // namespace ultron::server
