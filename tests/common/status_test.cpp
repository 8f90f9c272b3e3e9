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

// QA: a PLY starting with terminal escapes cleared the terminal that showed
// the error quoting it.
TEST(Printable, EscapesControlsAndBytesThatAreNotText) {
  EXPECT_EQ(printable("plain text: 1.5 < 2"), "plain text: 1.5 < 2");
  EXPECT_EQ(printable("\x1b[2J\x1b]0;pwned\x07hi\rX\n"), "\\x1b[2J\\x1b]0;pwned\\x07hi\\x0dX\\x0a");
  EXPECT_EQ(printable(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(printable("\x7f"), "\\x7f");
  // UTF-8 text as it is (a path with accents, a CJK name, an emoji).
  EXPECT_EQ(printable("donn\xc3\xa9" "es/\xe5\xb8\xa7 \xf0\x9f\x8e\xa5"), "donn\xc3\xa9" "es/\xe5\xb8\xa7 \xf0\x9f\x8e\xa5");
  // C1 controls (U+009B is CSI), stray, truncated and overlong sequences, surrogates.
  EXPECT_EQ(printable("\xc2\x9b"), "\\xc2\\x9b");
  EXPECT_EQ(printable("\x9b"), "\\x9b");
  EXPECT_EQ(printable("\xe5\xb8"), "\\xe5\\xb8");
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");
}

}  // namespace
}  // namespace ultron
