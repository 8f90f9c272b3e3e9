#include "connection.h"

#include <sys/socket.h>

#include <algorithm>
#include <ctime>

#include "socket_address.h"
#include "ultron/container.h"

namespace ultron::server {
namespace {

constexpr uint32_t kSegmentType = make_fourcc('S', 'E', 'G', 'M');
constexpr double kLingerSeconds = 2;

std::string peer_name(uv_tcp_t* tcp) {
  sockaddr_storage sa;
  int len = sizeof sa;
  if (uv_tcp_getpeername(tcp, reinterpret_cast<sockaddr*>(&sa), &len) != 0) return "-";
  return address_text(sa);
}

uv_buf_t buf_of(const void* data, size_t n) {
  return uv_buf_init(const_cast<char*>(static_cast<const char*>(data)), static_cast<unsigned>(n));
}

}  // namespace

Connection::Connection(ServerContext& ctx) : ctx_(ctx), parser_(ctx.options.limits) {
  uv_tcp_init(ctx_.loop, &tcp_);
  uv_timer_init(ctx_.loop, &timer_);
  tcp_.data = timer_.data = write_req_.data = fs_req_.data = shutdown_req_.data = this;
  open_handles_ = 2;
  ctx_.add(this);
}

bool Connection::accept(uv_stream_t* listener) {
  if (uv_accept(listener, reinterpret_cast<uv_stream_t*>(&tcp_)) != 0) {
    close("");
    return false;
  }
  peer_ = peer_name(&tcp_);
  uv_tcp_nodelay(&tcp_, 1);
  resume_reading();
  arm(TimerUse::kIdle, ctx_.options.idle_timeout_s);
  return true;
}

void Connection::reject() {
  LogLine l;
  l.peer = peer_;
  l.note = "over the connection limit";
  stop_after_response_ = true;
  ResponsePlan plan = error_response(503, "too many connections, try again", false);
  plan.head.add("Retry-After", "1");
  respond(std::move(l), std::move(plan), false);
}

void Connection::stop_gracefully() {
  stop_after_response_ = true;
  if (!active_ && !write_busy_) close("");
}

void Connection::on_file_changed() { pump(); }

void Connection::resume_reading() {
  if (reading_ || closing_ || client_done_) return;
  if (uv_read_start(reinterpret_cast<uv_stream_t*>(&tcp_), on_alloc, on_read) == 0) reading_ = true;
}

void Connection::on_alloc(uv_handle_t* h, size_t, uv_buf_t* buf) {
  auto* c = static_cast<Connection*>(h->data);
  *buf = uv_buf_init(c->ctx_.read_buffer, sizeof c->ctx_.read_buffer);
}

void Connection::on_read(uv_stream_t* s, ssize_t n, const uv_buf_t* buf) {
  auto* c = static_cast<Connection*>(s->data);
  if (n == UV_EOF && !c->lingering_) {
    c->client_done();
    return;
  }
  if (n < 0) {
    c->close(c->active_ ? std::string("aborted: ") + uv_strerror(static_cast<int>(n)) : "");
    return;
  }
  if (n == 0 || c->lingering_) return;  // lingering: what still comes is dropped
  c->input_.append(buf->base, static_cast<size_t>(n));
  const RequestLimits& lim = c->ctx_.options.limits;
  if (c->active_) {
    // Pipelined requests wait for the response in progress, up to a bound.
    if (c->input_.size() > lim.max_target + lim.max_header_bytes) {
      uv_read_stop(s);
      c->reading_ = false;
    }
    return;
  }
  c->handle_input();
}

// The client shut down its sending side: it asks for nothing more, but may
// still be reading (nc -N, clients that half-close after their request).
// What it sent is answered, then the connection closes; a client that is
// gone altogether shows up as a pending reset, a failed write, or (while its
// answer waits for a live file) the bounded wait in pump().
void Connection::client_done() {
  // libuv reports a reset that comes with a hang-up after a short read as
  // UV_EOF: the socket's pending error tells a client that is gone.
  uv_os_fd_t fd;
  int error = 0;
  socklen_t length = sizeof error;
  if (uv_fileno(reinterpret_cast<uv_handle_t*>(&tcp_), &fd) == 0 &&
      ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length) == 0 && error != 0) {
    close(active_ ? std::string("aborted: ") + uv_strerror(uv_translate_sys_error(error)) : "");
    return;
  }
  client_done_ = true;
  uv_read_stop(reinterpret_cast<uv_stream_t*>(&tcp_));
  reading_ = false;
  if (!active_) handle_input();
  if (!active_) close("");
}

