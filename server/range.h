// The Range request header (RFC 9110 §14.2): one byte range of a
// representation, or why it cannot be served.
#pragma once

#include <cstdint>
#include <string_view>

namespace ultron::server {

struct RangeRequest {
  enum class Kind {
    kNone,           // no Range, or one we ignore (other units, several ranges, bad syntax): send it all, 200
    kSatisfiable,    // 206 with Content-Range: bytes first-last/size
    kUnsatisfiable,  // 416 with Content-Range: bytes */size
  };
  Kind kind = Kind::kNone;
  uint64_t first = 0;  // inclusive, for kSatisfiable
  uint64_t last = 0;
  uint64_t length() const { return last - first + 1; }
};

// `value` is the header's value ("bytes=0-499", "bytes=500-", "bytes=-32"),
// `size` the bytes of the representation. A last position past the end is
// clamped; a suffix longer than the representation selects all of it; a
// range that starts at or past the end, or a zero suffix, is unsatisfiable.
// RFC 9110 lets a server ignore a Range it does not support, so several
// ranges and malformed ones are kNone rather than an error.
RangeRequest parse_range(std::string_view value, uint64_t size);

}  // namespace ultron::server
