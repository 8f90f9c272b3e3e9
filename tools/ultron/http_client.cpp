#include "http_client.h"

#include <netdb.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>

namespace ultron::cli {
namespace {

constexpr size_t kMaxHead = 64 * 1024;
constexpr size_t kMaxChunkLine = 4096;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

bool parse_decimal(const std::string& s, uint64_t* out) {
  if (s.empty() || s.size() > 19 || s.find_first_not_of("0123456789") != std::string::npos) return false;
  *out = std::stoull(s);
  return true;
}

bool parse_hex(const std::string& s, uint64_t* out) {
  if (s.empty() || s.size() > 15 || s.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos) return false;
  *out = std::stoull(s, nullptr, 16);
  return true;
}

void set_timeouts(int fd, double seconds) {
  timeval tv;
  tv.tv_sec = static_cast<time_t>(seconds);
  tv.tv_usec = static_cast<suseconds_t>((seconds - static_cast<double>(tv.tv_sec)) * 1e6);
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);  // Linux applies it to connect() too
}

Result<int> connect_to(const HttpUrl& url, double timeout_s) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(url.host.c_str(), url.port.c_str(), &hints, &found);
  if (rc != 0) return Status(ErrorCode::kIoError, url.host + ": " + ::gai_strerror(rc));
  std::string last_error = "no address";
  for (addrinfo* a = found; a; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    set_timeouts(fd, timeout_s);
    if (::connect(fd, a->ai_addr, a->ai_addrlen) == 0) {
      ::freeaddrinfo(found);
      return fd;
    }
    last_error = std::strerror(errno);
    ::close(fd);
  }
  ::freeaddrinfo(found);
  return Status(ErrorCode::kIoError, "cannot connect to " + url.host + ":" + url.port + ": " + last_error);
}

Status send_all(int fd, const std::string& s, const std::string& what) {
  size_t at = 0;
  while (at < s.size()) {
    const ssize_t n = ::send(fd, s.data() + at, s.size() - at, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Status(ErrorCode::kIoError, what + ": cannot send the request: " + std::strerror(errno));
    at += static_cast<size_t>(n);
  }
  return ok_status();
}

}  // namespace

bool is_http_url(const std::string& s) { return s.rfind("http://", 0) == 0; }

Result<HttpUrl> parse_http_url(const std::string& s) {
  if (!is_http_url(s)) return invalid_argument(s + ": not an http:// URL");
  HttpUrl u;
  // A fragment is the client's own (RFC 3986 3.5): never sent (QA: '#frag'
  // went into the request target and got a 404).
  std::string rest = s.substr(7, s.find('#') == std::string::npos ? std::string::npos : s.find('#') - 7);
  const size_t slash = rest.find_first_of("/?");
  std::string authority = rest.substr(0, slash);
  if (slash != std::string::npos) u.path = rest[slash] == '?' ? "/" + rest.substr(slash) : rest.substr(slash);
  if (authority.find('@') != std::string::npos) return invalid_argument(s + ": user info is not supported");
  if (!authority.empty() && authority.front() == '[') {
    const size_t close = authority.find(']');
    if (close == std::string::npos) return invalid_argument(s + ": bad IPv6 address");
    u.host = authority.substr(1, close - 1);
    if (close + 1 < authority.size()) {
      if (authority[close + 1] != ':') return invalid_argument(s + ": bad host");
      u.port = authority.substr(close + 2);
    }
  } else {
    const size_t colon = authority.rfind(':');
    u.host = authority.substr(0, colon);
    if (colon != std::string::npos) u.port = authority.substr(colon + 1);
  }
  uint64_t port = 0;
  if (u.host.empty() || !parse_decimal(u.port, &port) || port == 0 || port > 65535)
    return invalid_argument(s + ": want http://HOST:PORT/PATH");
  return u;
}

const std::string* HttpResponseParser::header(std::string_view name) const {
  for (const auto& [n, v] : headers_)
    if (n == name) return &v;
  return nullptr;
}

