#include <gtest/gtest.h>
#include <unistd.h>

#include <thread>

#include "net/loopback.h"
#include "ultron/net.h"

namespace ultron {
namespace {

TEST(TcpSink, PushesEveryByteToAListener) {
  test::Listener listener;
  std::vector<uint8_t> got;
  std::thread t([&] {
    const int fd = listener.accept_one();
    got = test::receive_all(fd);
    ::close(fd);
  });
  auto e = parse_tcp_url("tcp://127.0.0.1:" + std::to_string(listener.port));
  auto sink = connect_tcp_sink(*e);
  ASSERT_TRUE(sink.ok()) << sink.status().message();
  const std::vector<uint8_t> data = test::pattern_bytes(1 << 20, 9);
  for (size_t at = 0; at < data.size(); at += 10000)
    ASSERT_TRUE((*sink)->write(data.data() + at, std::min<size_t>(10000, data.size() - at)).ok());
  ASSERT_TRUE((*sink)->flush().ok());
  sink->reset();  // closes the connection
  t.join();
  EXPECT_EQ(got, data);
}

TEST(TcpSink, NoListenerIsAOneLineError) {
  uint16_t port;
  {
    test::Listener gone;
    port = gone.port;
  }
  auto sink = connect_tcp_sink(*parse_tcp_url("tcp://127.0.0.1:" + std::to_string(port)));
  ASSERT_FALSE(sink.ok());
  EXPECT_NE(sink.status().message().find("cannot connect"), std::string::npos) << sink.status().message();
  EXPECT_EQ(sink.status().message().find('\n'), std::string::npos);
}

}  // namespace
}  // namespace ultron
