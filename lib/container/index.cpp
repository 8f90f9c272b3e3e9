// The index chunk (sidx) and the footer (foot): "Index" and "Footer" in
// format-spec/ult.md, and the rules an index must satisfy to be trusted.
#include <algorithm>
#include <cstring>

#include "format.h"
#include "ultron/byte_io.h"

namespace ultron {

bool operator==(const IndexEntry& a, const IndexEntry& b) {
  return a.number == b.number && a.offset == b.offset && a.size == b.size && a.first_frame == b.first_frame &&
         a.frame_count == b.frame_count && a.first_timestamp == b.first_timestamp;
}

namespace ult {

std::vector<uint8_t> encode_index(const std::vector<IndexEntry>& entries) {
  std::vector<uint8_t> out;
  out.reserve(kIndexFixedSize + kIndexEntrySize * entries.size());
  ByteWriter w(out);
  w.u64(entries.size());
  for (const IndexEntry& e : entries) {
    w.u64(e.number);
    w.u64(e.offset);
    w.u64(e.size);
    w.u64(e.first_frame);
    w.u32(e.frame_count);
    w.i64(e.first_timestamp);
  }
  return out;
}

Result<std::vector<IndexEntry>> decode_index(const uint8_t* payload, size_t size, const ContainerLimits& limits,
                                             const std::string& what) {
  ByteReader r(payload, size, what);
  const uint64_t n = r.count(r.u64(), limits.max_segments, kIndexEntrySize, "entry count");
  if (!r.ok()) return r.status();
  std::vector<IndexEntry> entries(n);
  for (IndexEntry& e : entries) {
    e.number = r.u64();
    e.offset = r.u64();
    e.size = r.u64();
    e.first_frame = r.u64();
    e.frame_count = r.u32();
    e.first_timestamp = r.i64();
  }
  ULTRON_RETURN_IF_ERROR(r.finish());
  return entries;
}

std::vector<uint8_t> encode_footer(uint64_t index_offset) {
  std::vector<uint8_t> out;
  ByteWriter w(out);
  w.u64(index_offset);
  w.bytes(kFooterMagic, sizeof kFooterMagic);
  return out;
}

Result<uint64_t> decode_footer(const uint8_t* payload, size_t size, const std::string& what) {
  if (size != kFooterPayloadSize)
    return corrupt(what + ": " + std::to_string(size) + " payload bytes, a footer has " +
                   std::to_string(kFooterPayloadSize));
  if (std::memcmp(payload + 8, kFooterMagic, sizeof kFooterMagic) != 0) return corrupt(what + ": bad footer magic");
  return load_u64(payload);
}

void append_index_and_footer(std::vector<uint8_t>& out, const std::vector<IndexEntry>& entries, uint64_t index_offset) {
  const std::vector<uint8_t> index = encode_index(entries);
  append_chunk(out, kTypeIndex, index.data(), index.size());
  const std::vector<uint8_t> footer = encode_footer(index_offset);
  append_chunk(out, kTypeFooter, footer.data(), footer.size());
}

std::string sequence_error(const IndexEntry& prev, const IndexEntry& next) {
  const std::string n = "segment " + std::to_string(next.number);
  // (No segment can follow the largest number.)
  if (prev.number == ~uint64_t{0} || next.number != prev.number + 1)
    return n + " follows segment " + std::to_string(prev.number);
  if (next.first_frame != prev.first_frame + prev.frame_count)
    return n + " starts at frame " + std::to_string(next.first_frame) + ", segment " + std::to_string(prev.number) +
           " ends before frame " + std::to_string(prev.first_frame + prev.frame_count);
  if (next.first_timestamp < prev.first_timestamp)
    return n + " starts at time " + std::to_string(next.first_timestamp) + ", before segment " +
           std::to_string(prev.number) + " (" + std::to_string(prev.first_timestamp) + ")";
  return {};
}

std::string index_layout_error(const std::vector<IndexEntry>& entries, uint64_t begin, uint64_t end,
                               const ContainerLimits& limits) {
  const uint64_t max_payload = std::min(limits.max_chunk_payload, kMaxChunkPayload);
  uint64_t at = begin;
  for (size_t i = 0; i < entries.size(); ++i) {
    const IndexEntry& e = entries[i];
    const std::string what = "index entry " + std::to_string(i) + " (segment " + std::to_string(e.number) + ")";
    if (e.size < kChunkOverhead + kSegmentFixedSize || e.size - kChunkOverhead > max_payload)
      return what + ": size " + std::to_string(e.size) + " is not a possible segment chunk size";
    if (e.frame_count == 0 || e.frame_count > limits.max_frames_per_segment)
      return what + ": frame count " + std::to_string(e.frame_count) + " out of range";
    if (e.offset < at || e.offset > end || e.size > end - e.offset)
      return what + ": bytes " + std::to_string(e.offset) + "+" + std::to_string(e.size) + " are not inside bytes " +
             std::to_string(at) + "-" + std::to_string(end) + " after the previous segment";
    if (i > 0) {
      const std::string s = sequence_error(entries[i - 1], e);
      if (!s.empty()) return what + ": " + s;
    }
    at = e.offset + e.size;
  }
  return {};
}

namespace {
std::string describe(const IndexEntry& e) {
  return "segment " + std::to_string(e.number) + " at byte " + std::to_string(e.offset) + " (" +
         std::to_string(e.size) + " bytes, " + std::to_string(e.frame_count) + " frames from frame " +
         std::to_string(e.first_frame) + ", time " + std::to_string(e.first_timestamp) + ")";
}
}  // namespace

std::string index_mismatch(const std::vector<IndexEntry>& index, const std::vector<IndexEntry>& seen, bool complete) {
  if (complete && index.size() != seen.size())
    return "the index lists " + std::to_string(index.size()) + " segment(s), the file holds " +
           std::to_string(seen.size());
  size_t i = 0;
  for (const IndexEntry& s : seen) {
    while (i < index.size() && index[i].offset < s.offset) ++i;
    if (i == index.size()) return "the index does not list " + describe(s);
    if (!(index[i] == s)) return "the index says " + describe(index[i]) + ", the file has " + describe(s);
  }
  return {};
}

}  // namespace ult
}  // namespace ultron
