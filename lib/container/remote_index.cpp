// The index and footer as standalone bytes: what a streaming splicer appends
// and what a remote reader fetches with range requests. The checks are those
// of lookup_index, minus what needs the rest of the file.
#include "format.h"

namespace ultron {

std::vector<uint8_t> index_and_footer(const std::vector<IndexEntry>& entries, uint64_t index_offset) {
  std::vector<uint8_t> out;
  ult::append_index_and_footer(out, entries, index_offset);
  return out;
}

uint64_t index_and_footer_size(size_t entries) {
  return ult::kChunkOverhead + ult::kIndexFixedSize + ult::kIndexEntrySize * static_cast<uint64_t>(entries) +
         ult::kFooterChunkSize;
}

Result<uint64_t> parse_footer(const uint8_t* bytes, size_t size) {
  if (size != ult::kFooterChunkSize)
    return invalid_argument("a footer is " + std::to_string(ult::kFooterChunkSize) + " bytes, not " +
                            std::to_string(size));
  const ult::ChunkHeader h = ult::parse_chunk_header(bytes);
  if (h.type != ult::kTypeFooter || h.length != ult::kFooterPayloadSize)
    return corrupt("no footer: the file was not closed by its writer (live or crashed)");
  if (!ult::checksum_matches(bytes, size)) return corrupt("footer: checksum mismatch");
  return ult::decode_footer(bytes + ult::kChunkHeaderSize, h.length, "footer");
}

Result<std::vector<IndexEntry>> parse_index_chunk(const uint8_t* bytes, size_t size, uint64_t index_offset,
                                                  const ContainerLimits& limits) {
  const std::string what = "index at byte " + std::to_string(index_offset);
  if (size < ult::kChunkHeaderSize) return truncated(what + ": " + std::to_string(size) + " bytes");
  const ult::ChunkHeader h = ult::parse_chunk_header(bytes);
  if (h.type != ult::kTypeIndex || !ult::plausible_header(h, limits) || h.total() != size)
    return corrupt(what + ": not an index chunk of " + std::to_string(size) + " bytes");
  if (!ult::checksum_matches(bytes, size)) return corrupt(what + ": checksum mismatch");
  ULTRON_ASSIGN_OR_RETURN(std::vector<IndexEntry> entries,
                          ult::decode_index(bytes + ult::kChunkHeaderSize, h.length, limits, what));
  const std::string why = ult::index_layout_error(entries, ult::kMinFileSize, index_offset, limits);
  if (!why.empty()) return corrupt(what + ": " + why);
  return entries;
}

}  // namespace ultron
