// Response heads, dates, log lines and index.json.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "index_json.h"
#include "request_log.h"
#include "response.h"

namespace ultron::server {
namespace {

TEST(Response, HttpDate) {
  EXPECT_EQ(http_date(784111777), "Sun, 06 Nov 1994 08:49:37 GMT");  // RFC 9110's example
  EXPECT_EQ(http_date(0), "Thu, 01 Jan 1970 00:00:00 GMT");
}

TEST(Response, Framing) {
  ResponseHead h;
  h.content_length = 10;
  EXPECT_NE(render_head(h, 1, 0).find("\r\nContent-Length: 10\r\n"), std::string::npos);
  ResponseHead chunked;
  const std::string c = render_head(chunked, 1, 0);
  EXPECT_EQ(c.rfind("HTTP/1.1 200 OK\r\n", 0), 0u);
  EXPECT_NE(c.find("\r\nTransfer-Encoding: chunked\r\n"), std::string::npos);
  EXPECT_EQ(c.find("Connection"), std::string::npos);
  EXPECT_EQ(c.substr(c.size() - 4), "\r\n\r\n");
  ResponseHead old;  // HTTP/1.0 cannot chunk: the body ends at the close
  const std::string o = render_head(old, 0, 0);
  EXPECT_EQ(o.rfind("HTTP/1.0 200 OK\r\n", 0), 0u);
  EXPECT_EQ(o.find("Transfer-Encoding"), std::string::npos);
  EXPECT_NE(o.find("Connection: close"), std::string::npos);
  EXPECT_FALSE(old.keep_alive);
  ResponseHead not_modified;
  not_modified.status = 304;
  const std::string n = render_head(not_modified, 1, 0);
  EXPECT_EQ(n.find("Content-Length"), std::string::npos);
  EXPECT_EQ(n.find("Transfer-Encoding"), std::string::npos);
  EXPECT_EQ(chunk_size_line(0x1a2b), "1a2b\r\n");
  EXPECT_EQ(error_body(404, "no such file"), "404 Not Found: no such file\n");
  EXPECT_EQ(error_body(400, "HPE_INVALID_VERSION: Expected CRLF after version"),
            "400 Bad Request: HPE_INVALID_VERSION: Expected CRLF after version\n");
}

TEST(RequestLog, OneLineWhateverTheTarget) {
  LogLine l;
  l.peer = "127.0.0.1:5000";
  l.method = "GET";
  l.target = "/a b\r\nInjected: 1";
  l.status = 200;
  l.bytes = 123;
  l.ms = 4.56;
  EXPECT_EQ(format_log_line(l, 0), "1970-01-01T00:00:00Z 127.0.0.1:5000 GET /a%20b%0D%0AInjected:%201 200 123 4.6ms");
  l.target = std::string(2000, 'x');
  l.note = "aborted: gone";
  const std::string s = format_log_line(l, 0);
  EXPECT_LT(s.size(), 600u);
  EXPECT_EQ(s.substr(s.size() - 13), "aborted: gone");
}

TEST(IndexJson, RendersTheTable) {
  std::vector<IndexEntry> segs(2);
  segs[0] = IndexEntry{0, 62, 100, 0, 8, 0};
  segs[1] = IndexEntry{1, 162, 90, 8, 8, 266667};
  IndexView v;
  v.name = "dir/x.ult";
  v.bytes = 500;
  v.closed = true;
  v.timebase_num = 1;
  v.timebase_den = 1000000;
  v.prefix_size = 62;
  v.segments = &segs;
  const nlohmann::json j = nlohmann::json::parse(render_index_json(v));
  EXPECT_EQ(j["name"], "dir/x.ult");
  EXPECT_EQ(j["prefix_size"], 62);
  EXPECT_EQ(j["frames"], 16);
  EXPECT_EQ(j["closed"], true);
  ASSERT_EQ(j["segments"].size(), 2u);
  EXPECT_EQ(j["segments"][1]["offset"], 162);
  EXPECT_EQ(j["segments"][1]["size"], 90);
  EXPECT_EQ(j["segments"][1]["first_frame"], 8);
  EXPECT_EQ(j["segments"][1]["frames"], 8);
  EXPECT_NEAR(j["segments"][1]["first_time_s"].get<double>(), 0.266667, 1e-9);
  v.name = "bad\xff.ult";  // not UTF-8: replaced, not thrown on
  EXPECT_NO_THROW(nlohmann::json::parse(render_index_json(v)));
}

}  // namespace
}  // namespace ultron::server