Status HttpResponseParser::parse_head() {
  const std::string head = std::move(pending_);
  pending_.clear();
  headers_.clear();
  size_t at = head.find("\r\n");
  const std::string status_line = head.substr(0, at);
  if (status_line.rfind("HTTP/1.", 0) != 0 || status_line.size() < 12 || status_line[8] != ' ' ||
      !std::isdigit(static_cast<unsigned char>(status_line[9])))
    return corrupt("not an HTTP/1.x response: " + status_line.substr(0, 80));
  status_ = std::atoi(status_line.c_str() + 9);
  for (at += 2; at + 2 < head.size();) {
    const size_t eol = head.find("\r\n", at);
    const std::string line = head.substr(at, eol - at);
    at = eol + 2;
    const size_t colon = line.find(':');
    if (colon == std::string::npos || colon == 0) return corrupt("bad response header: " + line.substr(0, 80));
    headers_.emplace_back(lower(line.substr(0, colon)), trim(line.substr(colon + 1)));
  }
  if (status_ >= 100 && status_ < 200) return ok_status();  // interim: the real head follows
  const std::string* te = header("transfer-encoding");
  const std::string* cl = header("content-length");
  if (status_ == 204 || status_ == 304) {
    state_ = State::kDone;
  } else if (te && lower(*te).find("chunked") != std::string::npos) {
    state_ = State::kChunkSize;
  } else if (cl) {
    // RFC 9112 §6.3: differing lengths are an error, not a choice (QA: the
    // first was taken).
    for (const auto& [n, v] : headers_)
      if (n == "content-length" && v != *cl) return corrupt("conflicting Content-Length: " + *cl + " and " + v);
    if (!parse_decimal(*cl, &remaining_)) return corrupt("bad Content-Length: " + *cl);
    state_ = remaining_ == 0 ? State::kDone : State::kLength;
  } else {
    state_ = State::kToClose;
  }
  return ok_status();
}

Status HttpResponseParser::framing_line(const std::string& line) {
  switch (state_) {
    case State::kChunkDataEnd:
      if (!line.empty()) return corrupt("bad chunked framing: no CRLF after a chunk");
      state_ = State::kChunkSize;
      return ok_status();
    case State::kTrailers:
      if (line.empty()) state_ = State::kDone;
      return ok_status();
    default:  // kChunkSize
      if (!parse_hex(trim(line.substr(0, line.find(';'))), &remaining_))
        return corrupt("bad chunk size line: " + line.substr(0, 40));
      state_ = remaining_ == 0 ? State::kTrailers : State::kChunkData;
      return ok_status();
  }
}

Status HttpResponseParser::feed(const uint8_t* data, size_t size, std::vector<uint8_t>& body) {
  size_t i = 0;
  while (i < size) {
    switch (state_) {
      case State::kHead:
      case State::kChunkSize:
      case State::kChunkDataEnd:
      case State::kTrailers: {  // line by line
        const auto* nl = static_cast<const uint8_t*>(std::memchr(data + i, '\n', size - i));
        const size_t take = nl ? static_cast<size_t>(nl - (data + i)) + 1 : size - i;
        pending_.append(reinterpret_cast<const char*>(data + i), take);
        i += take;
        if (pending_.size() > (state_ == State::kHead ? kMaxHead : kMaxChunkLine))
          return corrupt(state_ == State::kHead ? "response head over 64 KiB" : "bad chunked framing");
        if (!nl) return ok_status();
        if (pending_.size() < 2 || pending_[pending_.size() - 2] != '\r') return corrupt("a line without CRLF");
        if (state_ == State::kHead) {
          if (pending_.size() >= 4 && pending_.compare(pending_.size() - 4, 4, "\r\n\r\n") == 0)
            ULTRON_RETURN_IF_ERROR(parse_head());
          break;
        }
        const std::string line = pending_.substr(0, pending_.size() - 2);
        pending_.clear();
        ULTRON_RETURN_IF_ERROR(framing_line(line));
        break;
      }
      case State::kLength:
      case State::kChunkData: {
        const size_t n = static_cast<size_t>(std::min<uint64_t>(remaining_, size - i));
        body.insert(body.end(), data + i, data + i + n);
        i += n;
        remaining_ -= n;
        if (remaining_ == 0) state_ = state_ == State::kLength ? State::kDone : State::kChunkDataEnd;
        break;
      }
      case State::kToClose:
        body.insert(body.end(), data + i, data + size);
        i = size;
        break;
      case State::kDone:
        return corrupt("bytes after the end of the response");
    }
  }
  return ok_status();
}

