// The container's part of a segment chunk, SEGM ("Segment" in
// format-spec/ult.md): numbers and per-frame times before the codec payload.
#include <limits>

#include "format.h"
#include "ultron/byte_io.h"

namespace ultron {

bool operator==(const SegmentInfo& a, const SegmentInfo& b) {
  return a.number == b.number && a.first_frame == b.first_frame && a.timestamps == b.timestamps;
}

namespace ult {
namespace {

size_t varint_size(uint64_t v) {
  size_t n = 1;
  for (; v >= 0x80; v >>= 7) ++n;
  return n;
}

}  // namespace

Result<SegmentFixed> decode_segment_fixed(const uint8_t* fixed, uint64_t payload_size, const ContainerLimits& limits,
                                          uint16_t file_minor, const std::string& what) {
  if (payload_size < kSegmentFixedSize)
    return truncated(what + ": " + std::to_string(payload_size) + " payload bytes, a segment needs at least " +
                     std::to_string(kSegmentFixedSize));
  SegmentFixed s;
  s.number = load_u64(fixed);
  s.first_frame = load_u64(fixed + 8);
  s.frame_count = load_u32(fixed + 16);
  const uint32_t flags = load_u32(fixed + 20);
  s.first_timestamp = static_cast<int64_t>(load_u64(fixed + 24));
  if (s.frame_count == 0) return corrupt(what + ": frame count 0 (a segment holds at least one frame)");
  if (s.frame_count > limits.max_frames_per_segment)
    return limit_exceeded(what + ": frame count " + std::to_string(s.frame_count) + " exceeds the limit " +
                          std::to_string(limits.max_frames_per_segment));
  // Each frame after the first has a timestamp delta of at least one byte.
  if (s.frame_count - 1 > payload_size - kSegmentFixedSize)
    return truncated(what + ": " + std::to_string(s.frame_count) + " frames need at least " +
                     std::to_string(s.frame_count - 1) + " bytes of timestamp deltas, the payload has " +
                     std::to_string(payload_size - kSegmentFixedSize) + " after the fixed fields");
  ULTRON_RETURN_IF_ERROR(check_reserved(what, "flags", flags, file_minor));
  if (s.first_frame > std::numeric_limits<uint64_t>::max() - s.frame_count)
    return corrupt(what + ": first frame " + std::to_string(s.first_frame) + " overflows");
  return s;
}

Status check_segment_info(const SegmentInfo& info, const ContainerLimits& limits) {
  const size_t n = info.timestamps.size();
  if (n == 0) return invalid_argument("segment " + std::to_string(info.number) + " has no frames");
  if (n > limits.max_frames_per_segment)
    return invalid_argument("segment " + std::to_string(info.number) + " has " + std::to_string(n) +
                            " frames, over the limit " + std::to_string(limits.max_frames_per_segment));
  if (info.first_frame > std::numeric_limits<uint64_t>::max() - n)
    return invalid_argument("segment " + std::to_string(info.number) + ": first frame " +
                            std::to_string(info.first_frame) + " overflows");
  for (size_t i = 1; i < n; ++i) {
    if (info.timestamps[i] < info.timestamps[i - 1])
      return invalid_argument("segment " + std::to_string(info.number) + ": timestamp of frame " + std::to_string(i) +
                              " goes back in time (" + std::to_string(info.timestamps[i]) + " after " +
                              std::to_string(info.timestamps[i - 1]) + ")");
  }
  return ok_status();
}

void encode_segment_header(const SegmentInfo& info, std::vector<uint8_t>& out) {
  ByteWriter w(out);
  w.u64(info.number);
  w.u64(info.first_frame);
  w.u32(info.frame_count());
  w.u32(0);  // flags
  w.i64(info.timestamps.front());
  for (size_t i = 1; i < info.timestamps.size(); ++i)
    w.varint(static_cast<uint64_t>(info.timestamps[i]) - static_cast<uint64_t>(info.timestamps[i - 1]));
}

Result<size_t> decode_segment_info(const uint8_t* payload, size_t size, const ContainerLimits& limits,
                                   uint16_t file_minor, const std::string& what, SegmentInfo* info) {
  ULTRON_ASSIGN_OR_RETURN(const SegmentFixed s, decode_segment_fixed(payload, size, limits, file_minor, what));
  ByteReader r(payload, size, what);
  r.skip(kSegmentFixedSize);
  info->number = s.number;
  info->first_frame = s.first_frame;
  info->timestamps.clear();
  info->timestamps.reserve(s.frame_count);
  info->timestamps.push_back(s.first_timestamp);
  int64_t t = s.first_timestamp;
  for (uint32_t i = 1; i < s.frame_count; ++i) {
    const size_t at = r.position();
    const uint64_t delta = r.varint();
    if (!r.ok()) return r.status();
    // One encoding per value, so that a file has one byte form.
    if (r.position() - at != varint_size(delta))
      return corrupt(what + ": timestamp delta of frame " + std::to_string(i) + " is not minimally encoded");
    // In unsigned arithmetic, so that the check itself cannot overflow when t < 0.
    const uint64_t headroom = static_cast<uint64_t>(std::numeric_limits<int64_t>::max()) - static_cast<uint64_t>(t);
    if (delta > headroom) return corrupt(what + ": timestamp of frame " + std::to_string(i) + " overflows 64 bits");
    t = static_cast<int64_t>(static_cast<uint64_t>(t) + delta);
    info->timestamps.push_back(t);
  }
  return r.position();
}

Result<SegmentPacket> decode_segment(const uint8_t* payload, size_t size, const ContainerLimits& limits,
                                     uint16_t file_minor, const std::string& what) {
  SegmentPacket p;
  ULTRON_ASSIGN_OR_RETURN(const size_t codec, decode_segment_info(payload, size, limits, file_minor, what, &p.info));
  p.payload.assign(payload + codec, payload + size);
  return p;
}

Result<SegmentPacket> decode_segment_chunk(std::vector<uint8_t> chunk, const ContainerLimits& limits,
                                           uint16_t file_minor, const std::string& what) {
  SegmentPacket p;
  const size_t payload_size = chunk.size() - kChunkOverhead;
  ULTRON_ASSIGN_OR_RETURN(const size_t codec, decode_segment_info(chunk.data() + kChunkHeaderSize, payload_size, limits,
                                                                  file_minor, what, &p.info));
  // The chunk's buffer becomes the payload's: a segment of megabytes is not copied again.
  chunk.resize(kChunkHeaderSize + payload_size);
  chunk.erase(chunk.begin(), chunk.begin() + static_cast<ptrdiff_t>(kChunkHeaderSize + codec));
  p.payload = std::move(chunk);
  return p;
}

IndexEntry entry_for(const SegmentFixed& s, uint64_t offset, uint64_t chunk_size) {
  IndexEntry e;
  e.number = s.number;
  e.offset = offset;
  e.size = chunk_size;
  e.first_frame = s.first_frame;
  e.frame_count = s.frame_count;
  e.first_timestamp = s.first_timestamp;
  return e;
}

}  // namespace ult
}  // namespace ultron
