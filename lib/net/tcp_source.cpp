// TcpByteSource: a libuv loop on a thread of its own owns the socket; the
// parser's thread takes bytes out of a bounded buffer. When the buffer is
// full the loop stops reading (uv_read_stop), the kernel's receive window
// fills and TCP slows the producer down; reading resumes once the parser has
// taken half. Only uv_async_send crosses threads, as libuv requires.
#include <arpa/inet.h>
#include <sys/socket.h>
#include <uv.h>

#include <algorithm>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>

#include "byte_fifo.h"
#include "ultron/net.h"

namespace ultron {
namespace {

std::string address_text(const sockaddr_storage& sa) {
  char host[64] = "?";
  int port = 0;
  if (sa.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&sa);
    uv_ip4_name(a, host, sizeof host);
    port = ntohs(a->sin_port);
    return std::string(host) + ":" + std::to_string(port);
  }
  const auto* a = reinterpret_cast<const sockaddr_in6*>(&sa);
  uv_ip6_name(a, host, sizeof host);
  port = ntohs(a->sin6_port);
  return "[" + std::string(host) + "]:" + std::to_string(port);
}

}  // namespace

struct TcpByteSource::Impl {
  TcpEndpoint endpoint;
  TcpSourceOptions options;
  std::string name;

  // Loop-thread state. Every handle is embedded here and Impl is freed only
  // after the loop has closed them all and returned (close before free).
  uv_loop_t loop;
  uv_tcp_t server;
  uv_tcp_t client;
  bool client_started = false;  // uv_tcp_init was called on `client`
  uv_connect_t connect_request;  // one-shot; lives until on_connect (it is a member)
  uv_async_t wake;               // the reader made room, or the source is being destroyed
  uv_poll_t stop_poll;           // the stop signal's pipe became readable
  // One read buffer is enough: libuv calls alloc, read(2) and the read
  // callback in a row, and the callback copies the bytes out.
  std::vector<char> read_buffer = std::vector<char>(1 << 16);
  std::thread thread;

  // Shared with the reading thread, under `mutex`.
  std::mutex mutex;
  std::condition_variable arrived;
  net::ByteFifo fifo;
  bool paused = false;        // the loop stopped reading: the buffer was full
  bool resume_asked = false;  // the reader took enough: read again
  bool eof = false;
  bool cancelled = false;
  bool shutting_down = false;
  Status failure;
  uint64_t pauses = 0;

  // libuv's code says what went wrong; errno is not its answer.
  Status fail_now(const std::string& what, int code) {
    return Status(ErrorCode::kIoError, endpoint.url + ": " + what + ": " + uv_strerror(code));
  }

  // Loop thread: records a failure the reader will return after the bytes before it.
  void fail(const std::string& what, int code) {
    std::lock_guard<std::mutex> lock(mutex);
    if (failure.ok()) failure = Status(ErrorCode::kIoError, name + ": " + what + ": " + uv_strerror(code));
    arrived.notify_all();
  }

  void close_client() {
    if (client_started && !uv_is_closing(reinterpret_cast<uv_handle_t*>(&client)))
      uv_close(reinterpret_cast<uv_handle_t*>(&client), nullptr);
  }

  void close_everything() {
    uv_walk(
        &loop,
        [](uv_handle_t* h, void*) {
          if (!uv_is_closing(h)) uv_close(h, nullptr);
        },
        nullptr);
  }

  void start_reading() {
    const int r = uv_read_start(reinterpret_cast<uv_stream_t*>(&client), on_alloc, on_read);
    if (r < 0) {
      fail("cannot read", r);
      close_client();
    }
  }

  static Impl* of(const void* handle_data) { return static_cast<Impl*>(const_cast<void*>(handle_data)); }

  static void on_alloc(uv_handle_t* h, size_t, uv_buf_t* buf) {
    Impl* s = of(h->data);
    *buf = uv_buf_init(s->read_buffer.data(), static_cast<unsigned>(s->read_buffer.size()));
  }

