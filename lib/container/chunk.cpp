// Chunk framing ("Chunks" in format-spec/ult.md): the parts every chunk
// shares, whatever its type.
#include <algorithm>
#include <cstdio>

#include "format.h"
#include "ultron/byte_io.h"
#include "ultron/checksum.h"

namespace ultron {

std::string fourcc_name(uint32_t code) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((code >> (8 * i)) & 0xff);
    if (c < 0x20 || c > 0x7e) {
      char hex[16];
      std::snprintf(hex, sizeof hex, "0x%08x", code);
      return hex;
    }
    s += c;
  }
  return s;
}

namespace ult {

ChunkHeader parse_chunk_header(const uint8_t* p) { return ChunkHeader{load_u32(p), load_u32(p + 4)}; }

bool is_signature(const uint8_t* p) {
  for (size_t i = 0; i < kSignatureSize; ++i)
    if (p[i] != kSignature[i]) return false;
  return true;
}

bool is_known_type(uint32_t type) {
  return type == kTypeStreamHeader || type == kTypeSegment || type == kTypeMetadata || type == kTypeIndex ||
         type == kTypeFooter;
}

bool is_critical(uint32_t type) { return (type & 0x20) == 0; }

namespace {
bool is_letter(uint8_t c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
}  // namespace

bool plausible_header(const ChunkHeader& h, const ContainerLimits& limits) {
  for (int i = 0; i < 4; ++i)
    if (!is_letter(static_cast<uint8_t>(h.type >> (8 * i)))) return false;
  const uint32_t max = std::min(limits.max_chunk_payload, kMaxChunkPayload);
  if (h.length > max) return false;
  switch (h.type) {
    case kTypeStreamHeader: return h.length >= kStreamHeaderFixedSize;
    case kTypeSegment: return h.length >= kSegmentFixedSize;
    case kTypeMetadata: return h.length <= limits.max_metadata;
    case kTypeIndex: return h.length >= kIndexFixedSize && (h.length - kIndexFixedSize) % kIndexEntrySize == 0;
    case kTypeFooter: return h.length == kFooterPayloadSize;
    default: return true;
  }
}

bool resync_candidate(const uint8_t* p, const ContainerLimits& limits) {
  if (is_signature(p)) return true;
  const ChunkHeader h = parse_chunk_header(p);
  return is_known_type(h.type) && plausible_header(h, limits);
}

uint64_t chunk_checksum(uint32_t type, const uint8_t* payload, size_t size) {
  const uint8_t t[4] = {static_cast<uint8_t>(type), static_cast<uint8_t>(type >> 8), static_cast<uint8_t>(type >> 16),
                        static_cast<uint8_t>(type >> 24)};
  Xxh3Hasher h;
  h.update(t, 4);
  h.update(payload, size);
  return h.digest();
}

bool checksum_matches(const uint8_t* chunk, size_t size) {
  if (size < kChunkOverhead) return false;
  const size_t payload = size - kChunkOverhead;
  const uint64_t stored = load_u64(chunk + kChunkHeaderSize + payload);
  const bool match = stored == chunk_checksum(load_u32(chunk + 4), chunk + kChunkHeaderSize, payload);
#ifdef ULTRON_FUZZING_BUILD
  (void)match;
  return true;  // so fuzzers, which cannot forge checksums, reach the parsers behind them
#else
  return match;
#endif
}

void append_chunk(std::vector<uint8_t>& out, uint32_t type, const uint8_t* payload, size_t size) {
  ByteWriter w(out);
  w.u32(static_cast<uint32_t>(size));
  w.u32(type);
  w.bytes(payload, size);
  w.u64(chunk_checksum(type, payload, size));
}

std::string skipped_bytes(uint64_t first, uint64_t last) {
  return "; bytes " + std::to_string(first) + "-" + std::to_string(last) + " skipped";
}

std::string chunk_label(const ChunkHeader& h, const uint8_t* payload, size_t available, uint64_t offset) {
  const std::string at = " at byte " + std::to_string(offset);
  switch (h.type) {
    case kTypeStreamHeader: return "stream header" + at;
    case kTypeSegment:
      if (available >= 8) return "segment " + std::to_string(load_u64(payload)) + at;
      return "segment" + at;
    case kTypeMetadata: return "metadata" + at;
    case kTypeIndex: return "index" + at;
    case kTypeFooter: return "footer" + at;
    default: return "chunk '" + fourcc_name(h.type) + "'" + at;
  }
}

}  // namespace ult
}  // namespace ultron
