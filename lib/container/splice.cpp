// Splicing ("Splicing" in format-spec/ult.md): the prefix and a run of
// consecutive segment chunks, byte for byte, then a new index and footer.
// No payload is decoded, so a cut costs a copy.
#include "format.h"

namespace ultron {

Status splice_segments(const UltReader& reader, size_t first, size_t last, ByteSink& out) {
  const std::vector<IndexEntry>& segments = reader.segments();
  if (first > last || last >= segments.size())
    return invalid_argument("segment positions " + std::to_string(first) + ":" + std::to_string(last) +
                            " are not within the file's " + std::to_string(segments.size()) + " segments");
  for (size_t i = first + 1; i <= last; ++i) {
    const std::string s = ult::sequence_error(segments[i - 1], segments[i]);
    if (!s.empty()) return corrupt("cannot splice across a gap: " + s);
  }
  ULTRON_ASSIGN_OR_RETURN(const std::vector<uint8_t> prefix, reader.read_prefix());
  ULTRON_RETURN_IF_ERROR(out.write(prefix.data(), prefix.size()));
  uint64_t offset = prefix.size();
  std::vector<IndexEntry> entries;
  for (size_t i = first; i <= last; ++i) {
    ULTRON_ASSIGN_OR_RETURN(const std::vector<uint8_t> chunk, reader.read_segment_chunk(i));
    ULTRON_RETURN_IF_ERROR(out.write(chunk.data(), chunk.size()));
    IndexEntry e = segments[i];
    e.offset = offset;
    entries.push_back(e);
    offset += chunk.size();
  }
  std::vector<uint8_t> tail;
  ult::append_index_and_footer(tail, entries, offset);
  ULTRON_RETURN_IF_ERROR(out.write(tail.data(), tail.size()));
  return out.flush();
}

Result<std::vector<uint8_t>> splice_segments(const UltReader& reader, size_t first, size_t last) {
  MemoryByteSink sink;
  ULTRON_RETURN_IF_ERROR(splice_segments(reader, first, last, sink));
  return std::move(sink.bytes);
}

}  // namespace ultron
