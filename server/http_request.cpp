#include "http_request.h"

#include <llhttp.h>

#include <algorithm>
#include <cctype>

namespace ultron::server {

const std::string* HttpRequest::header(std::string_view lowercase_name) const {
  for (const auto& [name, value] : headers)
    if (name == lowercase_name) return &value;
  return nullptr;
}

struct RequestParser::Impl {
  llhttp_t parser;
  llhttp_settings_t settings;
  RequestLimits limits;
  HttpRequest req;
  bool started = false;
  bool finished = false;  // a request that closes the connection was returned: nothing more is parsed
  bool in_value = false;
  size_t header_bytes = 0;
  int limit_status = 0;  // set by a callback that refused: 400 (version, header name), 414 or 431
  std::string limit_error;

  static Impl* of(llhttp_t* p) { return static_cast<Impl*>(p->data); }

  // tchar (RFC 9110 §5.6.2).
  static bool is_token_char(char c) {
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
           std::string_view("!#$%&'*+-.^_`|~").find(c) != std::string_view::npos;
  }

  int refuse(int status, const char* why) {
    limit_status = status;
    limit_error = why;
    return HPE_USER;
  }

  static int on_message_begin(llhttp_t* p) {
    Impl* m = of(p);
    m->req = HttpRequest{};
    m->started = true;
    m->in_value = false;
    m->header_bytes = 0;
    return HPE_OK;
  }
  static int on_url(llhttp_t* p, const char* at, size_t n) {
    Impl* m = of(p);
    if (m->req.target.size() + n > m->limits.max_target) return m->refuse(414, "request target too long");
    m->req.target.append(at, n);
    return HPE_OK;
  }
  int count_header_bytes(size_t n) {
    header_bytes += n;
    return header_bytes > limits.max_header_bytes ? refuse(431, "request headers too large") : HPE_OK;
  }
  static int on_header_field(llhttp_t* p, const char* at, size_t n) {
    Impl* m = of(p);
    if (m->in_value || m->req.headers.empty()) {
      m->req.headers.emplace_back();
      m->in_value = false;
    }
    for (size_t i = 0; i < n; ++i)
      m->req.headers.back().first += static_cast<char>(std::tolower(static_cast<unsigned char>(at[i])));
    return m->count_header_bytes(n);
  }
  // At the end of a name, not at its first bytes: llhttp has checked the
  // whole name then, so a bad byte in it is a 400 however the name arrived.
  // A name is a token (RFC 9110 §5.1): llhttp lets in spaces ("Bad Name: v",
  // "Range : bytes=0-9", which RFC 9112 §5.1 says to refuse with 400, as a
  // proxy may read it as Range) and an empty name (": v").
  static int on_header_field_complete(llhttp_t* p) {
    Impl* m = of(p);
    if (m->req.headers.empty() || m->req.headers.back().first.empty() ||
        !std::all_of(m->req.headers.back().first.begin(), m->req.headers.back().first.end(), is_token_char))
      return m->refuse(400, "a header name that is not a token");
    return m->req.headers.size() > m->limits.max_headers ? m->refuse(431, "too many request headers") : HPE_OK;
  }
  static int on_header_value(llhttp_t* p, const char* at, size_t n) {
    Impl* m = of(p);
    m->in_value = true;
    m->req.headers.back().second.append(at, n);
    return m->count_header_bytes(n);
  }
  static int on_headers_complete(llhttp_t* p) {
    Impl* m = of(p);
    HttpRequest& r = m->req;
    // llhttp also takes HTTP/0.9 (a request line without a version) and
    // HTTP/2.0; we speak 1.0 and 1.1 only, and answering those with a 1.x
    // head would be a reply their client cannot read.
    if (llhttp_get_http_major(p) != 1) return m->refuse(400, "HTTP/1.0 or HTTP/1.1 only");
    const auto method = static_cast<llhttp_method_t>(llhttp_get_method(p));
    r.method = llhttp_method_name(method);
    r.get_or_head = method == HTTP_GET || method == HTTP_HEAD;
    r.head = method == HTTP_HEAD;
    r.http_minor = llhttp_get_http_minor(p);
    r.keep_alive = llhttp_should_keep_alive(p) != 0;
    r.has_body = (p->flags & F_CHUNKED) != 0 || ((p->flags & F_CONTENT_LENGTH) != 0 && p->content_length > 0);
    if (const char* why = host_problem(r)) return m->refuse(400, why);
    take_absolute_form(r.target);
    // Nothing to read after these: stop here, the caller answers and closes.
    if (!r.get_or_head || r.has_body) {
      r.keep_alive = false;
      return HPE_PAUSED;
    }
    return HPE_OK;
  }
  static int on_message_complete(llhttp_t*) { return HPE_PAUSED; }

