// Load client for ultron-server (bench/server_load.sh runs it): N concurrent
// clients on loopback, each streaming one response (a file, a live file as it
// grows, or a live splice), every byte checked against the expected .ult. It
// reports throughput, time to first segment (p50/p99/max), for live runs the
// delay from a segment's append (the writer's log) to its delivery, and the
// server's peak RSS (sampled from /proc). Exit 1 if any client failed.
#include <sys/resource.h>
#include <uv.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "http_client.h"

namespace {

uint32_t le32(const uint8_t* p) { return p[0] | p[1] << 8 | p[2] << 16 | static_cast<uint32_t>(p[3]) << 24; }
uint64_t le64(const uint8_t* p) { return le32(p) | static_cast<uint64_t>(le32(p + 4)) << 32; }
constexpr uint32_t kSegm = 0x4d474553;  // "SEGM"

// The expected file, walked once: where its prefix ends and each segment is.
struct Expected {
  std::vector<uint8_t> bytes;
  uint64_t prefix_end = 0;
  struct Seg {
    uint64_t number, offset, size;
  };
  std::vector<Seg> segments;
  std::map<uint64_t, size_t> by_number;
  bool load(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    uint64_t at = 8;
    while (at + 16 <= bytes.size()) {
      const uint64_t size = 16 + static_cast<uint64_t>(le32(&bytes[at]));
      if (at + size > bytes.size()) break;
      if (le32(&bytes[at + 4]) == kSegm) {
        if (segments.empty()) prefix_end = at;
        by_number[le64(&bytes[at + 8])] = segments.size();
        segments.push_back({le64(&bytes[at + 8]), at, size});
      }
      at += size;
    }
    return !segments.empty();
  }
};

enum class Mode { kRaw, kSplice };

// Checks a body as it arrives. Raw: the expected bytes exactly. Splice: the
// prefix, then whole segment chunks equal to the expected ones with
// consecutive numbers up to the last, then an index and a footer.
class Verifier {
 public:
  Verifier(const Expected& e, Mode m) : e_(e), mode_(m) {}
  std::string error;
  std::vector<std::pair<uint64_t, uint64_t>> segment_times;  // number, ns when complete

  bool feed(const uint8_t* p, size_t n, uint64_t now) {
    for (size_t i = 0; i < n && error.empty();) i += mode_ == Mode::kRaw ? raw(p + i, n - i, now) : splice(p + i, n - i, now);
    return error.empty();
  }
  bool finish() {
    if (!error.empty()) return false;
    if (mode_ == Mode::kRaw && pos_ != e_.bytes.size()) error = "raw body ends at " + std::to_string(pos_);
    if (mode_ == Mode::kSplice && (!saw_footer_ || last_ != e_.segments.back().number || chunk_left_ != 0))
      error = "splice did not end with segment " + std::to_string(e_.segments.back().number) + " and a footer";
    return error.empty();
  }

 private:
  size_t raw(const uint8_t* p, size_t n, uint64_t now) {
    if (pos_ + n > e_.bytes.size() || std::memcmp(p, &e_.bytes[pos_], n) != 0) {
      error = "raw body differs near byte " + std::to_string(pos_);
      return n;
    }
    const uint64_t end = pos_ + n;
    while (next_seg_ < e_.segments.size() && e_.segments[next_seg_].offset + e_.segments[next_seg_].size <= end)
      segment_times.emplace_back(e_.segments[next_seg_++].number, now);
    pos_ = end;
    return n;
  }
  size_t splice(const uint8_t* p, size_t n, uint64_t now) {
    if (pos_ < e_.prefix_end) {  // the prefix, byte for byte
      const size_t k = std::min<uint64_t>(n, e_.prefix_end - pos_);
      if (std::memcmp(p, &e_.bytes[pos_], k) != 0) error = "prefix differs";
      pos_ += k;
      return k;
    }
    if (chunk_left_ == 0) {  // a chunk header (8 bytes), then its number for a segment (8 more)
      const size_t want = head_.size() < 8 ? 8 : 16;
      const size_t k = std::min(n, want - head_.size());
      head_.insert(head_.end(), p, p + k);
      pos_ += k;
      if (head_.size() < want) return k;
      const uint32_t type = le32(&head_[4]);
      if (type == kSegm && head_.size() == 8) return k;  // read its number too
      const uint64_t size = 16 + static_cast<uint64_t>(le32(&head_[0]));
      if (saw_footer_) error = "bytes after the footer";
      if (type == kSegm) {
        const uint64_t number = le64(&head_[8]);
        auto it = e_.by_number.find(number);
        if (it == e_.by_number.end() || (started_ && number != last_ + 1) || e_.segments[it->second].size != size) {
          error = "unexpected segment " + std::to_string(number);
          return k;
        }
        seg_ = &e_.segments[it->second];
        if (std::memcmp(head_.data(), &e_.bytes[seg_->offset], 16) != 0) error = "segment header differs";
        chunk_at_ = 16;
        last_ = number;
        started_ = true;
      } else {
        seg_ = nullptr;
        chunk_at_ = 8;
        saw_footer_ = type == 0x746f6f66;  // "foot"
      }
      chunk_left_ = size - chunk_at_;
      head_.clear();
      return k;
    }
    const size_t k = std::min<uint64_t>(n, chunk_left_);
    if (seg_ && std::memcmp(p, &e_.bytes[seg_->offset + chunk_at_], k) != 0) error = "segment bytes differ";
    chunk_at_ += k;
    chunk_left_ -= k;
    pos_ += k;
    if (chunk_left_ == 0 && seg_) segment_times.emplace_back(seg_->number, now);
    return k;
  }

