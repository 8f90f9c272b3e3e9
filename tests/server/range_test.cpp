// Range header parsing: RFC 9110 §14 single byte ranges, and what we ignore.
#include <gtest/gtest.h>

#include "range.h"

namespace ultron::server {
namespace {

using Kind = RangeRequest::Kind;

void expect_range(const char* header, uint64_t size, uint64_t first, uint64_t last) {
  const RangeRequest r = parse_range(header, size);
  ASSERT_EQ(r.kind, Kind::kSatisfiable) << header;
  EXPECT_EQ(r.first, first) << header;
  EXPECT_EQ(r.last, last) << header;
  EXPECT_EQ(r.length(), last - first + 1);
}

TEST(Range, FirstBytesMiddleAndOpenEnded) {
  expect_range("bytes=0-9", 100, 0, 9);
  expect_range("bytes=10-19", 100, 10, 19);
  expect_range("bytes=90-", 100, 90, 99);
  expect_range("bytes=0-0", 1, 0, 0);
  expect_range("bytes = 5 - 7 ", 100, 5, 7);  // whitespace around the parts
  expect_range("BYTES=5-7", 100, 5, 7);       // the unit is case-insensitive
}

TEST(Range, LastIsClampedToTheEnd) {
  expect_range("bytes=50-1000", 100, 50, 99);
  expect_range("bytes=0-99999999999999999999999", 100, 0, 99);  // saturates, no overflow
}

TEST(Range, Suffix) {
  expect_range("bytes=-32", 100, 68, 99);
  expect_range("bytes=-100", 100, 0, 99);
  expect_range("bytes=-500", 100, 0, 99);  // longer than the file: all of it
}

TEST(Range, Unsatisfiable) {
  EXPECT_EQ(parse_range("bytes=100-", 100).kind, Kind::kUnsatisfiable);
  EXPECT_EQ(parse_range("bytes=100-200", 100).kind, Kind::kUnsatisfiable);
  EXPECT_EQ(parse_range("bytes=-0", 100).kind, Kind::kUnsatisfiable);
  EXPECT_EQ(parse_range("bytes=0-0", 0).kind, Kind::kUnsatisfiable);
  EXPECT_EQ(parse_range("bytes=-5", 0).kind, Kind::kUnsatisfiable);
  EXPECT_EQ(parse_range("bytes=99999999999999999999999-", 100).kind, Kind::kUnsatisfiable);
}

TEST(Range, IgnoredMeansTheWholeFile) {
  for (const char* h : {"", "bytes", "bytes=", "bytes=-", "bytes=a-b", "bytes=5-3", "bytes=1-2,4-5", "items=0-9",
                        "bytes=0x10-20", "bytes=+1-2", "bytes=1-2-3", "bytes=--1"})
    EXPECT_EQ(parse_range(h, 100).kind, Kind::kNone) << h;
}

}  // namespace
}  // namespace ultron::server
