#include "frame_pattern.h"

#include <cctype>
#include <optional>

namespace ultron {

Result<FrameConversion> find_frame_conversion(const std::string& pattern, const std::string& what) {
  std::optional<FrameConversion> found;
  const Status not_one = invalid_argument(pattern + ": " + what + " needs exactly one integer conversion such as %05d");
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') continue;
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      ++i;
      continue;
    }
    if (found) return not_one;
    size_t q = i + 1;
    while (q < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[q]))) ++q;
    if (q >= pattern.size() || (pattern[q] != 'd' && pattern[q] != 'i' && pattern[q] != 'u'))
      return invalid_argument(pattern + ": " + what + "'s conversion must be %d (with an optional width such as %05d)");
    size_t width = i + 1;  // past the zero flags
    while (width < q && pattern[width] == '0') ++width;
    if (q - width > 2 || (q > width && std::stoi(pattern.substr(width, q - width)) > kMaxFramePatternWidth))
      return invalid_argument(pattern + ": " + what + "'s width is at most " + std::to_string(kMaxFramePatternWidth));
    found = FrameConversion{i, q};
    i = q;
  }
  if (!found) return not_one;
  return *found;
}

}  // namespace ultron
