// Resynchronisation after a bad chunk ("Recovery" in format-spec/ult.md):
// the next offset where a whole, valid chunk of a known type (or another
// stream's signature) lies. A 64-bit checksum makes a false match in
// arbitrary bytes a 2^-64 event.
#include <algorithm>

#include "scan.h"

namespace ultron::ult {

Result<std::optional<uint64_t>> resync(const RandomAccess& src, const uint64_t from, const ContainerLimits& limits,
                                       uint64_t* hashed) {
  constexpr size_t kBlock = 1 << 16;
  const uint64_t size = src.size();
  std::vector<uint8_t> block;
  std::vector<uint8_t> chunk;  // one buffer for every candidate checked
  for (uint64_t base = from; base < size && size - base >= kChunkHeaderSize; base += kBlock) {
    // Blocks overlap by a header, so no candidate straddles two of them unseen.
    const size_t n = static_cast<size_t>(std::min<uint64_t>(kBlock + kChunkHeaderSize - 1, size - base));
    block.resize(n);
    ULTRON_RETURN_IF_ERROR(src.read(base, n, block.data()));
    for (size_t i = 0; i < kBlock && i + kChunkHeaderSize <= n; ++i) {
      const uint8_t* p = block.data() + i;
      if (!resync_candidate(p, limits)) continue;
      const uint64_t at = base + i;
      if (is_signature(p)) return std::optional<uint64_t>(at);
      const ChunkHeader h = parse_chunk_header(p);
      if (h.total() > size - at) continue;
      if (*hashed + h.total() > resync_hash_allowance(at)) continue;
      *hashed += h.total();
      if (chunk.size() < h.total()) chunk.resize(static_cast<size_t>(h.total()));
      ULTRON_RETURN_IF_ERROR(src.read(at, static_cast<size_t>(h.total()), chunk.data()));
      if (checksum_matches(chunk.data(), static_cast<size_t>(h.total()))) return std::optional<uint64_t>(at);
    }
  }
  return std::optional<uint64_t>();
}

}  // namespace ultron::ult
