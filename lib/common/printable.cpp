// Messages quote their input (a PLY's first bytes, a header line, a server's
// reply); printed raw, bytes from a file or a socket could drive the terminal
// that shows them (clear it, retitle it). UTF-8 text stays as it is.
#include <cstdint>
#include <cstdio>

#include "ultron/status.h"

namespace ultron {
namespace {

// The length of the well-formed UTF-8 sequence at s[i] that is not a C1
// control (U+0080-U+009F, which terminals take as escapes), else 0.
size_t text_sequence(std::string_view s, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<uint8_t>(s[k]); };
  const uint8_t b = byte(i);
  size_t n = 0;
  uint32_t cp = 0;
  if (b >= 0xc2 && b <= 0xdf) n = 2, cp = b & 0x1f;
  else if (b >= 0xe0 && b <= 0xef) n = 3, cp = b & 0x0f;
  else if (b >= 0xf0 && b <= 0xf4) n = 4, cp = b & 0x07;
  else return 0;
  if (i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xc0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3f);
  }
  const uint32_t least[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < least[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff) || cp <= 0x9f) return 0;
  return n;
}

}  // namespace

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    const uint8_t b = static_cast<uint8_t>(text[i]);
    if (b >= 0x20 && b < 0x7f) {
      out += text[i++];
      continue;
    }
    if (const size_t n = text_sequence(text, i)) {
      out.append(text.substr(i, n));
      i += n;
      continue;
    }
    char esc[5];
    std::snprintf(esc, sizeof esc, "\\x%02x", b);
    out += esc;
    ++i;
  }
  return out;
}

}  // namespace ultron
