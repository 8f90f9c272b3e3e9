// The decoder's HTTP client: URLs, and responses in any chunking.
#include <gtest/gtest.h>

#include "http_client.h"
#include "index_json_table.h"

namespace ultron::cli {
namespace {

struct Got {
  Status status;
  int code = 0;
  std::string body;
  bool done = false;
};

Got parse(const std::string& text, size_t step, bool eof = true) {
  HttpResponseParser p;
  std::vector<uint8_t> body;
  Got g;
  for (size_t at = 0; at < text.size() && g.status.ok(); at += step)
    g.status = p.feed(reinterpret_cast<const uint8_t*>(text.data()) + at, std::min(step, text.size() - at), body);
  if (g.status.ok() && eof) g.status = p.finish();
  g.code = p.status();
  g.body.assign(body.begin(), body.end());
  g.done = p.done();
  return g;
}

TEST(HttpUrl, Parse) {
  auto u = parse_http_url("http://127.0.0.1:8080/x.ult?from_segment=2");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->host, "127.0.0.1");
  EXPECT_EQ(u->port, "8080");
  EXPECT_EQ(u->path, "/x.ult?from_segment=2");
  EXPECT_EQ(u->path_only(), "/x.ult");
  u = parse_http_url("http://example.org");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->port, "80");
  EXPECT_EQ(u->path, "/");
  u = parse_http_url("http://[::1]:9/a");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->host, "::1");
  // A fragment is not sent; a query may follow the authority directly.
  u = parse_http_url("http://h:9/x.ult?segments=1:2#frame3");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->path, "/x.ult?segments=1:2");
  u = parse_http_url("http://h:9#top");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->port, "9");
  EXPECT_EQ(u->path, "/");
  u = parse_http_url("http://h:9?a=1");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->port, "9");
  EXPECT_EQ(u->path, "/?a=1");
  for (const char* bad : {"https://h/x", "http://", "http://:80/x", "http://h:0/x", "http://h:99999/x", "http://h:x/",
                          "http://u@h/x", "http://[::1/x"})
    EXPECT_FALSE(parse_http_url(bad).ok()) << bad;
  EXPECT_TRUE(is_http_url("http://h/x"));
  EXPECT_FALSE(is_http_url("x.ult"));
}

TEST(HttpResponseParser, ContentLengthChunkedAndToTheClose) {
  const std::string fixed = "HTTP/1.1 206 Partial Content\r\nContent-Range: bytes 0-4/10\r\nContent-Length: 5\r\n\r\nhello";
  const std::string chunked =
      "HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n5;ext=1\r\nhello\r\n6\r\n world\r\n0\r\nTrailer: x\r\n\r\n";
  const std::string to_close = "HTTP/1.0 200 OK\r\n\r\nuntil the end";
  const std::string interim = "HTTP/1.1 100 Continue\r\n\r\nHTTP/1.1 200 OK\r\nContent-Length: 2\r\n\r\nok";
  for (size_t step : {size_t{1}, size_t{2}, size_t{5}, size_t{1000}}) {
    Got g = parse(fixed, step);
    EXPECT_TRUE(g.status.ok()) << g.status.message();
    EXPECT_EQ(g.code, 206);
    EXPECT_EQ(g.body, "hello");
    EXPECT_TRUE(g.done);
    g = parse(chunked, step);
    EXPECT_TRUE(g.status.ok()) << g.status.message();
    EXPECT_EQ(g.body, "hello world");
    EXPECT_TRUE(g.done);
    g = parse(to_close, step);
    EXPECT_TRUE(g.status.ok());
    EXPECT_EQ(g.body, "until the end");
    g = parse(interim, step);
    EXPECT_EQ(g.code, 200);
    EXPECT_EQ(g.body, "ok");
  }
}

TEST(HttpResponseParser, TruncationAndGarbage) {
  EXPECT_EQ(parse("HTTP/1.1 200 OK\r\nContent-Length: 10\r\n\r\nshort", 3).status.code(), ErrorCode::kTruncated);
  EXPECT_EQ(parse("HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n5\r\nhel", 3).status.code(),
            ErrorCode::kTruncated);
  EXPECT_EQ(parse("HTTP/1.1 200 OK\r\nContent-", 3).status.code(), ErrorCode::kTruncated);
  EXPECT_FALSE(parse("SSH-2.0-OpenSSH\r\n\r\n", 4).status.ok());
  EXPECT_FALSE(parse("HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n", 4).status.ok());
  EXPECT_FALSE(parse("HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n2\r\nabX\r\n", 4).status.ok());
  EXPECT_FALSE(parse("HTTP/1.1 200 OK\r\nContent-Length: 2\r\n\r\nabEXTRA", 4).status.ok());
  EXPECT_FALSE(parse("HTTP/1.1 200 OK\r\nContent-Length: -1\r\n\r\n", 4).status.ok());
  EXPECT_FALSE(parse("HTTP/1.1 200 OK\r\n" + std::string(70000, 'x'), 1000).status.ok());
  // RFC 9112 §6.3: two lengths that differ are an error (QA: the first was
  // taken); the same one twice is not.
  EXPECT_EQ(parse("HTTP/1.1 200 OK\r\nContent-Length: 4\r\nContent-Length: 3\r\n\r\nabcd", 4).status.code(),
            ErrorCode::kCorrupt);
  const Got twice = parse("HTTP/1.1 200 OK\r\nContent-Length: 3\r\ncontent-length: 3\r\n\r\nabc", 4);
  EXPECT_TRUE(twice.status.ok()) << twice.status.message();
  EXPECT_EQ(twice.body, "abc");
}

std::optional<SeekTable> index_json(const std::string& text) {
  return parse_index_json(std::vector<uint8_t>(text.begin(), text.end()));
}

TEST(IndexJson, ByteCountsAreNonNegativeIntegersOrTheFooterIsRead) {
  const auto good = index_json(R"({"closed":true,"prefix_size":62,"segments":[{"number":0,"offset":62,"size":900}]})");
  ASSERT_TRUE(good.has_value());
  EXPECT_TRUE(good->closed);
  EXPECT_EQ(good->prefix_size, 62u);
  ASSERT_EQ(good->segments.size(), 1u);
  EXPECT_EQ(good->segments[0].offset, 62u);
  EXPECT_EQ(good->segments[0].size, 900u);
  // QA: 1e300 was cast to an integer (undefined), -1 wrapped into a range
  // reaching the end of 64 bits.
  for (const char* bad : {R"({"closed":true,"prefix_size":62,"segments":[{"number":1e300,"offset":62,"size":9}]})",
                          R"({"closed":true,"prefix_size":-1,"segments":[]})",
                          R"({"closed":true,"prefix_size":62,"segments":[{"number":0,"offset":62,"size":18446744073709551615}]})",
                          R"({"closed":true,"prefix_size":62,"segments":[{"number":0,"offset":62.5,"size":9}]})",
                          R"({"closed":true,"prefix_size":62,"segments":[{"number":0,"offset":62,"size":0}]})",
                          R"({"closed":"yes","prefix_size":62,"segments":[]})", R"({"closed":true,"segments":[]})",
                          R"({"closed":true,"prefix_size":62,"segments":[7]})", "[]", "not json"})
    EXPECT_FALSE(index_json(bad).has_value()) << bad;
}

}  // namespace
}  // namespace ultron::cli
