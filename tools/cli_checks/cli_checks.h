// Validators of numeric options, shared by `ultron` and `ultron-server`.
// CLI11's own conversion takes more than a person means: "0x10" as 16, "010"
// as 8 (strtoull with base 0: `--qp 010` encoded at 8 bits), and
// CLI::Range lets nan through (every comparison with it is false).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

namespace ultron::cli {

// A decimal number from lo to hi. `what` names it in the error ("seconds
// from 0 to 1000000, not x").
CLI::Validator number_in(double lo, double hi, const std::string& what = "a number");

// Decimal digits from lo to hi, handed on without leading zeros so that
// CLI11 does not read them as octal.
CLI::Validator integer_in(uint64_t lo, uint64_t hi, const std::string& what = "an integer");

}  // namespace ultron::cli
