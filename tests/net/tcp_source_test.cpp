// TcpByteSource on loopback: every byte in order whatever the writes, pauses
// when the parser does not keep up, ends at a close, fails at a reset, stops
// on request.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <random>
#include <thread>

#include "net/loopback.h"
#include "ultron/net.h"

namespace ultron {
namespace {

using namespace std::chrono_literals;

uint16_t port_of(const TcpByteSource& s) {
  const std::string n = s.name();
  return static_cast<uint16_t>(std::stoi(n.substr(n.rfind(':') + 1)));
}

std::unique_ptr<TcpByteSource> listen_any(const StopSignal* stop = nullptr, size_t buffer_bytes = 1 << 20) {
  TcpSourceOptions o;
  o.stop = stop;
  o.buffer_bytes = buffer_bytes;
  auto e = parse_tcp_url("tcp://127.0.0.1:0");
  EXPECT_TRUE(e.ok());
  auto s = TcpByteSource::open(*e, o);
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? std::move(*s) : nullptr;
}

Result<std::vector<uint8_t>> read_all(ByteSource& s, size_t chunk = 4096) {
  std::vector<uint8_t> out, buf(chunk);
  for (;;) {
    ULTRON_ASSIGN_OR_RETURN(size_t n, s.read(buf.data(), buf.size()));
    if (n == 0) return out;
    out.insert(out.end(), buf.begin(), buf.begin() + static_cast<long>(n));
  }
}

// Sends `data` in random-sized writes with random short pauses, then closes.
void send_jittered(int fd, const std::vector<uint8_t>& data, uint32_t seed) {
  std::mt19937 rng(seed);
  size_t at = 0;
  while (at < data.size()) {
    const size_t n = std::min<size_t>(data.size() - at, 1 + rng() % 5000);
    ASSERT_TRUE(test::send_all(fd, data.data() + at, n));
    at += n;
    if (rng() % 4 == 0) std::this_thread::sleep_for(std::chrono::microseconds(rng() % 3000));
  }
  ::close(fd);
}

// A zero linger time makes close() send RST instead of FIN.
void reset_connection(int fd) {
  const linger abort_close{1, 0};
  ASSERT_EQ(::setsockopt(fd, SOL_SOCKET, SO_LINGER, &abort_close, sizeof abort_close), 0);
  ::close(fd);
}

TEST(TcpByteSource, ListenGetsEveryByteOfOneProducer) {
  auto source = listen_any();
  ASSERT_TRUE(source);
  EXPECT_NE(port_of(*source), 0);
  const std::vector<uint8_t> data = test::pattern_bytes(300000, 1);
  std::thread producer([&] {
    const int fd = test::connect_loopback(port_of(*source));
    ASSERT_GE(fd, 0);
    send_jittered(fd, data, 2);
  });
  auto got = read_all(*source, 777);
  producer.join();
  ASSERT_TRUE(got.ok()) << got.status().message();
  EXPECT_EQ(*got, data);
  // The stream stays ended.
  uint8_t b;
  auto again = source->read(&b, 1);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*again, 0u);
}

TEST(TcpByteSource, OnlyTheFirstProducerIsServed) {
  auto source = listen_any();
  ASSERT_TRUE(source);
  const int first = test::connect_loopback(port_of(*source));
  ASSERT_GE(first, 0);
  uint8_t b;
  ASSERT_TRUE(test::send_all(first, reinterpret_cast<const uint8_t*>("x"), 1));
  ASSERT_EQ(*source->read(&b, 1), 1u);  // accepted, and the listener is closed now
  EXPECT_LT(test::connect_loopback(port_of(*source)), 0);
  ::close(first);
  EXPECT_EQ(*source->read(&b, 1), 0u);
}

// Even after every byte it sent has been read: the reader cannot know that
// nothing was dropped, so a reset must not look like the clean end of a close.
TEST(TcpByteSource, AResetIsAnErrorAfterTheBytesThatArrived) {
  auto source = listen_any();
  ASSERT_TRUE(source);
  const int fd = test::connect_loopback(port_of(*source));
  ASSERT_GE(fd, 0);
  const std::vector<uint8_t> data = test::pattern_bytes(10000, 5);
  ASSERT_TRUE(test::send_all(fd, data.data(), data.size()));
  std::vector<uint8_t> got(data.size());
  for (size_t at = 0; at < got.size();) {
    auto n = source->read(got.data() + at, got.size() - at);
    ASSERT_TRUE(n.ok() && *n > 0);
    at += *n;
  }
  EXPECT_EQ(got, data);
  reset_connection(fd);
  uint8_t b;
  auto r = source->read(&b, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), ErrorCode::kIoError);
  EXPECT_NE(r.status().message().find("connection reset"), std::string::npos) << r.status().message();
}

