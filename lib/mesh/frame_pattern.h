// The one integer conversion of a frame pattern (frame_%05d.ply), for the
// inputs that expand it and the outputs that fill it in.
#pragma once

#include <cstddef>
#include <string>

#include "ultron/status.h"

namespace ultron {

// At most this width: a longer one only makes names no file system takes
// (QA: %099999d gave a 100000-character error line).
constexpr int kMaxFramePatternWidth = 32;

struct FrameConversion {
  size_t percent = 0;     // where the conversion's '%' is
  size_t conversion = 0;  // where its d, i or u is
};

// "%%" is a literal percent sign, not a conversion; the one conversion is %d,
// %i or %u with an optional width (digits, leading 0 included). `what` names
// the pattern in errors ("a frame pattern", "an output pattern").
Result<FrameConversion> find_frame_conversion(const std::string& pattern, const std::string& what);

}  // namespace ultron
