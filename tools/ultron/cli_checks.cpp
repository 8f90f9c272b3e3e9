#include "cli_checks.h"

#include <cstdio>

#include "ultron/plain_number.h"

namespace ultron::cli {

CLI::Validator number_in(double lo, double hi, const std::string& what) {
  return CLI::Validator(
      [lo, hi, what](std::string& text) {
        const std::optional<double> v = plain_double(text);
        if (v && *v >= lo && *v <= hi) return std::string();
        char range[64];
        std::snprintf(range, sizeof range, " from %.15g to %.15g, not ", lo, hi);
        return what + range + text;
      },
      what == "seconds" ? "SECONDS" : "NUMBER");
}

CLI::Validator integer_in(uint64_t lo, uint64_t hi, const std::string& what) {
  return CLI::Validator(
      [lo, hi, what](std::string& text) {
        const std::optional<uint64_t> v = plain_unsigned(text);
        if (v && *v >= lo && *v <= hi) {
          text = std::to_string(*v);
          return std::string();
        }
        return what + " from " + std::to_string(lo) + " to " + std::to_string(hi) + ", not " + text;
      },
      "INT");
}

}  // namespace ultron::cli
