// Finding the segments through the footer and the index, without touching
// the payloads: what makes opening a large closed file cheap. Everything
// checkable without reading the segments is checked, since a reader that
// trusts a wrong index would serve wrong bytes.
#include <cstring>

#include "scan.h"

namespace ultron::ult {
namespace {

IndexLookup invalid(uint64_t at, std::string why) {
  IndexLookup r;
  r.kind = IndexLookup::Kind::kInvalid;
  r.problem_offset = at;
  r.problem = std::move(why);
  return r;
}

// Empty when the segment chunk at e.offset starts as the entry says.
Result<std::string> entry_disagreement(const RandomAccess& src, const IndexEntry& e, const ContainerLimits& limits,
                                       uint16_t file_minor) {
  const std::string what = "segment at byte " + std::to_string(e.offset);
  ULTRON_ASSIGN_OR_RETURN(const std::vector<uint8_t> head,
                          src.read_bytes(e.offset, kChunkHeaderSize + kSegmentFixedSize));
  const ChunkHeader h = parse_chunk_header(head.data());
  if (h.type != kTypeSegment || h.total() != e.size)
    return "the chunk at byte " + std::to_string(e.offset) + " is '" + fourcc_name(h.type) + "' of " +
           std::to_string(h.total()) + " bytes, not a segment of " + std::to_string(e.size);
  Result<SegmentFixed> fixed = decode_segment_fixed(head.data() + kChunkHeaderSize, h.length, limits, file_minor, what);
  if (!fixed.ok()) return fixed.status().message();
  if (!(entry_for(*fixed, e.offset, h.total()) == e))
    return what + " holds segment " + std::to_string(fixed->number) + " (frames from " +
           std::to_string(fixed->first_frame) + "), the index says segment " + std::to_string(e.number) +
           " (frames from " + std::to_string(e.first_frame) + ")";
  return std::string();
}

// A chunk may disagree with a valid index because the chunk is damaged (a
// flipped length or frame number): then the index stands, and reading that
// segment reports the damage once, in the reader's words, instead of the
// index being blamed and the next segment taken for out of sequence. The
// checksum tells which is wrong. Where it holds over the chunk's own extent
// the chunk is as written and the index is wrong. Where it fails there:
// with the index's size, the chunk is damaged where the checksum covers it
// (number, frames, payload); with another size, it is the length field
// (which the checksum does not cover) that is damaged when the checksum holds
// over the index's extent. Anything else, or no segment header there at
// all, leaves nothing to say the index is right.
Result<std::string> disagreement_not_damage(const RandomAccess& src, const IndexEntry& e, const ContainerLimits& limits,
                                            uint16_t file_minor) {
  ULTRON_ASSIGN_OR_RETURN(std::string why, entry_disagreement(src, e, limits, file_minor));
  if (why.empty()) return why;
  uint8_t raw[kChunkHeaderSize];
  ULTRON_RETURN_IF_ERROR(src.read(e.offset, kChunkHeaderSize, raw));
  const ChunkHeader h = parse_chunk_header(raw);
  if (h.type != kTypeSegment || !plausible_header(h, limits)) return why;
  auto intact = [&](uint64_t size) -> Result<bool> {
    if (size > src.size() - e.offset) return false;
    ULTRON_ASSIGN_OR_RETURN(const std::vector<uint8_t> chunk, src.read_bytes(e.offset, size));
    return checksum_matches(chunk.data(), chunk.size());
  };
  ULTRON_ASSIGN_OR_RETURN(const bool as_written, intact(h.total()));
  if (as_written) return why;
  if (h.total() == e.size) return std::string();
  ULTRON_ASSIGN_OR_RETURN(const bool only_length, intact(e.size));
  return only_length ? std::string() : why;
}

}  // namespace

Result<IndexLookup> lookup_index(const RandomAccess& src, uint64_t data_begin, const ContainerLimits& limits,
                                 uint16_t file_minor) {
  const uint64_t size = src.size();
  if (size < data_begin || size - data_begin < kFooterChunkSize) return IndexLookup{};
  const uint64_t footer_at = size - kFooterChunkSize;
  ULTRON_ASSIGN_OR_RETURN(const std::vector<uint8_t> footer, src.read_bytes(footer_at, kFooterChunkSize));
  const ChunkHeader fh = parse_chunk_header(footer.data());
  if (fh.type != kTypeFooter || fh.length != kFooterPayloadSize) return IndexLookup{};
  const std::string fwhat = "footer at byte " + std::to_string(footer_at);
  if (!checksum_matches(footer.data(), footer.size())) return invalid(footer_at, fwhat + ": checksum mismatch");
  Result<uint64_t> index_at = decode_footer(footer.data() + kChunkHeaderSize, fh.length, fwhat);
  if (!index_at.ok()) return invalid(footer_at, index_at.status().message());
  const uint64_t at = *index_at;
  if (at < data_begin || at > footer_at || footer_at - at < kChunkOverhead + kIndexFixedSize)
    return invalid(footer_at, fwhat + ": points to byte " + std::to_string(at) + ", outside bytes " +
                                  std::to_string(data_begin) + "-" + std::to_string(footer_at) +
                                  " where an index can be");
  uint8_t raw[kChunkHeaderSize];
  ULTRON_RETURN_IF_ERROR(src.read(at, kChunkHeaderSize, raw));
  const ChunkHeader ih = parse_chunk_header(raw);
  const std::string what = "index at byte " + std::to_string(at);
  // The header is checked before the index is read: a footer must not make us read (or allocate) at will.
  if (ih.type != kTypeIndex || !plausible_header(ih, limits) || ih.total() != footer_at - at)
    return invalid(footer_at,
                   fwhat + ": points to byte " + std::to_string(at) + ", where no index chunk ends at the footer");
  ULTRON_ASSIGN_OR_RETURN(const std::vector<uint8_t> index, src.read_bytes(at, ih.total()));
  if (!checksum_matches(index.data(), index.size())) return invalid(at, what + ": checksum mismatch");
  Result<std::vector<IndexEntry>> entries = decode_index(index.data() + kChunkHeaderSize, ih.length, limits, what);
  if (!entries.ok()) return invalid(at, entries.status().message());
  std::string why = index_layout_error(*entries, data_begin, at, limits);
  // The prefix walk stopped at the first segment (or at the index when there is none).
  if (why.empty() && entries->empty() != (data_begin == at))
    why = "the first segment should be at byte " + std::to_string(data_begin);
  if (why.empty() && !entries->empty() && entries->front().offset != data_begin)
    why = "the first segment is at byte " + std::to_string(data_begin) + ", the index says byte " +
          std::to_string(entries->front().offset);
  if (why.empty() && !entries->empty()) {
    ULTRON_ASSIGN_OR_RETURN(why, disagreement_not_damage(src, entries->front(), limits, file_minor));
  }
  if (why.empty() && entries->size() > 1) {
    ULTRON_ASSIGN_OR_RETURN(why, disagreement_not_damage(src, entries->back(), limits, file_minor));
  }
  if (!why.empty()) return invalid(at, what + " disagrees with the file: " + why);
  IndexLookup found;
  found.kind = IndexLookup::Kind::kFound;
  found.index_offset = at;
  found.entries = std::move(entries).value();
  return found;
}

}  // namespace ultron::ult