  // RFC 9112 §3.2: an HTTP/1.1 request without a Host header, and any with
  // two or with an invalid value, is answered 400. A value is uri-host
  // [":" port]; empty is allowed (an authority-less target).
  static const char* host_problem(const HttpRequest& r) {
    const std::string* host = nullptr;
    for (const auto& [name, value] : r.headers) {
      if (name != "host") continue;
      if (host) return "more than one Host header";
      host = &value;
    }
    if (!host) return r.http_minor >= 1 ? "an HTTP/1.1 request needs a Host header" : nullptr;
    std::string_view v(*host);
    while (!v.empty() && (v.back() == ' ' || v.back() == '\t')) v.remove_suffix(1);
    const bool valid = std::all_of(v.begin(), v.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || std::string_view("-._~%!$&'()*+,;=:[]").find(c) != std::string_view::npos;
    });
    return valid ? nullptr : "an invalid Host header";
  }

  // RFC 9112 §3.2.2: a server must accept the absolute form
  // (GET http://host/x.ult HTTP/1.1); what it names here is its path and query.
  static void take_absolute_form(std::string& target) {
    const size_t colon = target.find("://");
    if (colon == std::string::npos || colon == 0) return;
    std::string scheme = target.substr(0, colon);
    std::transform(scheme.begin(), scheme.end(), scheme.begin(), [](unsigned char c) { return std::tolower(c); });
    if (scheme != "http" && scheme != "https") return;
    const size_t path = target.find_first_of("/?", colon + 3);
    if (path == std::string::npos) {
      target = "/";
      return;
    }
    target = (target[path] == '?' ? "/" : "") + target.substr(path);
  }
};

RequestParser::RequestParser(RequestLimits limits) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.limits = limits;
  llhttp_settings_init(&m.settings);
  m.settings.on_message_begin = Impl::on_message_begin;
  m.settings.on_url = Impl::on_url;
  m.settings.on_header_field = Impl::on_header_field;
  m.settings.on_header_field_complete = Impl::on_header_field_complete;
  m.settings.on_header_value = Impl::on_header_value;
  m.settings.on_headers_complete = Impl::on_headers_complete;
  m.settings.on_message_complete = Impl::on_message_complete;
  llhttp_init(&m.parser, HTTP_REQUEST, &m.settings);
  m.parser.data = &m;
}

RequestParser::~RequestParser() = default;

RequestParser::Outcome RequestParser::feed(const char* data, size_t size) {
  Impl& m = *impl_;
  Outcome out;
  if (m.finished) {
    out.consumed = size;
    return out;
  }
  if (size == 0) return out;
  // llhttp hands us a span (the target, a header) when it ends or when the
  // bytes it was given do, and checks each byte before. Given at most one
  // byte more than the byte limits have room for, a span crosses a limit
  // only at the last byte of a call, so the refusal comes at the byte that
  // crosses it and a bad byte after it is never looked at: the same answer
  // (414/431 or 400) however the client's bytes were split.
  llhttp_errno_t err = HPE_OK;
  for (size_t done = 0; done < size && err == HPE_OK;) {
    const size_t room = std::min(m.limits.max_target - std::min(m.req.target.size(), m.limits.max_target),
                                 m.limits.max_header_bytes - std::min(m.header_bytes, m.limits.max_header_bytes));
    const size_t n = std::min(size - done, room + 1);
    err = llhttp_execute(&m.parser, data + done, n);
    done += n;
  }
  if (err == HPE_OK) {
    out.consumed = size;
    return out;
  }
  if (err == HPE_PAUSED) {
    // Paused at the end of a request (or of its headers): resume where it stopped.
    const char* pos = llhttp_get_error_pos(&m.parser);
    out.consumed = pos ? static_cast<size_t>(pos - data) : size;
    llhttp_resume(&m.parser);
    out.state = State::kRequest;
    m.started = false;
    m.finished = !m.req.keep_alive;
    return out;
  }
  out.state = State::kError;
  out.consumed = size;
  // A callback that refused: HPE_USER, or from on_headers_complete HPE_CB_HEADERS_COMPLETE.
  if (m.limit_status != 0) {
    out.error_status = m.limit_status;
    out.error = m.limit_error;
  } else {
    out.error_status = 400;
    out.error = std::string(llhttp_errno_name(err)) + ": " + llhttp_get_error_reason(&m.parser);
  }
  return out;
}

HttpRequest RequestParser::take() { return std::move(impl_->req); }

bool RequestParser::started() const { return impl_->started; }

}  // namespace ultron::server
