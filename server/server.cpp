#include "server.h"

#include "ultron/net.h"

#include <cmath>
#include <csignal>
#include <cstring>
#include <memory>

#include "connection.h"
#include "socket_address.h"

namespace ultron::server {

void ServerContext::add(Connection* c) {
  c->next = first;
  if (first) first->prev = c;
  first = c;
  ++connections;
}

void ServerContext::remove(Connection* c) {
  if (c->prev) c->prev->next = c->next;
  if (c->next) c->next->prev = c->prev;
  if (first == c) first = c->next;
  --connections;
  if (connections == 0 && on_last_closed) on_last_closed(this);
}

namespace {

class Server;
struct Refresh {
  uv_work_t work;
  Server* server = nullptr;
  std::string root;
  CatalogueLimits limits;
  Result<std::vector<CatalogueEntry>> scan = invalid_argument("not run");
};

class Server {
 public:
  explicit Server(const ServerOptions& o) : options_(o), ctx_(&loop_storage(), o) {}

  Status run() {
    ULTRON_RETURN_IF_ERROR(ctx_.log.open(options_.log));
    ULTRON_ASSIGN_OR_RETURN(std::vector<CatalogueEntry> scan, scan_catalogue(options_.root));
    ctx_.catalogue.update(std::move(scan));
    ULTRON_RETURN_IF_ERROR(listen());
    uv_timer_init(ctx_.loop, &refresh_timer_);
    refresh_timer_.data = this;
    // Rounded up to libuv's millisecond: only 0 means never.
    const auto every = static_cast<uint64_t>(std::ceil(options_.refresh_interval_s * 1000));
    if (every > 0) uv_timer_start(&refresh_timer_, on_refresh_timer, every, every);
    uv_timer_init(ctx_.loop, &shutdown_timer_);
    shutdown_timer_.data = this;
    for (uv_signal_t* s : {&sigterm_, &sigint_}) {
      uv_signal_init(ctx_.loop, s);
      s->data = this;
    }
    uv_signal_start(&sigterm_, on_signal, SIGTERM);
    uv_signal_start(&sigint_, on_signal, SIGINT);
    ctx_.on_last_closed = [](ServerContext* c) { static_cast<Server*>(c->owner)->maybe_finish(); };
    ctx_.owner = this;
    uv_run(ctx_.loop, UV_RUN_DEFAULT);
    ctx_.log.message("stopped");
    return ok_status();
  }

  ~Server() {
    // Whatever is still open (a failed start) is closed before the loop goes.
    uv_walk(ctx_.loop, [](uv_handle_t* h, void*) {
      if (!uv_is_closing(h)) uv_close(h, nullptr);
    }, nullptr);
    uv_run(ctx_.loop, UV_RUN_DEFAULT);
    uv_loop_close(ctx_.loop);
  }

 private:
  uv_loop_t& loop_storage() {
    uv_loop_init(&loop_);
    return loop_;
  }

  Status listen() {
    uv_tcp_init(ctx_.loop, &listener_);
    listener_.data = this;
    // A name (localhost) as well as an address; IPv4 first, as most clients
    // mean it by "localhost".
    Result<sockaddr_storage> resolved = resolve_tcp_address(options_.host, options_.port, true);
    if (!resolved.ok()) return resolved.status().with_context("--listen");
    const sockaddr_storage addr = *resolved;
    int r = uv_tcp_bind(&listener_, reinterpret_cast<const sockaddr*>(&addr), 0);
    if (r == 0) r = uv_listen(reinterpret_cast<uv_stream_t*>(&listener_), 4096, on_connection);
    if (r != 0)
      return Status(ErrorCode::kIoError, "cannot listen on " + options_.host + ":" + std::to_string(options_.port) + ": " + uv_strerror(r));
    sockaddr_storage bound;
    int len = sizeof bound;
    uv_tcp_getsockname(&listener_, reinterpret_cast<sockaddr*>(&bound), &len);
    ctx_.log.message("serving " + std::to_string(ctx_.catalogue.size()) + " files from " + options_.root + " on http://" +
                     address_text(bound) + "/");
    return ok_status();
  }

