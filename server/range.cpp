#include "range.h"

#include <limits>

namespace ultron::server {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// Decimal digits only; saturates at the maximum (a position that large is past any end).
bool parse_position(std::string_view s, uint64_t* out) {
  if (s.empty()) return false;
  uint64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    const uint64_t d = static_cast<uint64_t>(c - '0');
    v = v > (std::numeric_limits<uint64_t>::max() - d) / 10 ? std::numeric_limits<uint64_t>::max() : v * 10 + d;
  }
  *out = v;
  return true;
}

bool unit_is_bytes(std::string_view unit) {
  if (unit.size() != 5) return false;
  for (size_t i = 0; i < 5; ++i)
    if ((unit[i] | 0x20) != "bytes"[i]) return false;
  return true;
}

}  // namespace

RangeRequest parse_range(std::string_view value, uint64_t size) {
  RangeRequest r;
  value = trim(value);
  const size_t eq = value.find('=');
  if (eq == std::string_view::npos || !unit_is_bytes(trim(value.substr(0, eq)))) return r;
  const std::string_view spec = trim(value.substr(eq + 1));
  if (spec.find(',') != std::string_view::npos) return r;  // several ranges: we send the whole
  const size_t dash = spec.find('-');
  if (dash == std::string_view::npos) return r;
  const std::string_view a = trim(spec.substr(0, dash)), b = trim(spec.substr(dash + 1));
  uint64_t first = 0, last = 0;
  if (a.empty()) {  // suffix: the last `b` bytes
    if (!parse_position(b, &last)) return r;
    if (last == 0 || size == 0) {
      r.kind = RangeRequest::Kind::kUnsatisfiable;
      return r;
    }
    r.kind = RangeRequest::Kind::kSatisfiable;
    r.first = last >= size ? 0 : size - last;
    r.last = size - 1;
    return r;
  }
  if (!parse_position(a, &first)) return r;
  if (b.empty()) {
    last = std::numeric_limits<uint64_t>::max();
  } else if (!parse_position(b, &last) || last < first) {
    return r;
  }
  if (first >= size) {
    r.kind = RangeRequest::Kind::kUnsatisfiable;
    return r;
  }
  r.kind = RangeRequest::Kind::kSatisfiable;
  r.first = first;
  r.last = last >= size ? size - 1 : last;
  return r;
}

}  // namespace ultron::server
