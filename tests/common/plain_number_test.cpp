#include <gtest/gtest.h>

#include "ultron/plain_number.h"

namespace ultron {
namespace {

TEST(PlainNumber, UnsignedIsDecimalDigitsOnly) {
  EXPECT_EQ(plain_unsigned("0").value_or(1), 0u);
  EXPECT_EQ(plain_unsigned("010").value_or(0), 10u);  // decimal, not octal
  EXPECT_EQ(plain_unsigned("18446744073709551615").value_or(0), 18446744073709551615u);
  for (const char* bad : {"", "18446744073709551616", "-1", "+1", " 1", "1 ", "0x10", "1e3", "1.0"})
    EXPECT_FALSE(plain_unsigned(bad).has_value()) << '"' << bad << '"';
}

TEST(PlainNumber, DoubleIsAFiniteDecimal) {
  EXPECT_EQ(plain_double("1.5").value_or(0), 1.5);
  EXPECT_EQ(plain_double("-2e-3").value_or(0), -2e-3);
  EXPECT_EQ(plain_double("30").value_or(0), 30.0);
  for (const char* bad : {"", "0x1e", "0x1p-10", " 30", "30 ", "+30", "30x", "inf", "nan", "1e400", "1e-400"})
    EXPECT_FALSE(plain_double(bad).has_value()) << '"' << bad << '"';
}

}  // namespace
}  // namespace ultron