  static void on_connection(uv_stream_t* listener, int status) {
    auto* s = static_cast<Server*>(listener->data);
    if (status < 0 || s->ctx_.stopping) return;
    auto* c = new Connection(s->ctx_);
    if (c->accept(listener) && s->ctx_.connections > s->options_.max_connections) c->reject();
  }

  static void on_refresh_timer(uv_timer_t* t) {
    auto* s = static_cast<Server*>(t->data);
    if (s->refresh_ || s->ctx_.stopping) return;
    s->refresh_ = std::make_unique<Refresh>();
    s->refresh_->root = s->options_.root;
    s->refresh_->server = s;
    s->refresh_->work.data = s->refresh_.get();
    uv_queue_work(
        s->ctx_.loop, &s->refresh_->work,
        [](uv_work_t* w) {  // on the thread pool: the directory walk never blocks the loop
          auto* r = static_cast<Refresh*>(w->data);
          r->scan = scan_catalogue(r->root, r->limits);
        },
        [](uv_work_t* w, int) {
          Server* srv = static_cast<Refresh*>(w->data)->server;
          std::unique_ptr<Refresh> r = std::move(srv->refresh_);
          if (r->scan.ok()) {
            srv->ctx_.catalogue.update(std::move(r->scan).value());
          } else {
            srv->ctx_.log.message("catalogue refresh failed: " + r->scan.status().message());
          }
        });
  }

  static void on_signal(uv_signal_t* sig, int) { static_cast<Server*>(sig->data)->begin_shutdown(); }

  void begin_shutdown() {
    if (ctx_.stopping) return;
    ctx_.stopping = true;
    ctx_.log.message("stopping: " + std::to_string(ctx_.connections) + " connections open");
    uv_close(reinterpret_cast<uv_handle_t*>(&listener_), nullptr);
    uv_timer_stop(&refresh_timer_);
    for (Connection* c = ctx_.first; c;) {
      Connection* next = c->next;  // a connection closes asynchronously; the list holds until then
      c->stop_gracefully();
      c = next;
    }
    ctx_.live.wake_all();
    uv_timer_start(&shutdown_timer_, on_shutdown_timer, static_cast<uint64_t>(options_.shutdown_timeout_s * 1000), 0);
    maybe_finish();
  }

  static void on_shutdown_timer(uv_timer_t* t) {
    auto* s = static_cast<Server*>(t->data);
    for (Connection* c = s->ctx_.first; c; c = c->next) c->close("aborted: shutdown timeout");
  }

  void maybe_finish() {
    if (!ctx_.stopping || ctx_.connections > 0 || finished_) return;
    finished_ = true;
    for (uv_handle_t* h : {reinterpret_cast<uv_handle_t*>(&refresh_timer_), reinterpret_cast<uv_handle_t*>(&shutdown_timer_),
                           reinterpret_cast<uv_handle_t*>(&sigterm_), reinterpret_cast<uv_handle_t*>(&sigint_)})
      uv_close(h, nullptr);
    ctx_.live.close();
  }

  const ServerOptions& options_;
  uv_loop_t loop_;
  ServerContext ctx_;
  uv_tcp_t listener_;
  uv_timer_t refresh_timer_;
  uv_timer_t shutdown_timer_;
  uv_signal_t sigterm_, sigint_;
  std::unique_ptr<Refresh> refresh_;
  bool finished_ = false;
};

}  // namespace

Status run_server(const ServerOptions& options) {
  std::signal(SIGPIPE, SIG_IGN);  // a client gone mid-write is an error value, not a signal
  auto server = std::make_unique<Server>(options);
  return server->run();
}

}  // namespace ultron::server
