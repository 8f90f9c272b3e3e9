// The other end of the live CLI tests, as a small native program (Python
// takes seconds to start on a loaded machine).
//
//   live_peer send FRAMES.ply (--connect HOST:PORT | --listen PORT_FILE | --stdout) [options]
//     Sends a stream of concatenated PLY frames the way a reconstruction process
//     does. --seed N, --max-write BYTES (random-sized writes, default 20000),
//     --max-pause-us US (a random pause after a quarter of the writes),
//     --count N (the first N frames), --untimed (hides `comment time` so the
//     encoder stamps arrival times; same length), --die-in-frame K (sends half
//     of frame K, then exits 3 without closing anything), --reset-in-frame K
//     (sends half of frame K, then resets the connection: RST, not FIN),
//     --quiet-after S (then
//     stays connected and silent for S seconds). --listen writes the port it
//     chose to PORT_FILE (whole, by rename) and serves one connection.
//   live_peer receive PORT_FILE OUT
//     Listens on 127.0.0.1 (port in PORT_FILE), accepts one connection and
//     writes everything it receives to OUT.
#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

[[noreturn]] void die(const std::string& why) {
  std::fprintf(stderr, "live_peer: %s\n", why.c_str());
  std::exit(1);
}

std::vector<char> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) die("cannot read " + path);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Where each frame starts: every "ply\nformat " (binary data never holds it in the test streams).
std::vector<size_t> frame_starts(const std::vector<char>& d) {
  static const std::string kMagic = "ply\nformat ";
  std::vector<size_t> starts;
  for (auto it = d.begin(); (it = std::search(it, d.end(), kMagic.begin(), kMagic.end())) != d.end(); it += 4)
    starts.push_back(static_cast<size_t>(it - d.begin()));
  return starts;
}

void write_all(int fd, const char* p, size_t n) {
  while (n > 0) {
    const ssize_t w = ::send(fd, p, n, MSG_NOSIGNAL);
    if (w < 0 && errno == ENOTSOCK) {
      const ssize_t v = ::write(fd, p, n);
      if (v < 0 && errno == EINTR) continue;
      if (v <= 0) die(std::string("write failed: ") + std::strerror(errno));
      p += v;
      n -= static_cast<size_t>(v);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) die(std::string("send failed: ") + std::strerror(errno));
    p += w;
    n -= static_cast<size_t>(w);
  }
}

int listen_loopback(const std::string& port_file) {
  const int s = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(s, 1) != 0 ||
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0)
    die(std::string("cannot listen: ") + std::strerror(errno));
  const std::string tmp = port_file + ".tmp";
  std::ofstream(tmp) << ntohs(a.sin_port) << "\n";
  if (std::rename(tmp.c_str(), port_file.c_str()) != 0) die("cannot write " + port_file);
  const int c = ::accept4(s, nullptr, nullptr, SOCK_CLOEXEC);
  if (c < 0) die(std::string("accept failed: ") + std::strerror(errno));
  ::close(s);
  return c;
}

int connect_to(const std::string& host_port) {
  const size_t colon = host_port.rfind(':');
  if (colon == std::string::npos) die("expected HOST:PORT, not " + host_port);
  addrinfo hints{}, *found = nullptr;
  hints.ai_socktype = SOCK_STREAM;
  if (::getaddrinfo(host_port.substr(0, colon).c_str(), host_port.substr(colon + 1).c_str(), &hints, &found) != 0)
    die("cannot resolve " + host_port);
  const int s = ::socket(found->ai_family, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (::connect(s, found->ai_addr, found->ai_addrlen) != 0) die("cannot connect to " + host_port);
  ::freeaddrinfo(found);
  return s;
}

int send_frames(int argc, char** argv) {
  if (argc < 3) die("send FRAMES.ply (--connect HOST:PORT | --listen PORT_FILE | --stdout) [options]");
  std::vector<char> data = read_file(argv[2]);
  std::string connect, listen;
  bool to_stdout = false, untimed = false;
  unsigned seed = 1;
  size_t max_write = 20000;
  long max_pause_us = 0, count = -1, die_in = -1, reset_in = -1;
  double quiet_after = 0;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] {
      if (i + 1 >= argc) die(a + " needs a value");
      return std::string(argv[++i]);
    };
    if (a == "--connect") connect = value();
    else if (a == "--listen") listen = value();
    else if (a == "--stdout") to_stdout = true;
    else if (a == "--seed") seed = static_cast<unsigned>(std::stoul(value()));
    else if (a == "--max-write") max_write = std::stoul(value());
    else if (a == "--max-pause-us") max_pause_us = std::stol(value());
    else if (a == "--count") count = std::stol(value());
    else if (a == "--untimed") untimed = true;
    else if (a == "--die-in-frame") die_in = std::stol(value());
    else if (a == "--reset-in-frame") reset_in = std::stol(value());
    else if (a == "--quiet-after") quiet_after = std::stod(value());
    else die("unknown option " + a);
  }
  if (untimed) {
    static const std::string kFrom = "\ncomment time ", kTo = "\ncomment xxxx ";
    for (auto it = data.begin(); (it = std::search(it, data.end(), kFrom.begin(), kFrom.end())) != data.end();)
      it = std::copy(kTo.begin(), kTo.end(), it);
  }
  std::vector<size_t> starts = frame_starts(data);
  if (starts.empty()) die("no PLY frame in " + std::string(argv[2]));
  std::vector<size_t> ends(starts.begin() + 1, starts.end());
  ends.push_back(data.size());
  if (count >= 0 && static_cast<size_t>(count) < starts.size()) {
    starts.resize(static_cast<size_t>(count));
    ends.resize(static_cast<size_t>(count));
  }
  const int fd = to_stdout ? STDOUT_FILENO : !listen.empty() ? listen_loopback(listen) : connect_to(connect);
  std::mt19937 rng(seed);
  for (size_t k = 0; k < starts.size(); ++k) {
    size_t at = starts[k], end = ends[k];
    if (static_cast<long>(k) == die_in || static_cast<long>(k) == reset_in) end = at + (end - at) / 2;
    while (at < end) {
      const size_t n = std::min<size_t>(end - at, 1 + rng() % max_write);
      write_all(fd, data.data() + at, n);
      at += n;
      if (max_pause_us > 0 && rng() % 4 == 0) std::this_thread::sleep_for(std::chrono::microseconds(rng() % max_pause_us));
    }
    if (static_cast<long>(k) == die_in) _exit(3);  // dies: the kernel closes the socket
    if (static_cast<long>(k) == reset_in) {
      // A zero linger time makes close() send RST and drop what is unsent.
      const linger abort_close{1, 0};
      ::setsockopt(fd, SOL_SOCKET, SO_LINGER, &abort_close, sizeof abort_close);
      ::close(fd);
      return 3;
    }
  }
  if (quiet_after > 0) std::this_thread::sleep_for(std::chrono::duration<double>(quiet_after));
  if (!to_stdout) ::close(fd);
  return 0;
}

int receive(int argc, char** argv) {
  if (argc != 4) die("receive PORT_FILE OUT");
  std::ofstream out(argv[3], std::ios::binary);
  if (!out) die(std::string("cannot create ") + argv[3]);
  const int fd = listen_loopback(argv[2]);
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    out.write(buf, n);
  }
  ::close(fd);
  return out ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "send") return send_frames(argc, argv);
  if (mode == "receive") return receive(argc, argv);
  die("usage: live_peer send FRAMES.ply ... | live_peer receive PORT_FILE OUT");
}
