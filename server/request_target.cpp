#include "request_target.h"

#include "ultron/plain_number.h"

namespace ultron::server {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// As `ultron cut --segments` reads them: every segment number a file can
// hold (up to 2^64-1) can be asked for.
bool parse_u64(std::string_view s, uint64_t* out) {
  const std::optional<uint64_t> v = plain_unsigned(s);
  if (v) *out = *v;
  return v.has_value();
}

bool valid_component(std::string_view c) {
  if (c.empty() || c.front() == '.') return false;  // also "." and ".."
  for (char ch : c) {
    const auto u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7f || ch == '\\') return false;
  }
  return true;
}

constexpr std::string_view kIndexSuffix = "/index.json";

Status apply_query_pair(std::string_view key, std::string_view value, RequestTarget& t) {
  if (key == "from_segment") {
    if (t.selection) return invalid_argument("from_segment and segments given together or twice");
    SegmentSelection s;
    if (value == "latest") {
      s.latest = true;
    } else if (!parse_u64(value, &s.first)) {
      return invalid_argument("from_segment must be a segment number or 'latest'");
    }
    t.selection = s;
  } else if (key == "segments") {
    if (t.selection) return invalid_argument("from_segment and segments given together or twice");
    ULTRON_ASSIGN_OR_RETURN(t.selection, parse_segment_range(value));
  }
  return ok_status();
}

}  // namespace

Result<std::string> percent_decode(std::string_view s, bool plus_is_space) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%') {
      const int hi = i + 2 < s.size() ? hex_value(s[i + 1]) : -1;
      const int lo = hi >= 0 ? hex_value(s[i + 2]) : -1;
      if (lo < 0) return invalid_argument("bad percent escape");
      out += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else {
      out += plus_is_space && s[i] == '+' ? ' ' : s[i];
    }
  }
  return out;
}

bool is_valid_name(std::string_view name) {
  if (name.size() < 5 || name.substr(name.size() - 4) != ".ult") return false;
  size_t start = 0;
  while (true) {
    const size_t slash = name.find('/', start);
    if (!valid_component(name.substr(start, slash == std::string_view::npos ? slash : slash - start))) return false;
    if (slash == std::string_view::npos) return true;
    start = slash + 1;
  }
}

Result<SegmentSelection> parse_segment_range(std::string_view s) {
  SegmentSelection sel;
  const size_t colon = s.find(':');
  const Status bad = invalid_argument("segments must be A:B, A: or A (segment numbers)");
  if (!parse_u64(s.substr(0, colon), &sel.first)) return bad;
  if (colon == std::string_view::npos) {
    sel.last = sel.first;
  } else if (colon + 1 < s.size()) {
    uint64_t last = 0;
    if (!parse_u64(s.substr(colon + 1), &last) || last < sel.first) return bad;
    sel.last = last;
  }
  return sel;
}

Result<RequestTarget> parse_target(std::string_view target) {
  if (target.empty() || target.front() != '/') return invalid_argument("the request target must start with '/'");
  RequestTarget t;
  const size_t q = target.find('?');
  std::string_view path = target.substr(1, q == std::string_view::npos ? q : q - 1);
  if (path.size() > kIndexSuffix.size() && path.substr(path.size() - kIndexSuffix.size()) == kIndexSuffix) {
    t.resource = RequestTarget::Resource::kIndexJson;
    path.remove_suffix(kIndexSuffix.size());
  }
  Result<std::string> name = percent_decode(path);
  if (name.ok()) {
    t.name = std::move(name).value();
    t.name_ok = is_valid_name(t.name);
  }
  if (q == std::string_view::npos) return t;
  std::string_view query = target.substr(q + 1);
  while (!query.empty()) {
    const size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    if (pair.empty()) continue;
    const size_t eq = pair.find('=');
    ULTRON_ASSIGN_OR_RETURN(const std::string key, percent_decode(pair.substr(0, eq), true));
    ULTRON_ASSIGN_OR_RETURN(const std::string value,
                            percent_decode(eq == std::string_view::npos ? "" : pair.substr(eq + 1), true));
    ULTRON_RETURN_IF_ERROR(apply_query_pair(key, value, t));
  }
  return t;
}

}  // namespace ultron::server