// Bytes the reader has not taken yet when the reset arrives may be dropped by
// the kernel (libuv then reports a short read and a hang-up): still an error.
TEST(TcpByteSource, AResetBeforeTheBytesWereReadIsAnError) {
  auto source = listen_any();
  ASSERT_TRUE(source);
  const int fd = test::connect_loopback(port_of(*source));
  ASSERT_GE(fd, 0);
  const std::vector<uint8_t> data = test::pattern_bytes(200000, 6);
  ASSERT_TRUE(test::send_all(fd, data.data(), data.size()));
  reset_connection(fd);
  auto got = read_all(*source);
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.status().message().find("connection reset"), std::string::npos) << got.status().message();
}

TEST(TcpByteSource, ConnectReadsAListeningProducer) {
  test::Listener producer;
  ASSERT_NE(producer.port, 0);
  auto e = parse_tcp_url("tcp-connect://127.0.0.1:" + std::to_string(producer.port));
  ASSERT_TRUE(e.ok());
  auto source = TcpByteSource::open(*e);
  ASSERT_TRUE(source.ok()) << source.status().message();
  const std::vector<uint8_t> data = test::pattern_bytes(100000, 3);
  std::thread t([&] { send_jittered(producer.accept_one(), data, 4); });
  auto got = read_all(**source);
  t.join();
  ASSERT_TRUE(got.ok()) << got.status().message();
  EXPECT_EQ(*got, data);
}

TEST(TcpByteSource, ARefusedConnectionIsTheFirstReadsError) {
  uint16_t port;
  {
    test::Listener gone;
    port = gone.port;
  }
  auto e = parse_tcp_url("tcp-connect://127.0.0.1:" + std::to_string(port));
  auto source = TcpByteSource::open(*e);
  ASSERT_TRUE(source.ok());
  uint8_t b;
  auto r = (*source)->read(&b, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), ErrorCode::kIoError);
  EXPECT_NE(r.status().message().find("cannot connect"), std::string::npos) << r.status().message();
}

TEST(TcpByteSource, APortInUseIsAnErrorAtOnce) {
  test::Listener taken;
  auto e = parse_tcp_url("tcp://127.0.0.1:" + std::to_string(taken.port));
  auto source = TcpByteSource::open(*e);
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.status().message().find("cannot listen"), std::string::npos) << source.status().message();
}

TEST(TcpByteSource, PausesWhenTheReaderLagsAndLosesNothing) {
  auto source = listen_any(nullptr, 32 * 1024);
  ASSERT_TRUE(source);
  const std::vector<uint8_t> data = test::pattern_bytes(16 << 20, 5);
  std::atomic<bool> sent{false};
  std::thread producer([&] {
    const int fd = test::connect_loopback(port_of(*source));
    ASSERT_TRUE(test::send_all(fd, data.data(), data.size()));
    sent = true;
    ::close(fd);
  });
  // The loop stops reading at the bound (polled: a loaded machine may take a
  // while to get there); the kernel buffers hold a few MiB, so the producer
  // of 16 MiB is still blocked in send().
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (source->pauses() == 0 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(10ms);
  EXPECT_GE(source->pauses(), 1u);
  EXPECT_FALSE(sent.load());
  auto got = read_all(*source, 1000);
  producer.join();
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->size(), data.size());
  EXPECT_TRUE(*got == data);
}

TEST(TcpByteSource, StopEndsAReadThatWaitsForAQuietProducer) {
  StopSignal stop;
  auto source = listen_any(&stop);
  ASSERT_TRUE(source);
  const int fd = test::connect_loopback(port_of(*source));
  ASSERT_GE(fd, 0);
  std::thread stopper([&] {
    std::this_thread::sleep_for(100ms);
    stop.request();
  });
  const auto t0 = std::chrono::steady_clock::now();
  uint8_t b;
  auto r = source->read(&b, 1);
  stopper.join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 10s);  // it ended, rather than waited on
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), ErrorCode::kCancelled);
  ::close(fd);
}

TEST(TcpByteSource, StopWhileWaitingForAProducerToConnect) {
  StopSignal stop;
  auto source = listen_any(&stop);
  ASSERT_TRUE(source);
  stop.request();
  uint8_t b;
  auto r = source->read(&b, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), ErrorCode::kCancelled);
}

TEST(TcpByteSource, DestroyedWhileAProducerIsConnected) {
  auto source = listen_any();
  ASSERT_TRUE(source);
  const int fd = test::connect_loopback(port_of(*source));
  ASSERT_TRUE(test::send_all(fd, reinterpret_cast<const uint8_t*>("abc"), 3));
  std::this_thread::sleep_for(20ms);
  source.reset();  // joins its loop thread, closes every handle
  ::close(fd);
}

}  // namespace
}  // namespace ultron
