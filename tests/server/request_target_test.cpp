// Request targets: names that may be looked up, and query selections.
#include <gtest/gtest.h>

#include "request_target.h"

namespace ultron::server {
namespace {

RequestTarget target(const std::string& t) {
  Result<RequestTarget> r = parse_target(t);
  EXPECT_TRUE(r.ok()) << t << ": " << r.status().message();
  return r.ok() ? *r : RequestTarget{};
}

TEST(Names, AcceptsPlainNamesUnderTheRoot) {
  for (const char* n : {"x.ult", "a/b/c.ult", "with space.ult", "UPPER.ult", "dots.in.name.ult", "caf\xc3\xa9.ult"})
    EXPECT_TRUE(is_valid_name(n)) << n;
}

TEST(Names, RefusesTraversalAbsoluteAndOddBytes) {
  for (const char* n : {"", ".ult", "x.txt", "x.ult/", "/x.ult", "../x.ult", "a/../x.ult", "a/./x.ult", "./x.ult",
                        "a//x.ult", "..", "a/..", ".hidden.ult", "a/.git/x.ult", "a\\..\\x.ult", "a\\x.ult",
                        "x\x01.ult", "x\x7f.ult"})
    EXPECT_FALSE(is_valid_name(n)) << n;
  EXPECT_FALSE(is_valid_name(std::string("x\0.ult", 6)));
  EXPECT_FALSE(is_valid_name(std::string("x.ult\0.ult", 10)));
}

TEST(Names, EncodedTricksAreDecodedThenRefused) {
  for (const char* t : {"/%2e%2e/x.ult", "/%2E%2E/x.ult", "/a/%2e%2e/%2e%2e/x.ult", "/..%2fx.ult", "/%2fetc/x.ult",
                        "/a%5c..%5cx.ult", "/x%00.ult", "/x.ult%00", "/%2e/x.ult", "/.%2e/x.ult", "/%2ehidden.ult"}) {
    const RequestTarget r = target(t);
    EXPECT_FALSE(r.name_ok) << t << " gave " << r.name;
  }
  // A bad escape is a missing file too, not a parse error of the request.
  for (const char* t : {"/x%zz.ult", "/x%2.ult", "/x.ult%"}) EXPECT_FALSE(target(t).name_ok) << t;
  // Double encoding stays encoded: a literal '%2e' name, which the catalogue does not hold.
  EXPECT_EQ(target("/%252e%252e/x.ult").name, "%2e%2e/x.ult");
}

TEST(Targets, Resources) {
  RequestTarget r = target("/dir/x.ult");
  EXPECT_TRUE(r.name_ok);
  EXPECT_EQ(r.name, "dir/x.ult");
  EXPECT_EQ(r.resource, RequestTarget::Resource::kFile);
  r = target("/dir/x.ult/index.json");
  EXPECT_EQ(r.name, "dir/x.ult");
  EXPECT_EQ(r.resource, RequestTarget::Resource::kIndexJson);
  EXPECT_EQ(target("/with%20space.ult").name, "with space.ult");
  EXPECT_FALSE(parse_target("x.ult").ok());
  EXPECT_FALSE(parse_target("http://host/x.ult").ok());
  EXPECT_FALSE(parse_target("*").ok());
}

TEST(Targets, Selections) {
  RequestTarget r = target("/x.ult?from_segment=3");
  ASSERT_TRUE(r.selection);
  EXPECT_EQ(r.selection->first, 3u);
  EXPECT_FALSE(r.selection->last);
  EXPECT_FALSE(r.selection->latest);
  r = target("/x.ult?from_segment=latest");
  ASSERT_TRUE(r.selection);
  EXPECT_TRUE(r.selection->latest);
  r = target("/x.ult?segments=2:5");
  ASSERT_TRUE(r.selection);
  EXPECT_EQ(r.selection->first, 2u);
  EXPECT_EQ(*r.selection->last, 5u);
  r = target("/x.ult?segments=4");
  EXPECT_EQ(*r.selection->last, 4u);
  r = target("/x.ult?segments=4%3A");
  EXPECT_EQ(r.selection->first, 4u);
  EXPECT_FALSE(r.selection->last);
  r = target("/x.ult?cachebust=123&&from_segment=1");  // unknown keys and empty pairs are ignored
  EXPECT_EQ(r.selection->first, 1u);
  EXPECT_FALSE(target("/x.ult?other=1").selection);
  // The largest segment number a file can hold, as `ultron cut --segments` takes it.
  r = target("/x.ult?from_segment=18446744073709551615");
  EXPECT_EQ(r.selection->first, 18446744073709551615u);
  r = target("/x.ult?segments=18446744073709551614:18446744073709551615");
  EXPECT_EQ(*r.selection->last, 18446744073709551615u);
  for (const char* bad : {"/x.ult?from_segment=", "/x.ult?from_segment=-1", "/x.ult?from_segment=1x",
                          "/x.ult?from_segment=99999999999999999999", "/x.ult?from_segment=18446744073709551616",
                          "/x.ult?from_segment=+1", "/x.ult?from_segment=0x10", "/x.ult?segments=5:2", "/x.ult?segments=:3",
                          "/x.ult?segments=a:b", "/x.ult?from_segment=1&segments=2:3", "/x.ult?from_segment=1&from_segment=2",
                          "/x.ult?from_segment=%zz"})
    EXPECT_FALSE(parse_target(bad).ok()) << bad;
}

TEST(Targets, PercentDecode) {
  EXPECT_EQ(*percent_decode("a%20b%2Fc"), "a b/c");
  EXPECT_EQ(*percent_decode("a+b"), "a+b");
  EXPECT_EQ(*percent_decode("a+b", true), "a b");
  EXPECT_FALSE(percent_decode("%").ok());
  EXPECT_FALSE(percent_decode("%4").ok());
  EXPECT_FALSE(percent_decode("%g0").ok());
}

}  // namespace
}  // namespace ultron::server