void Connection::handle_input() {
  while (!active_ && !closing_ && !lingering_ && !input_.empty()) {
    const RequestParser::Outcome out = parser_.feed(input_.data(), input_.size());
    input_.erase(0, out.consumed);
    if (out.state == RequestParser::State::kNeedMore) {
      if (parser_.started() && timer_use_ != TimerUse::kHeader) arm(TimerUse::kHeader, ctx_.options.header_timeout_s);
      break;
    }
    if (out.state == RequestParser::State::kError) {
      LogLine l;
      l.peer = peer_;
      l.note = out.error;
      respond(std::move(l), error_response(out.error_status, out.error, false), false);
      break;
    }
    HttpRequest req = parser_.take();
    LogLine l;
    l.peer = peer_;
    l.method = req.method;
    l.target = req.target;
    ResponsePlan plan = route_request(req, ctx_.catalogue, LiveContext{ctx_.options.live_timeout_s, &ctx_.stopping});
    respond(std::move(l), std::move(plan), req.head, req.http_minor);
  }
  if (!active_) resume_reading();
}

void Connection::respond(LogLine log, ResponsePlan plan, bool head_only, int http_minor) {
  arm(TimerUse::kNone, 0);
  active_.emplace();
  Active& a = *active_;
  a.log = std::move(log);
  a.start_ns = uv_hrtime();
  a.plan = std::move(plan);
  a.send_body = !head_only && a.plan.head.status != 304 && a.plan.body != nullptr;
  if (ctx_.stopping || stop_after_response_) a.plan.head.keep_alive = false;
  head_ = render_head(a.plan.head, http_minor, static_cast<int64_t>(std::time(nullptr)));
  if (!a.plan.head.keep_alive) stop_after_response_ = true;
  a.chunked = a.plan.head.status != 304 && framing_of(a.plan.head, http_minor) == Framing::kChunked;
  a.until_close = a.send_body && framing_of(a.plan.head, http_minor) == Framing::kUntilClose;
  // The head goes out with the first write of the body (one write, one loop turn less per response).
  head_pending_ = true;
  pump();
}

void Connection::pump() {
  if (closing_ || write_busy_ || fs_busy_ || !active_) return;
  Active& a = *active_;
  while (true) {
    if (!a.send_body || (a.queue.empty() && a.body_done)) {
      if (a.send_body && a.chunked) {
        write({buf_of(kLastChunk, 5)}, AfterWrite::kEnd);
      } else if (head_pending_) {
        write({}, AfterWrite::kEnd);
      } else {
        end_response();
      }
      return;
    }
    if (a.queue.empty()) {
      std::string why;
      switch (a.plan.body->pull(a.queue, &why)) {
        case BodySource::Pull::kPieces: continue;
        case BodySource::Pull::kWait:
          if (head_pending_) {
            write({}, AfterWrite::kPump);  // a live body with nothing yet: the head now
          } else {
            ctx_.live.wait(a.plan.file, this);
            // Nothing is written while it waits, so a client that closed
            // altogether would never be noticed: bound the wait.
            if (client_done_ && timer_use_ != TimerUse::kHalfClosedWait)
              arm(TimerUse::kHalfClosedWait, ctx_.options.idle_timeout_s);
          }
          return;
        case BodySource::Pull::kEnd: a.body_done = true; continue;
        case BodySource::Pull::kFail: close("aborted: " + why); return;
      }
    }
    BodyPiece& p = a.queue.front();
    if (p.length == 0) {
      if (p.bytes.empty()) {
        a.queue.pop_front();
        continue;
      }
      a.in_flight = p.bytes.size();
      send_piece_bytes(p.bytes.data(), p.bytes.size());
      return;
    }
    if (p.verify && !a.check) {
      a.check = std::make_unique<ChunkCheck>(p.length, kSegmentType);
      a.check_at = p.offset;
    }
    const size_t n = static_cast<size_t>(std::min<uint64_t>(ctx_.options.chunk_size, p.length));
    if (!read_buf_) read_buf_.reset(new uint8_t[ctx_.options.chunk_size]);
    uv_buf_t b = buf_of(read_buf_.get(), n);
    fs_busy_ = true;
    const int r = uv_fs_read(ctx_.loop, &fs_req_, a.plan.file->fd(), &b, 1, static_cast<int64_t>(p.offset), on_fs_read);
    if (r < 0) {
      fs_busy_ = false;
      close(std::string("aborted: read failed: ") + uv_strerror(r));
    }
    return;
  }
}

