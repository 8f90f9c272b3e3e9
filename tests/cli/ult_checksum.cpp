// ult_checksum: rewrites the checksum of the chunks at the given byte offsets
// of a .ult, in place, from their length and type fields (format-spec/ult.md
// §4), so a shell test can forge a field deep inside a chunk and reach the
// check behind the checksum.
//   ult_checksum FILE OFFSET...
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "ultron/byte_source.h"
#include "ultron/checksum.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: ult_checksum FILE OFFSET...\n");
    return 2;
  }
  auto bytes = ultron::read_file_bytes(argv[1]);
  if (!bytes.ok()) {
    std::fprintf(stderr, "ult_checksum: %s\n", bytes.status().message().c_str());
    return 1;
  }
  std::vector<uint8_t>& b = *bytes;
  for (int i = 2; i < argc; ++i) {
    const uint64_t at = std::strtoull(argv[i], nullptr, 10);
    if (at + 8 > b.size()) return std::fprintf(stderr, "ult_checksum: no chunk header at %s\n", argv[i]), 1;
    const uint64_t length = b[at] | b[at + 1] << 8 | b[at + 2] << 16 | uint64_t(b[at + 3]) << 24;
    if (at + 16 + length > b.size()) return std::fprintf(stderr, "ult_checksum: chunk at %s passes the end\n", argv[i]), 1;
    const uint64_t sum = ultron::xxh3_64(&b[at + 4], 4 + length);
    for (int k = 0; k < 8; ++k) b[at + 8 + length + k] = static_cast<uint8_t>(sum >> (8 * k));
  }
  const ultron::Status s = ultron::write_file_bytes(argv[1], b.data(), b.size());
  if (!s.ok()) return std::fprintf(stderr, "ult_checksum: %s\n", s.message().c_str()), 1;
  return 0;
}
