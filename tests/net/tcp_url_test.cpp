#include <gtest/gtest.h>

#include "ultron/net.h"

namespace ultron {
namespace {

TEST(TcpUrl, ListenConnectAndIpv6) {
  auto a = parse_tcp_url("tcp://127.0.0.1:5000");
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->mode, TcpEndpoint::Mode::kListen);
  EXPECT_EQ(a->host, "127.0.0.1");
  EXPECT_EQ(a->port, 5000);
  auto b = parse_tcp_url("tcp-connect://capture-rig:0");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->mode, TcpEndpoint::Mode::kConnect);
  EXPECT_EQ(b->host, "capture-rig");
  EXPECT_EQ(b->port, 0);
  auto c = parse_tcp_url("tcp://[::1]:65535");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->host, "::1");
  EXPECT_EQ(c->port, 65535);
  EXPECT_TRUE(is_tcp_url("tcp://x:1"));
  EXPECT_FALSE(is_tcp_url("frames/"));
}

TEST(TcpUrl, BadOnesSayWhy) {
  for (const char* bad : {"tcp://", "tcp://host", "tcp://:80", "tcp://h:65536", "tcp://h:-1", "tcp://h:8x", "tcp://::1:80",
                          "tcp://[::1", "tcp://[::1]80", "http://h:80"}) {
    auto r = parse_tcp_url(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.status().code(), ErrorCode::kInvalidArgument) << bad;
    EXPECT_EQ(r.status().message().find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace ultron