void Connection::on_fs_read(uv_fs_t* req) {
  auto* c = static_cast<Connection*>(req->data);
  const ssize_t r = req->result;
  uv_fs_req_cleanup(req);
  c->fs_busy_ = false;
  if (c->closing_) {
    c->maybe_free();
    return;
  }
  Active& a = *c->active_;
  const BodyPiece& p = a.queue.front();
  if (r <= 0) {
    c->close(r == 0 ? "aborted: the file ends before byte " + std::to_string(p.offset + p.length)
                    : std::string("aborted: read failed: ") + uv_strerror(static_cast<int>(r)));
    return;
  }
  if (a.check) {
    const Status s = a.check->update(c->read_buf_.get(), static_cast<size_t>(r));
    if (!s.ok()) {
      c->close("aborted: " + a.plan.file->name() + ": segment chunk at byte " + std::to_string(a.check_at) + ": " +
               s.message());
      return;
    }
  }
  a.in_flight = static_cast<size_t>(r);
  c->send_piece_bytes(c->read_buf_.get(), static_cast<size_t>(r));
}

void Connection::send_piece_bytes(const uint8_t* data, size_t n) {
  if (!active_->chunked) {
    write({buf_of(data, n)}, AfterWrite::kPump);
    return;
  }
  size_line_ = chunk_size_line(n);
  write({buf_of(size_line_.data(), size_line_.size()), buf_of(data, n), buf_of(kChunkEnd, 2)}, AfterWrite::kPump);
}

void Connection::write(std::vector<uv_buf_t> bufs, AfterWrite after) {
  if (head_pending_) {
    bufs.insert(bufs.begin(), buf_of(head_.data(), head_.size()));
    head_pending_ = false;
  }
  write_busy_ = true;
  after_write_ = after;
  arm(TimerUse::kWrite, ctx_.options.idle_timeout_s);
  const int r = uv_write(&write_req_, reinterpret_cast<uv_stream_t*>(&tcp_), bufs.data(),
                         static_cast<unsigned>(bufs.size()), on_write);
  if (r < 0) {
    write_busy_ = false;
    close(std::string("aborted: write failed: ") + uv_strerror(r));
  }
}

bool Connection::write_done() {
  write_busy_ = false;
  if (!closing_) return true;
  maybe_free();  // a cancelled request of a closed connection: it may be the last thing it waited for
  return false;
}

void Connection::on_write(uv_write_t* req, int status) {
  auto* c = static_cast<Connection*>(req->data);
  if (!c->write_done()) return;
  if (status < 0) {
    c->close(std::string("aborted: ") + uv_strerror(status));
    return;
  }
  c->arm(TimerUse::kNone, 0);
  switch (c->after_write_) {
    case AfterWrite::kEnd: c->end_response(); return;
    case AfterWrite::kLinger: c->linger(); return;
    case AfterWrite::kPump: break;
  }
  if (c->active_ && c->active_->in_flight > 0) {
    Active& a = *c->active_;
    BodyPiece& p = a.queue.front();
    a.log.bytes += a.in_flight;
    if (p.length == 0) {
      a.queue.pop_front();
    } else {
      p.offset += a.in_flight;
      p.length -= a.in_flight;
      if (p.length == 0) {
        a.queue.pop_front();
        a.check.reset();
      }
    }
    a.in_flight = 0;
  }
  c->pump();
}