Status HttpResponseParser::finish() {
  if (state_ == State::kDone || state_ == State::kToClose) return ok_status();
  if (state_ == State::kHead) return truncated("the connection closed before the response head");
  return truncated("the connection closed before the end of the response body");
}

Result<std::unique_ptr<HttpGet>> HttpGet::open(const HttpUrl& url, const std::string& range, double timeout_s) {
  std::unique_ptr<HttpGet> g(new HttpGet());
  g->url_ = url.text();
  ULTRON_ASSIGN_OR_RETURN(g->fd_, connect_to(url, timeout_s));
  const bool v6 = url.host.find(':') != std::string::npos;
  std::string req = "GET " + url.path + " HTTP/1.1\r\nHost: " + (v6 ? "[" + url.host + "]" : url.host) +
                    (url.port == "80" ? "" : ":" + url.port) + "\r\nUser-Agent: ultron\r\nConnection: close\r\n";
  if (!range.empty()) req += "Range: " + range + "\r\n";
  req += "\r\n";
  ULTRON_RETURN_IF_ERROR(send_all(g->fd_, req, g->url_));
  while (!g->parser_.head_done()) {
    ULTRON_RETURN_IF_ERROR(g->fill());
    if (g->eof_ && !g->parser_.head_done()) return truncated(g->url_ + ": the connection closed before a response");
  }
  return g;
}

HttpGet::~HttpGet() {
  if (fd_ >= 0) ::close(fd_);
}

Status HttpGet::fill() {
  uint8_t buf[64 * 1024];
  const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
  if (n < 0 && errno == EINTR) return ok_status();
  if (n < 0) {
    const bool timeout = errno == EAGAIN || errno == EWOULDBLOCK;
    return Status(ErrorCode::kIoError, url_ + (timeout ? ": timed out waiting for the server" : ": receive failed: ") +
                    (timeout ? "" : std::strerror(errno)));
  }
  if (n == 0) {
    eof_ = true;
    return parser_.finish().with_context(url_);
  }
  if (body_pos_ == body_.size()) {
    body_.clear();
    body_pos_ = 0;
  }
  return parser_.feed(buf, static_cast<size_t>(n), body_).with_context(url_);
}

Result<size_t> HttpGet::read(uint8_t* dst, size_t capacity) {
  while (body_pos_ == body_.size() && !parser_.done() && !eof_) ULTRON_RETURN_IF_ERROR(fill());
  const size_t n = std::min(capacity, body_.size() - body_pos_);
  // An empty body has no data() to copy from (QA: UBSan on an empty file).
  if (n > 0) std::memcpy(dst, body_.data() + body_pos_, n);
  body_pos_ += n;
  return n;
}

Result<std::vector<uint8_t>> HttpGet::read_all(size_t max_bytes) {
  std::vector<uint8_t> out;
  uint8_t buf[16 * 1024];
  while (true) {
    ULTRON_ASSIGN_OR_RETURN(const size_t n, read(buf, sizeof buf));
    if (n == 0) return out;
    if (out.size() + n > max_bytes) return limit_exceeded(url_ + ": response body over " + std::to_string(max_bytes) + " bytes");
    out.insert(out.end(), buf, buf + n);
  }
}

}  // namespace ultron::cli