  static ssize_t pending_error(uv_stream_t* stream, ssize_t otherwise) {
    uv_os_fd_t fd;
    int error = 0;
    socklen_t length = sizeof error;
    if (uv_fileno(reinterpret_cast<uv_handle_t*>(stream), &fd) != 0 ||
        ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length) != 0 || error == 0)
      return otherwise;
    return uv_translate_sys_error(error);
  }

  static void on_read(uv_stream_t* stream, ssize_t nread, const uv_buf_t* buf) {
    Impl* s = of(stream->data);
    if (nread > 0) {
      std::lock_guard<std::mutex> lock(s->mutex);
      s->fifo.append(reinterpret_cast<const uint8_t*>(buf->base), static_cast<size_t>(nread));
      s->arrived.notify_all();
      if (s->fifo.size() >= s->options.buffer_bytes) {
        uv_read_stop(stream);
        s->paused = true;
        ++s->pauses;
      }
      return;
    }
    if (nread == 0) return;  // EAGAIN: nothing this time
    // A close ends the stream, and the parser tells whether it ended between
    // frames or inside one. A reset is never a clean end, even between
    // frames: the kernel drops what it had received and not yet handed over,
    // so the frames that were lost are unknown. libuv reports a reset that
    // arrives with a hang-up after a short read as UV_EOF, so the socket's
    // pending error tells the two apart.
    if (nread == UV_EOF) nread = pending_error(stream, nread);
    if (nread == UV_EOF) {
      std::lock_guard<std::mutex> lock(s->mutex);
      s->eof = true;
      s->arrived.notify_all();
    } else {
      s->fail("read failed", static_cast<int>(nread));
    }
    s->close_client();
  }

  static void on_connection(uv_stream_t* server, int status) {
    Impl* s = of(server->data);
    if (status < 0) return s->fail("accept failed", status);
    uv_tcp_init(&s->loop, &s->client);
    s->client.data = s;
    s->client_started = true;
    const int r = uv_accept(server, reinterpret_cast<uv_stream_t*>(&s->client));
    if (r < 0) {
      s->fail("accept failed", r);
      s->close_client();
      return;
    }
    // One producer per stream: stop listening, later connections are refused.
    uv_close(reinterpret_cast<uv_handle_t*>(server), nullptr);
    s->start_reading();
  }

  static void on_connect(uv_connect_t* request, int status) {
    Impl* s = of(request->data);
    if (status < 0) {
      s->fail("cannot connect", status);
      s->close_client();
      return;
    }
    s->start_reading();
  }

  static void on_wake(uv_async_t* async) {
    Impl* s = of(async->data);
    std::unique_lock<std::mutex> lock(s->mutex);
    if (s->shutting_down) {
      lock.unlock();
      s->close_everything();  // the loop returns once they are closed
      return;
    }
    if (!s->resume_asked) return;
    s->resume_asked = false;
    s->paused = false;
    const bool open = s->client_started && !uv_is_closing(reinterpret_cast<uv_handle_t*>(&s->client)) && !s->eof;
    lock.unlock();
    if (open) s->start_reading();
  }

  static void on_stop(uv_poll_t* poll, int, int) {
    Impl* s = of(poll->data);
    uv_poll_stop(poll);  // the pipe stays readable: one callback is enough
    {
      std::lock_guard<std::mutex> lock(s->mutex);
      s->cancelled = true;
      s->arrived.notify_all();
    }
    s->close_client();
    if (!uv_is_closing(reinterpret_cast<uv_handle_t*>(&s->server)) && s->endpoint.mode == TcpEndpoint::Mode::kListen)
      uv_close(reinterpret_cast<uv_handle_t*>(&s->server), nullptr);
  }

  // Before the thread starts, on the caller's thread: resolve, then listen or
  // start connecting.
  Status start() {
    wake.data = this;
    ULTRON_RETURN_IF_ERROR(uv_async_init(&loop, &wake, on_wake) == 0 ? ok_status() : io_error(name + ": uv_async_init failed"));
    if (options.stop && options.stop->fd() >= 0) {
      stop_poll.data = this;
      int r = uv_poll_init(&loop, &stop_poll, options.stop->fd());
      if (r == 0) r = uv_poll_start(&stop_poll, UV_READABLE, on_stop);
      if (r < 0) return fail_now("cannot watch the stop signal", r);
    }
    Result<sockaddr_storage> resolved =
        resolve_tcp_address(endpoint.host, endpoint.port, endpoint.mode == TcpEndpoint::Mode::kListen);
    if (!resolved.ok()) return resolved.status().with_context(endpoint.url);
    const sockaddr_storage address = *resolved;
    int r;
    const sockaddr* sa = reinterpret_cast<const sockaddr*>(&address);

    if (endpoint.mode == TcpEndpoint::Mode::kListen) {
      uv_tcp_init(&loop, &server);
      server.data = this;
      r = uv_tcp_bind(&server, sa, 0);
      if (r == 0) r = uv_listen(reinterpret_cast<uv_stream_t*>(&server), 1, on_connection);
      if (r < 0) return fail_now("cannot listen", r);
      sockaddr_storage bound{};
      int len = sizeof bound;
      if (uv_tcp_getsockname(&server, reinterpret_cast<sockaddr*>(&bound), &len) == 0)
        name = "tcp://" + address_text(bound);
      return ok_status();
    }
    uv_tcp_init(&loop, &client);
    client.data = this;
    client_started = true;
    connect_request.data = this;
    r = uv_tcp_connect(&connect_request, &client, sa, on_connect);
    if (r < 0) return fail_now("cannot connect", r);
    return ok_status();
  }

  // Closes whatever start() opened and lets the loop finish the closes.
  void abandon() {
    close_everything();
    uv_run(&loop, UV_RUN_DEFAULT);
    uv_loop_close(&loop);
  }
};