void Connection::end_response() {
  Active& a = *active_;
  a.log.status = a.plan.head.status;
  a.log.ms = static_cast<double>(uv_hrtime() - a.start_ns) / 1e6;
  ctx_.log.request(a.log);
  const bool keep = a.plan.head.keep_alive && !stop_after_response_ && !ctx_.stopping;
  active_.reset();
  read_buf_.reset();
  if (!keep) {
    linger();
    return;
  }
  arm(TimerUse::kIdle, ctx_.options.idle_timeout_s);
  handle_input();
  // Everything a half-closed client asked for is answered. Its bytes were
  // all read (it sent its end), so closing cannot reset the connection.
  if (client_done_ && !active_) close("");
}

// Closing at once with unread bytes in the socket would reset the connection
// and could destroy the response in flight: shut the sending side, drain
// what the client still sends, then close.
void Connection::linger() {
  if (lingering_ || closing_) return;
  lingering_ = true;
  arm(TimerUse::kLinger, kLingerSeconds);
  input_.clear();
  if (uv_shutdown(&shutdown_req_, reinterpret_cast<uv_stream_t*>(&tcp_), on_shutdown) != 0) {
    close("");
    return;
  }
  write_busy_ = true;  // the shutdown request is in flight like a write
  resume_reading();
}

void Connection::on_shutdown(uv_shutdown_t* req, int status) {
  auto* c = static_cast<Connection*>(req->data);
  // A half-closed client has nothing left to drain.
  if (c->write_done() && (status < 0 || c->client_done_)) c->close("");
}

void Connection::arm(TimerUse use, double seconds) {
  timer_use_ = use;
  if (use == TimerUse::kNone) {
    uv_timer_stop(&timer_);
    return;
  }
  uv_timer_start(&timer_, on_timer, static_cast<uint64_t>(std::max(0.001, seconds) * 1000), 0);
}

void Connection::on_timer(uv_timer_t* t) {
  auto* c = static_cast<Connection*>(t->data);
  switch (c->timer_use_) {
    case TimerUse::kHeader:
      if (!c->active_) {
        LogLine l;
        l.peer = c->peer_;
        l.note = "header timeout";
        c->respond(std::move(l), error_response(408, "the request headers took too long", false), false);
      }
      return;
    case TimerUse::kHalfClosedWait:
      c->close("aborted: the client closed its side and nothing was sent for " +
               std::to_string(static_cast<int>(c->ctx_.options.idle_timeout_s)) + " s");
      return;
    case TimerUse::kWrite:
      c->close("aborted: no write progress for " + std::to_string(static_cast<int>(c->ctx_.options.idle_timeout_s)) +
               " s (slow client dropped)");
      return;
    case TimerUse::kIdle:
    case TimerUse::kLinger:
    case TimerUse::kNone:
      c->close("");
      return;
  }
}

void Connection::close(const std::string& why) {
  if (closing_) return;
  closing_ = true;
  if (active_) {
    Active& a = *active_;
    a.log.status = a.plan.head.status;
    a.log.ms = static_cast<double>(uv_hrtime() - a.start_ns) / 1e6;
    a.log.note = why.empty() ? "aborted" : why;
    ctx_.log.request(a.log);
  }
  ctx_.live.cancel(this);
  uv_timer_stop(&timer_);
  // A response that ends at the close (HTTP/1.0, unknown length) and is cut
  // would look complete after a FIN: a reset tells the client it is not.
  const bool reset = active_ && active_->until_close && !lingering_;
  if (!reset || uv_tcp_close_reset(&tcp_, on_close) != 0) uv_close(reinterpret_cast<uv_handle_t*>(&tcp_), on_close);
  uv_close(reinterpret_cast<uv_handle_t*>(&timer_), on_close);
}

void Connection::on_close(uv_handle_t* h) {
  auto* c = static_cast<Connection*>(h->data);
  --c->open_handles_;
  c->maybe_free();
}

void Connection::maybe_free() {
  if (open_handles_ > 0 || fs_busy_ || write_busy_) return;
  ServerContext& ctx = ctx_;
  ctx.remove(this);
  delete this;
}

}  // namespace ultron::server
