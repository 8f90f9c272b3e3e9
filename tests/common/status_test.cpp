#include <gtest/gtest.h>

#include "ultron/status.h"

namespace ultron {
namespace {

Result<int> parse_positive(int v) {
  if (v <= 0) return invalid_argument("not positive: " + std::to_string(v));
  return v;
}

Result<int> twice(int v) {
  ULTRON_ASSIGN_OR_RETURN(int x, parse_positive(v));
  return 2 * x;
}

TEST(Status, ResultCarriesValueOrError) {
  EXPECT_EQ(*twice(4), 8);
  Result<int> bad = twice(-1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(), "not positive: -1");
}

TEST(Status, ContextPrefixesTheMessage) {
  Status s = corrupt("bad checksum").with_context("segment 3");
  EXPECT_EQ(s.message(), "segment 3: bad checksum");
  EXPECT_TRUE(ok_status().with_context("x").ok());
}

}  // namespace
}  // namespace ultron
