#include "cli_util.h"
#include "ultron/plain_number.h"

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>

namespace ultron::cli {

Status about_file(const std::string& path, const Status& s) {
  return s.ok() || s.message().find(path) != std::string::npos ? s : s.with_context(path);
}

Status as_data_error(const Status& s) {
  return s.code() == ErrorCode::kInvalidArgument ? Status(ErrorCode::kCorrupt, s.message()) : s;
}

CLI::Validator a_path() {
  return CLI::Validator([](std::string& text) { return text.empty() ? std::string("an empty name") : std::string(); },
                        "PATH");
}

CLI::Validator a_range() { return parsed_by(parse_range, "A:B"); }

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

int report(const Status& status) {
  if (status.ok()) return 0;
  std::fprintf(stderr, "ultron: %s\n", printable(status.message()).c_str());
  return status.code() == ErrorCode::kInvalidArgument ? kExitUsage : kExitFailure;
}

size_t json_depth(std::string_view json) {
  size_t depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : json) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

Status not_closed(const std::string& name, const char* done) {
  return truncated(name + ": no footer: the stream was not closed (its writer crashed, stopped or is still "
                          "writing, or it was cut between chunks); the frames of its complete segments were " +
                   done);
}

int report_error(const std::string& message) {
  std::fprintf(stderr, "ultron: %s\n", printable(message).c_str());
  return kExitFailure;
}

Result<Range> parse_range(const std::string& text) {
  auto parse = [&](const std::string& s, uint64_t* out) {
    const std::optional<uint64_t> v = plain_unsigned(s);
    if (v) *out = *v;
    return v.has_value();
  };
  Range range;
  const size_t colon = text.find(':');
  if (colon == std::string::npos) {
    if (!parse(text, &range.first)) return invalid_argument("bad range '" + text + "' (expected A:B, A: or A)");
    range.last = range.first;
    return range;
  }
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  if (!a.empty() && !parse(a, &range.first)) return invalid_argument("bad range start in '" + text + "'");
  if (!b.empty()) {
    uint64_t last;
    if (!parse(b, &last)) return invalid_argument("bad range end in '" + text + "'");
    if (last < range.first) return invalid_argument("range '" + text + "' ends before it starts");
    range.last = last;
  }
  return range;
}

}  // namespace ultron::cli
