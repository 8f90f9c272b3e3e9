// UltWriter: appends chunks and never seeks back, so it can write to a pipe,
// a socket or a file that others read while it grows.
#include "format.h"
#include "ultron/byte_io.h"
#include "ultron/checksum.h"

namespace ultron {
namespace {

bool valid_utf8(const std::string& s) {
  static const uint32_t kMinCodePoint[4] = {0, 0x80, 0x800, 0x10000};
  size_t i = 0;
  while (i < s.size()) {
    const auto lead = static_cast<uint8_t>(s[i]);
    size_t n;  // continuation bytes
    if (lead < 0x80)
      n = 0;
    else if ((lead & 0xe0) == 0xc0)
      n = 1;
    else if ((lead & 0xf0) == 0xe0)
      n = 2;
    else if ((lead & 0xf8) == 0xf0)
      n = 3;
    else
      return false;
    if (n >= s.size() - i) return false;  // cut short
    uint32_t cp = n == 0 ? lead : lead & (0x7f >> (n + 1));
    for (size_t k = 1; k <= n; ++k) {
      const auto c = static_cast<uint8_t>(s[i + k]);
      if ((c & 0xc0) != 0x80) return false;
      cp = cp << 6 | (c & 0x3f);
    }
    // Overlong forms, surrogates and code points past U+10FFFF are not UTF-8.
    if (cp < kMinCodePoint[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return false;
    i += n + 1;
  }
  return true;
}

}  // namespace

struct UltWriter::Impl {
  ByteSink* sink = nullptr;
  ContainerLimits limits;
  uint64_t written = 0;
  std::vector<IndexEntry> index;
  int64_t last_timestamp = 0;
  bool closed = false;
  Status failed;  // the first sink error: the bytes after it are unknown, so nothing more is written

  Status usable() const {
    if (!failed.ok()) return failed;
    if (closed) return invalid_argument("the .ult writer is closed");
    return ok_status();
  }
  Status put(const uint8_t* data, size_t size) {
    if (!failed.ok()) return failed;
    failed = sink->write(data, size);
    if (failed.ok()) written += size;
    return failed;
  }
  Status put(const std::vector<uint8_t>& bytes) { return put(bytes.data(), bytes.size()); }
  Status flush() {
    if (failed.ok()) failed = sink->flush();
    return failed;
  }
  Status put_chunk(uint32_t type, const std::vector<uint8_t>& payload) {
    std::vector<uint8_t> chunk;
    ult::append_chunk(chunk, type, payload.data(), payload.size());
    return put(chunk);
  }
};

UltWriter::UltWriter() : impl_(std::make_unique<Impl>()) {}
UltWriter::~UltWriter() = default;

Result<std::unique_ptr<UltWriter>> UltWriter::create(ByteSink& sink, const StreamHeader& header) {
  std::unique_ptr<UltWriter> w(new UltWriter());
  Impl& m = *w->impl_;
  m.sink = &sink;
  ULTRON_RETURN_IF_ERROR(ult::check_stream_header(header, m.limits));
  ULTRON_RETURN_IF_ERROR(m.put(ult::kSignature, ult::kSignatureSize));
  ULTRON_RETURN_IF_ERROR(m.put_chunk(ult::kTypeStreamHeader, ult::encode_stream_header(header)));
  ULTRON_RETURN_IF_ERROR(m.flush());
  return w;
}

Status UltWriter::write_metadata(const std::string& json) {
  Impl& m = *impl_;
  ULTRON_RETURN_IF_ERROR(m.usable());
  if (json.size() > m.limits.max_metadata)
    return invalid_argument("metadata of " + std::to_string(json.size()) + " bytes exceeds the limit " +
                            std::to_string(m.limits.max_metadata));
  if (!valid_utf8(json)) return invalid_argument("metadata is not valid UTF-8");
  ULTRON_RETURN_IF_ERROR(m.put_chunk(ult::kTypeMetadata, std::vector<uint8_t>(json.begin(), json.end())));
  return m.flush();
}

Status UltWriter::write_segment(const SegmentPacket& packet) {
  Impl& m = *impl_;
  ULTRON_RETURN_IF_ERROR(m.usable());
  const SegmentInfo& info = packet.info;
  ULTRON_RETURN_IF_ERROR(ult::check_segment_info(info, m.limits));
  IndexEntry e;
  e.number = info.number;
  e.offset = m.written;
  e.first_frame = info.first_frame;
  e.frame_count = info.frame_count();
  e.first_timestamp = info.timestamps.front();
  if (!m.index.empty()) {
    const std::string s = ult::sequence_error(m.index.back(), e);
    if (!s.empty()) return invalid_argument(s);
    if (e.first_timestamp < m.last_timestamp)
      return invalid_argument("segment " + std::to_string(e.number) + " starts at time " +
                              std::to_string(e.first_timestamp) + ", before the last frame of the previous segment (" +
                              std::to_string(m.last_timestamp) + ")");
  }
  // Header, payload and checksum go out as three writes, so a large codec
  // payload is hashed and written in place, never copied.
  std::vector<uint8_t> segment_header;
  ult::encode_segment_header(info, segment_header);
  const uint64_t payload_size = segment_header.size() + packet.payload.size();
  if (payload_size > std::min(m.limits.max_chunk_payload, ult::kMaxChunkPayload))
    return invalid_argument("segment " + std::to_string(e.number) + " needs a chunk of " +
                            std::to_string(payload_size) + " bytes, over the limit " +
                            std::to_string(m.limits.max_chunk_payload));
  std::vector<uint8_t> head;
  ByteWriter hw(head);
  hw.u32(static_cast<uint32_t>(payload_size));
  hw.u32(ult::kTypeSegment);
  hw.bytes(segment_header);
  Xxh3Hasher hash;
  hash.update(head.data() + 4, head.size() - 4);
  hash.update(packet.payload.data(), packet.payload.size());
  std::vector<uint8_t> tail;
  ByteWriter(tail).u64(hash.digest());
  ULTRON_RETURN_IF_ERROR(m.put(head));
  ULTRON_RETURN_IF_ERROR(m.put(packet.payload));
  ULTRON_RETURN_IF_ERROR(m.put(tail));
  e.size = m.written - e.offset;
  m.index.push_back(e);
  m.last_timestamp = info.timestamps.back();
  return m.flush();
}

Status UltWriter::close() {
  Impl& m = *impl_;
  ULTRON_RETURN_IF_ERROR(m.usable());
  std::vector<uint8_t> tail;
  ult::append_index_and_footer(tail, m.index, m.written);
  ULTRON_RETURN_IF_ERROR(m.put(tail));
  ULTRON_RETURN_IF_ERROR(m.flush());
  m.closed = true;
  return ok_status();
}

uint64_t UltWriter::bytes_written() const { return impl_->written; }
const std::vector<IndexEntry>& UltWriter::index() const { return impl_->index; }

}  // namespace ultron
