// Requests through llhttp with our limits: any chunking of the input gives
// the same requests, pipelined requests come out one at a time, and limits
// give 414 and 431.
#include <gtest/gtest.h>

#include "http_request.h"

namespace ultron::server {
namespace {

struct Parsed {
  std::vector<HttpRequest> requests;
  int error_status = 0;
};

// Feeds `text` `step` bytes at a time, as a connection would.
Parsed parse(const std::string& text, size_t step, RequestLimits limits = {}) {
  RequestParser p(limits);
  Parsed out;
  std::string pending;
  for (size_t at = 0; at < text.size() || !pending.empty();) {
    if (at < text.size()) {
      pending += text.substr(at, step);
      at += step;
    }
    bool progressed = false;
    while (!pending.empty()) {
      const RequestParser::Outcome o = p.feed(pending.data(), pending.size());
      pending.erase(0, o.consumed);
      if (o.state == RequestParser::State::kError) {
        out.error_status = o.error_status;
        return out;
      }
      if (o.state == RequestParser::State::kNeedMore) break;
      out.requests.push_back(p.take());
      progressed = true;
    }
    if (!progressed && at >= text.size()) break;
  }
  return out;
}

TEST(HttpRequest, OneRequestInAnyChunking) {
  const std::string text = "GET /x.ult?from_segment=2 HTTP/1.1\r\nHost: h\r\nRange: bytes=0-9\r\nX-Long: a b c\r\n\r\n";
  for (size_t step : {size_t{1}, size_t{2}, size_t{7}, text.size()}) {
    const Parsed p = parse(text, step);
    ASSERT_EQ(p.requests.size(), 1u) << step;
    const HttpRequest& r = p.requests[0];
    EXPECT_EQ(r.method, "GET");
    EXPECT_TRUE(r.get_or_head);
    EXPECT_FALSE(r.head);
    EXPECT_EQ(r.target, "/x.ult?from_segment=2");
    EXPECT_EQ(r.http_minor, 1);
    EXPECT_TRUE(r.keep_alive);
    EXPECT_FALSE(r.has_body);
    ASSERT_TRUE(r.header("range"));
    EXPECT_EQ(*r.header("range"), "bytes=0-9");
    EXPECT_EQ(*r.header("x-long"), "a b c");
    EXPECT_FALSE(r.header("Range"));  // names are looked up lowercased
  }
}

TEST(HttpRequest, PipelinedRequestsComeOutOneAtATime) {
  const std::string text =
      "GET /a.ult HTTP/1.1\r\nHost: h\r\n\r\nHEAD /b.ult HTTP/1.1\r\nHost: h\r\n\r\nGET /c.ult HTTP/1.1\r\nHost: h\r\n"
      "Connection: close\r\n\r\n";
  for (size_t step : {size_t{1}, size_t{5}, text.size()}) {
    const Parsed p = parse(text, step);
    ASSERT_EQ(p.requests.size(), 3u) << step;
    EXPECT_EQ(p.requests[0].target, "/a.ult");
    EXPECT_TRUE(p.requests[1].head);
    EXPECT_EQ(p.requests[1].target, "/b.ult");
    EXPECT_FALSE(p.requests[2].keep_alive);
  }
}

TEST(HttpRequest, VersionsAndKeepAlive) {
  Parsed p = parse("GET / HTTP/1.0\r\n\r\n", 64);
  ASSERT_EQ(p.requests.size(), 1u);
  EXPECT_EQ(p.requests[0].http_minor, 0);
  EXPECT_FALSE(p.requests[0].keep_alive);
  p = parse("GET / HTTP/1.0\r\nConnection: keep-alive\r\n\r\n", 64);
  EXPECT_TRUE(p.requests[0].keep_alive);
}

TEST(HttpRequest, OtherMethodsAndBodiesStopAtTheHeaders) {
  Parsed p = parse("POST /x.ult HTTP/1.1\r\nHost: h\r\nContent-Length: 5\r\n\r\nhello", 3);
  ASSERT_EQ(p.requests.size(), 1u);
  EXPECT_EQ(p.requests[0].method, "POST");
  EXPECT_FALSE(p.requests[0].get_or_head);
  EXPECT_FALSE(p.requests[0].keep_alive);  // its body is never read: the connection closes
  p = parse("GET /x.ult HTTP/1.1\r\nHost: h\r\nTransfer-Encoding: chunked\r\n\r\n5\r\nhello\r\n0\r\n\r\n", 64);
  ASSERT_EQ(p.requests.size(), 1u);
  EXPECT_TRUE(p.requests[0].has_body);
  EXPECT_FALSE(p.requests[0].keep_alive);
  p = parse("DELETE /x.ult HTTP/1.1\r\nHost: h\r\n\r\n", 64);
  ASSERT_EQ(p.requests.size(), 1u);
  EXPECT_FALSE(p.requests[0].get_or_head);
}

TEST(HttpRequest, Limits) {
  RequestLimits lim;
  lim.max_target = 64;
  lim.max_header_bytes = 128;
  lim.max_headers = 4;
  EXPECT_EQ(parse("GET /" + std::string(64, 'a') + " HTTP/1.1\r\n\r\n", 1, lim).error_status, 414);
  EXPECT_EQ(parse("GET /" + std::string(63, 'a') + " HTTP/1.1\r\nHost: h\r\n\r\n", 1, lim).requests.size(), 1u);
  EXPECT_EQ(parse("GET / HTTP/1.1\r\nX: " + std::string(200, 'v') + "\r\n\r\n", 9, lim).error_status, 431);
  std::string many = "GET / HTTP/1.1\r\n";
  for (int i = 0; i < 5; ++i) many += "H" + std::to_string(i) + ": v\r\n";
  EXPECT_EQ(parse(many + "\r\n", 64, lim).error_status, 431);
}

// A request both over a limit and malformed gets one answer whatever the
// split: 414/431 when the limit is crossed before the bad byte, 400 when the
// bad byte comes first (llhttp checks a span before it hands it over, so a
// one-shot feed used to see the bad byte first and a bytewise one the limit).
TEST(HttpRequest, LimitOrBadByteWhateverTheSplit) {
  RequestLimits lim;
  lim.max_target = 64;
  lim.max_header_bytes = 128;
  lim.max_headers = 4;
  std::string many = "GET / HTTP/1.1\r\n";
  for (int i = 0; i < 4; ++i) many += "H" + std::to_string(i) + ": v\r\n";
  const std::pair<std::string, int> cases[] = {
      {"GET /" + std::string(70, 'a') + "\x01 HTTP/1.1\r\n\r\n", 414},
      {"GET /" + std::string(20, 'a') + "\x01" + std::string(70, 'a') + " HTTP/1.1\r\n\r\n", 400},
      {"GET / HTTP/1.1\r\nX: " + std::string(200, 'v') + "\x01\r\n\r\n", 431},
      {"GET / HTTP/1.1\r\nX: " + std::string(20, 'v') + "\x01" + std::string(200, 'v') + "\r\n\r\n", 400},
      {many + "H4: v\r\n\r\n", 431},
      {many + "H\x01: v\r\n\r\n", 400},
  };
  for (const auto& [text, status] : cases)
    for (size_t step : {size_t{1}, size_t{2}, size_t{9}, size_t{50}, text.size()})
      EXPECT_EQ(parse(text, step, lim).error_status, status) << step << ": " << text;
}

// llhttp takes a request line without a version as HTTP/0.9, and HTTP/2.0
// too; answered with a 1.x head, neither client could read the reply.
TEST(HttpRequest, OtherVersionsAre400) {
  for (const char* bad : {"GET /x.ult\r\n\r\n", "GET /x.ult HTTP/0.9\r\n\r\n", "GET /x.ult HTTP/2.0\r\n\r\n"}) {
    for (size_t step : {size_t{1}, size_t{64}}) {
      const Parsed p = parse(bad, step);
      EXPECT_TRUE(p.requests.empty()) << bad;
      EXPECT_EQ(p.error_status, 400) << bad;
    }
  }
}

// RFC 9112 §3.2: 400 for an HTTP/1.1 request without Host, for two Host
// lines, and for a value that is not host[:port]. HTTP/1.0 may omit it.
TEST(HttpRequest, HostHeaderRules) {
  for (const char* bad : {"GET /x.ult HTTP/1.1\r\n\r\n", "GET /x.ult HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n",
                          "GET /x.ult HTTP/1.0\r\nHost: a\r\nHost: a\r\n\r\n", "GET /x.ult HTTP/1.1\r\nHost: a b/c\r\n\r\n"}) {
    const Parsed p = parse(bad, 64);
    EXPECT_TRUE(p.requests.empty()) << bad;
    EXPECT_EQ(p.error_status, 400) << bad;
  }
  for (const char* good : {"GET /x.ult HTTP/1.0\r\n\r\n", "GET /x.ult HTTP/1.1\r\nHost: \r\n\r\n",
                           "GET /x.ult HTTP/1.1\r\nHost: [::1]:8080\r\n\r\n",
                           "GET /x.ult HTTP/1.1\r\nHost: my-host.example:80 \r\n\r\n"}) {
    const Parsed p = parse(good, 5);
    ASSERT_EQ(p.requests.size(), 1u) << good << ": " << p.error_status;
    EXPECT_EQ(p.requests[0].target, "/x.ult");
  }
}

// RFC 9112 §3.2.2: the absolute form names a path like the origin form.
TEST(HttpRequest, AbsoluteFormNamesItsPath) {
  const std::pair<const char*, const char*> cases[] = {
      {"http://127.0.0.1:8080/a.ult?from_segment=3", "/a.ult?from_segment=3"},
      {"HTTP://h/sub/b.ult", "/sub/b.ult"},
      {"http://h", "/"},
      {"http://h?x=1", "/?x=1"},
      {"/plain.ult", "/plain.ult"},
  };
  for (const auto& [target, path] : cases) {
    const Parsed p = parse(std::string("GET ") + target + " HTTP/1.1\r\nHost: h\r\n\r\n", 7);
    ASSERT_EQ(p.requests.size(), 1u) << target << ": " << p.error_status;
    EXPECT_EQ(p.requests[0].target, path) << target;
  }
}

// llhttp lets spaces and empty names through; a name must be a token.
TEST(HttpRequest, HeaderNamesAreTokens) {
  for (const char* bad : {"GET / HTTP/1.1\r\nBad Name: v\r\n\r\n", "GET / HTTP/1.1\r\nRange : bytes=0-9\r\n\r\n",
                          "GET / HTTP/1.1\r\n: v\r\n\r\n", "GET / HTTP/1.1\r\nHost: h\r\n: v\r\n\r\n"}) {
    for (size_t step : {size_t{1}, size_t{64}}) {
      const Parsed p = parse(bad, step);
      EXPECT_TRUE(p.requests.empty()) << bad;
      EXPECT_EQ(p.error_status, 400) << bad;
    }
  }
  const Parsed p = parse("GET / HTTP/1.1\r\nX-Ok_1.2~!#$%&'*+^`|: v\r\nHost: h\r\n\r\n", 3);
  ASSERT_EQ(p.requests.size(), 1u);
  EXPECT_EQ(p.requests[0].headers[0].first, "x-ok_1.2~!#$%&'*+^`|");
}

TEST(HttpRequest, GarbageIs400) {
  for (const char* bad : {"\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03", "GET / HTTP/9.9\r\n\r\n", "GET\r\n\r\n",
                          "GET / HTTP/1.1\r\nBad Header\r\n\r\n", "GET / HTTP/1.1\r\nContent-Length: x\r\n\r\n"}) {
    EXPECT_EQ(parse(bad, 64).error_status, 400) << bad;
  }
}

}  // namespace
}  // namespace ultron::server
