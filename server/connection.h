// One client connection: reads requests (one at a time; pipelined bytes wait),
// answers each from its plan, streaming file bytes with one uv_fs_read and
// one uv_write in flight (the next read starts when the previous write
// completed), and keeps the connection alive between requests. Timeouts: the
// header timeout from a request's first byte, the idle timeout between
// requests and for a write that makes no progress (a client that stopped
// reading is dropped; nobody else waits for it). The handles are closed
// before the object is freed, and it is freed only once no fs request holds
// its buffer.
#pragma once

#include <uv.h>

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "chunk_check.h"
#include "routes.h"
#include "server_context.h"

namespace ultron::server {

class Connection final : public LiveWaiter {
 public:
  explicit Connection(ServerContext& ctx);
  // Takes the listener's pending connection and starts reading. On failure
  // the connection closes (and frees) itself and this returns false.
  bool accept(uv_stream_t* listener);
  // Over the connection limit: answers 503 and closes.
  void reject();
  // Shutdown: closes at once when idle, else after the response in progress
  // (a live one ends at its next wake-up).
  void stop_gracefully();
  void close(const std::string& why);
  void on_file_changed() override;

  Connection* next = nullptr;  // ServerContext's list
  Connection* prev = nullptr;

 private:
  enum class TimerUse { kNone, kIdle, kHeader, kWrite, kLinger, kHalfClosedWait };
  enum class AfterWrite { kPump, kEnd, kLinger };

  struct Active {
    // User-provided: clang does not see a nested struct with member
    // initializers as default-constructible before the enclosing class is
    // complete, so std::optional<Active>::emplace() would not compile.
    Active() {}
    LogLine log;
    uint64_t start_ns = 0;
    ResponsePlan plan;
    bool send_body = false;
    bool chunked = false;
    bool until_close = false;  // the body ends at the close: a cut one must reset it
    bool body_done = false;
    std::deque<BodyPiece> queue;
    std::unique_ptr<ChunkCheck> check;  // of the file piece at the front, when it is verified
    uint64_t check_at = 0;              // where that chunk starts in the file
    size_t in_flight = 0;               // bytes of the piece at the front being written
  };

  static void on_alloc(uv_handle_t* h, size_t suggested, uv_buf_t* buf);
  static void on_read(uv_stream_t* s, ssize_t n, const uv_buf_t* buf);
  static void on_write(uv_write_t* req, int status);
  static void on_fs_read(uv_fs_t* req);
  static void on_timer(uv_timer_t* t);
  static void on_shutdown(uv_shutdown_t* req, int status);
  static void on_close(uv_handle_t* h);

  void client_done();
  void handle_input();
  void respond(LogLine log, ResponsePlan plan, bool head_only, int http_minor = 1);
  void pump();
  void send_piece_bytes(const uint8_t* data, size_t n);
  void write(std::vector<uv_buf_t> bufs, AfterWrite after);
  bool write_done();  // a write or the shutdown completed; false when the connection is closing
  void end_response();
  void linger();
  void arm(TimerUse use, double seconds);
  void resume_reading();
  void maybe_free();

  ServerContext& ctx_;
  uv_tcp_t tcp_;
  uv_timer_t timer_;
  uv_write_t write_req_;
  uv_fs_t fs_req_;
  uv_shutdown_t shutdown_req_;
  int open_handles_ = 0;
  bool closing_ = false;
  bool reading_ = false;
  bool write_busy_ = false;
  bool fs_busy_ = false;
  bool lingering_ = false;
  bool client_done_ = false;  // the client half-closed: answer what it sent, then close
  bool stop_after_response_ = false;
  bool head_pending_ = false;  // the response head waits to go out with the first body bytes
  TimerUse timer_use_ = TimerUse::kNone;
  AfterWrite after_write_ = AfterWrite::kPump;
  std::string peer_;
  std::string input_;  // received and not yet parsed: a partial or pipelined request
  RequestParser parser_;
  std::optional<Active> active_;
  std::string head_;        // the response head, until its write completed
  std::string size_line_;   // chunked framing of the data being written
  std::unique_ptr<uint8_t[]> read_buf_;  // chunk_size bytes between uv_fs_read and uv_write (untouched pages stay free)
};

}  // namespace ultron::server