TcpByteSource::TcpByteSource() : impl_(std::make_unique<Impl>()) {}

Result<std::unique_ptr<TcpByteSource>> TcpByteSource::open(const TcpEndpoint& endpoint, TcpSourceOptions options) {
  std::unique_ptr<TcpByteSource> source(new TcpByteSource());
  Impl& s = *source->impl_;
  s.endpoint = endpoint;
  s.options = options;
  s.options.buffer_bytes = std::max<size_t>(s.options.buffer_bytes, 1);
  s.name = endpoint.url;
  if (const int r = uv_loop_init(&s.loop); r < 0) {
    source->impl_.reset();  // nothing to close yet
    return Status(ErrorCode::kIoError, endpoint.url + ": uv_loop_init: " + uv_strerror(r));
  }
  if (Status st = s.start(); !st.ok()) {
    s.abandon();
    source->impl_.reset();
    return st;
  }
  s.thread = std::thread([&s] { uv_run(&s.loop, UV_RUN_DEFAULT); });
  return source;
}

TcpByteSource::~TcpByteSource() {
  if (!impl_) return;  // open() failed and already cleaned up
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->shutting_down = true;
  }
  uv_async_send(&impl_->wake);
  impl_->thread.join();
  uv_loop_close(&impl_->loop);
}

Result<size_t> TcpByteSource::read(uint8_t* dst, size_t capacity) {
  Impl& s = *impl_;
  std::unique_lock<std::mutex> lock(s.mutex);
  for (;;) {
    // The poll watcher wakes us at once; the time-out only guards a stop
    // signal without a pipe.
    if (s.cancelled || (s.options.stop && s.options.stop->requested())) return StopSignal::cancelled(s.name);
    if (!s.fifo.empty()) break;
    if (!s.failure.ok()) return s.failure;
    if (s.eof) return size_t{0};
    s.arrived.wait_for(lock, std::chrono::milliseconds(250));
  }
  const size_t n = s.fifo.take(dst, capacity);
  if (s.paused && !s.resume_asked && s.fifo.size() <= s.options.buffer_bytes / 2) {
    s.resume_asked = true;
    uv_async_send(&s.wake);
  }
  return n;
}

std::string TcpByteSource::name() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->name;
}

uint64_t TcpByteSource::pauses() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->pauses;
}

}  // namespace ultron
