// Numbers as people write them in a command line, a query or a header
// comment: decimal, the whole text, nothing around it. The C library's
// readers take more than that, silently: strtod reads "0x10" as 16 and skips
// leading spaces, strtoull with base 0 (CLI11's) reads "010" as 8.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace ultron {

// Decimal digits only ("+1", "-1", "0x10", " 1" refused), up to 2^64-1.
std::optional<uint64_t> plain_unsigned(std::string_view text);

// A finite decimal number, optionally signed with '-' and with an exponent
// ("1.5", "-2e-3"); no hex, no spaces, nothing out of double's range.
std::optional<double> plain_double(std::string_view text);

// Where from_chars should start on a number a mesh file holds: past a
// writer's leading '+' ("%+f" writes one, from_chars takes none), which
// "+", "+-1" and "++1" keep, to fail as they should.
inline const char* past_plus(const char* begin, const char* end) {
  return end - begin > 1 && begin[0] == '+' && begin[1] != '-' && begin[1] != '+' ? begin + 1 : begin;
}

}  // namespace ultron
