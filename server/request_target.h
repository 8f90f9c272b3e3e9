// What a request names: a catalogue name, which resource of it, which
// segments. Names are checked here and then only looked up in the catalogue;
// nothing a client sends is ever joined onto a filesystem path.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "ultron/status.h"

namespace ultron::server {

// %XX decoding of a path or query component. A bad escape (not two hex
// digits) is an error; `plus_is_space` for query components.
Result<std::string> percent_decode(std::string_view s, bool plus_is_space = false);

// A catalogue name: '/'-separated components under the root, ending in
// ".ult". No empty, "." or ".." component, no leading '/', no component
// starting with '.', no backslash, NUL or control byte. Pure text rule: the
// catalogue applies it to what it finds on disk too.
bool is_valid_name(std::string_view name);

// Segments a client asks for: ?from_segment=N, ?from_segment=latest, ?segments=A:B (A: and A too).
struct SegmentSelection {
  uint64_t first = 0;
  std::optional<uint64_t> last;  // nullopt: to the end (and, live, on as they come)
  bool latest = false;           // from the newest complete segment
};

struct RequestTarget {
  enum class Resource { kFile, kIndexJson };
  std::string name;       // decoded; check with is_valid_name before use
  bool name_ok = false;   // false: answer 404 whatever the catalogue holds
  Resource resource = Resource::kFile;
  std::optional<SegmentSelection> selection;
};

// Parses an origin-form target ("/a/b.ult?from_segment=3"). Errors (400) are
// for a target that is not origin-form or a query that cannot be understood;
// a name that is not acceptable is name_ok = false (404), as is one with a bad
// escape, so that encoded tricks look like any other missing file. Unknown
// query keys are ignored (cache busters).
Result<RequestTarget> parse_target(std::string_view target);

// "A:B", "A:", "A" (decimal, A <= B).
Result<SegmentSelection> parse_segment_range(std::string_view s);

}  // namespace ultron::server