  const Expected& e_;
  Mode mode_;
  uint64_t pos_ = 0;
  size_t next_seg_ = 0;
  std::vector<uint8_t> head_;
  uint64_t chunk_left_ = 0, chunk_at_ = 0, last_ = 0;
  bool started_ = false, saw_footer_ = false;
  const Expected::Seg* seg_ = nullptr;
};

struct Run;

struct Client {
  Run* run = nullptr;
  uv_tcp_t tcp;
  uv_connect_t connect;
  uv_write_t write;
  std::unique_ptr<Verifier> verifier;
  ultron::cli::HttpResponseParser parser;
  std::vector<uint8_t> body;
  uint64_t start_ns = 0, connected_ns = 0, first_byte_ns = 0, first_segment_ns = 0, end_ns = 0, bytes = 0;
  bool done = false, ok = false;
  std::string error;
};

struct Run {
  uv_loop_t* loop;
  std::string request;
  Expected expected;
  Mode mode = Mode::kRaw;
  std::vector<std::unique_ptr<Client>> clients;
  size_t finished = 0;
  int server_pid = 0;
  uint64_t peak_rss_kb = 0;
  uv_timer_t sampler, deadline;
  char buffer[1 << 16];
};

uint64_t rss_kb(int pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::strtoull(line.c_str() + 6, nullptr, 10);
  return 0;
}

void finish(Client* c, const std::string& error) {
  if (c->done) return;
  c->done = true;
  c->end_ns = uv_hrtime();
  if (error.empty()) {
    ultron::Status s = c->parser.finish();
    if (!s.ok()) c->error = s.message();
    else if (c->parser.status() != 200) c->error = "status " + std::to_string(c->parser.status());
    else if (!c->verifier->finish()) c->error = c->verifier->error;
    c->ok = c->error.empty();
  } else {
    c->error = error;
  }
  uv_close(reinterpret_cast<uv_handle_t*>(&c->tcp), nullptr);
  if (++c->run->finished == c->run->clients.size()) {
    uv_timer_stop(&c->run->sampler);
    uv_timer_stop(&c->run->deadline);
  }
}

void on_read(uv_stream_t* s, ssize_t n, const uv_buf_t* buf) {
  auto* c = static_cast<Client*>(s->data);
  if (n < 0) {
    finish(c, n == UV_EOF ? "" : uv_strerror(static_cast<int>(n)));
    return;
  }
  c->body.clear();
  ultron::Status st = c->parser.feed(reinterpret_cast<const uint8_t*>(buf->base), static_cast<size_t>(n), c->body);
  if (!st.ok()) return finish(c, st.message());
  const uint64_t now = uv_hrtime();
  if (!c->first_byte_ns) c->first_byte_ns = now;
  c->bytes += c->body.size();
  if (!c->verifier->feed(c->body.data(), c->body.size(), now)) return finish(c, c->verifier->error);
  if (!c->first_segment_ns && !c->verifier->segment_times.empty()) c->first_segment_ns = now;
}

void on_connect(uv_connect_t* req, int status) {
  auto* c = static_cast<Client*>(req->data);
  if (status < 0) return finish(c, std::string("connect: ") + uv_strerror(status));
  c->connected_ns = uv_hrtime();
  uv_buf_t b = uv_buf_init(const_cast<char*>(c->run->request.data()), static_cast<unsigned>(c->run->request.size()));
  uv_write(&c->write, reinterpret_cast<uv_stream_t*>(&c->tcp), &b, 1, [](uv_write_t* w, int st) {
    if (st < 0) finish(static_cast<Client*>(w->data), std::string("write: ") + uv_strerror(st));
  });
  uv_read_start(
      reinterpret_cast<uv_stream_t*>(&c->tcp),
      [](uv_handle_t* h, size_t, uv_buf_t* out) {
        Run* r = static_cast<Client*>(h->data)->run;
        *out = uv_buf_init(r->buffer, sizeof r->buffer);
      },
      on_read);
}

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

std::string arg(int argc, char** argv, const char* name, const char* fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string label = arg(argc, argv, "--label", "load");
  const int port = std::atoi(arg(argc, argv, "--port", "8080").c_str());
  const std::string path = arg(argc, argv, "--path", "/x.ult");
  const size_t n = std::strtoul(arg(argc, argv, "--clients", "1000").c_str(), nullptr, 10);
  const double timeout = std::atof(arg(argc, argv, "--timeout", "60").c_str());
  const std::string times_file = arg(argc, argv, "--segment-times", "");
  Run run;
  run.loop = uv_default_loop();
  run.mode = arg(argc, argv, "--mode", "raw") == "splice" ? Mode::kSplice : Mode::kRaw;
  run.server_pid = std::atoi(arg(argc, argv, "--server-pid", "0").c_str());
  if (!run.expected.load(arg(argc, argv, "--expect", ""))) {
    std::fprintf(stderr, "server_load: --expect FILE: not a .ult with segments\n");
    return 2;
  }
  run.request = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  sockaddr_in addr;
  uv_ip4_addr("127.0.0.1", port, &addr);

  uv_timer_init(run.loop, &run.sampler);
  run.sampler.data = &run;
  uv_timer_start(&run.sampler, [](uv_timer_t* t) {
    Run* r = static_cast<Run*>(t->data);
    if (r->server_pid) r->peak_rss_kb = std::max(r->peak_rss_kb, rss_kb(r->server_pid));
  }, 0, 50);
  uv_timer_init(run.loop, &run.deadline);
  run.deadline.data = &run;
  uv_timer_start(&run.deadline, [](uv_timer_t* t) {
    Run* r = static_cast<Run*>(t->data);
    for (auto& c : r->clients) finish(c.get(), "timed out");
  }, static_cast<uint64_t>(timeout * 1000), 0);

  const uint64_t t0 = uv_hrtime();
  for (size_t i = 0; i < n; ++i) {
    auto c = std::make_unique<Client>();
    c->run = &run;
    c->verifier = std::make_unique<Verifier>(run.expected, run.mode);
    uv_tcp_init(run.loop, &c->tcp);
    c->tcp.data = c->connect.data = c->write.data = c.get();
    c->start_ns = uv_hrtime();
    const int r = uv_tcp_connect(&c->connect, &c->tcp, reinterpret_cast<const sockaddr*>(&addr), on_connect);
    Client* raw = c.get();
    run.clients.push_back(std::move(c));
    if (r < 0) finish(raw, std::string("connect: ") + uv_strerror(r));
  }
  uv_run(run.loop, UV_RUN_DEFAULT);
  const double wall = static_cast<double>(uv_hrtime() - t0) / 1e9;

  // Appends from the writer: segment number -> monotonic ns (same clock as uv_hrtime).
  std::map<uint64_t, uint64_t> appended;
  if (!times_file.empty()) {
    std::ifstream f(times_file);
    uint64_t num, ns;
    while (f >> num >> ns) appended[num] = ns;
  }
  std::vector<double> ttfs, delivery, connect, first_byte;
  uint64_t bytes = 0;
  size_t ok = 0;
  std::map<std::string, size_t> errors;
  for (const auto& c : run.clients) {
    bytes += c->bytes;
    if (!c->ok) {
      ++errors[c->error];
      continue;
    }
    ++ok;
    ttfs.push_back(static_cast<double>(c->first_segment_ns - c->start_ns) / 1e6);
    connect.push_back(static_cast<double>(c->connected_ns - c->start_ns) / 1e6);
    first_byte.push_back(static_cast<double>(c->first_byte_ns - c->start_ns) / 1e6);
    for (const auto& [num, ns] : c->verifier->segment_times) {
      auto a = appended.find(num);
      // Segments appended after the client connected: how long until it had them.
      if (a != appended.end() && a->second > c->start_ns && ns >= a->second)
        delivery.push_back(static_cast<double>(ns - a->second) / 1e6);
    }
  }
  std::printf("%s: %zu clients, %zu received every byte; %.1f MB in %.2f s = %.1f MB/s, %.0f responses/s\n",
              label.c_str(), n, ok, bytes / 1e6, wall, bytes / 1e6 / wall, ok / wall);
  std::printf("%s: time to first segment ms: p50 %.1f, p99 %.1f, max %.1f (connected: p50 %.1f, p99 %.1f; first "
              "body byte: p50 %.1f, p99 %.1f)\n",
              label.c_str(), pct(ttfs, 0.5), pct(ttfs, 0.99), pct(ttfs, 1.0), pct(connect, 0.5), pct(connect, 0.99),
              pct(first_byte, 0.5), pct(first_byte, 0.99));
  if (!delivery.empty())
    std::printf("%s: segment delivery after its append ms (%zu deliveries): p50 %.1f, p99 %.1f, max %.1f\n",
                label.c_str(), delivery.size(), pct(delivery, 0.5), pct(delivery, 0.99), pct(delivery, 1.0));
  rusage self;
  getrusage(RUSAGE_SELF, &self);
  const double cpu = self.ru_utime.tv_sec + self.ru_stime.tv_sec + (self.ru_utime.tv_usec + self.ru_stime.tv_usec) / 1e6;
  if (run.server_pid) std::printf("%s: server RSS peak %.1f MB\n", label.c_str(), run.peak_rss_kb / 1024.0);
  std::printf("%s: load client CPU %.2f s\n", label.c_str(), cpu);
  for (const auto& [e, count] : errors) std::printf("%s: FAILED %zu clients: %s\n", label.c_str(), count, e.c_str());
  uv_loop_close(run.loop);
  return ok == n ? 0 : 1;
}
