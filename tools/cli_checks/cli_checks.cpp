#include "cli_checks.h"

#include <cstdio>

#include "ultron/plain_number.h"

namespace ultron::cli {
namespace {

// "INT in [1 - 20]", as CLI::Range shows a range in --help.
std::string described(const char* kind, double lo, double hi) {
  char text[96];
  std::snprintf(text, sizeof text, "%s in [%.15g - %.15g]", kind, lo, hi);
  return text;
}

}  // namespace

CLI::Validator number_in(double lo, double hi, const std::string& what) {
  return CLI::Validator(
      [lo, hi, what](std::string& text) {
        const std::optional<double> v = plain_double(text);
        if (v && *v >= lo && *v <= hi) return std::string();
        char range[64];
        std::snprintf(range, sizeof range, " from %.15g to %.15g, not ", lo, hi);
        return what + range + text;
      },
      described(what == "seconds" ? "SECONDS" : "NUMBER", lo, hi));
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
      described("INT", double(lo), double(hi)));
}

}  // namespace ultron::cli
