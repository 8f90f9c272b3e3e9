#include "ult_test_util.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>

#include "ultron/checksum.h"

namespace ultron::test {

StreamHeader test_header() {
  StreamHeader h;
  h.timebase_num = 1;
  h.timebase_den = 90000;
  h.codec_id = make_fourcc('T', 'E', 'S', 'T');
  h.codec_version = 3;
  h.attributes = kAttributeNormals | kAttributeColors;
  h.codec_config = {0xc0, 0xf1, 0x90};
  return h;
}

std::vector<uint8_t> test_payload(uint64_t number, size_t size) {
  std::vector<uint8_t> out(size);
  uint64_t x = number * 0x9e3779b97f4a7c15ull + 0x1234567;
  for (uint8_t& b : out) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    b = static_cast<uint8_t>(x >> 24);
  }
  return out;
}

SegmentPacket test_segment(uint64_t number, uint64_t first_frame, uint32_t frames, size_t payload_size) {
  SegmentPacket p;
  p.info.number = number;
  p.info.first_frame = first_frame;
  for (uint32_t i = 0; i < frames; ++i) {
    const uint64_t f = first_frame + i;
    p.info.timestamps.push_back(static_cast<int64_t>(f * 3000 + (f % 3) * 7));
  }
  p.payload = test_payload(number, payload_size);
  return p;
}

TestFile make_file(const FileSpec& spec) {
  TestFile t;
  MemoryByteSink sink;
  auto w = UltWriter::create(sink, test_header());
  if (!w.ok()) std::abort();
  for (const std::string& m : spec.metadata)
    if (!(*w)->write_metadata(m).ok()) std::abort();
  uint64_t frame = 0;
  for (size_t i = 0; i < spec.segments; ++i) {
    SegmentPacket p = test_segment(spec.first_number + i, frame, spec.frames[i % spec.frames.size()],
                                   spec.payload[i % spec.payload.size()]);
    frame += p.info.frame_count();
    if (!(*w)->write_segment(p).ok()) std::abort();
    t.segments.push_back(std::move(p));
  }
  t.data_end = (*w)->bytes_written();
  t.index = (*w)->index();
  if (spec.close && !(*w)->close().ok()) std::abort();
  t.bytes = sink.bytes;
  return t;
}

std::vector<uint8_t> slice(const std::vector<uint8_t>& bytes, uint64_t offset, uint64_t size) {
  return std::vector<uint8_t>(bytes.begin() + static_cast<ptrdiff_t>(offset),
                              bytes.begin() + static_cast<ptrdiff_t>(offset + size));
}

std::vector<uint8_t> with_garbage(const std::vector<uint8_t>& bytes, uint64_t at, size_t n) {
  std::vector<uint8_t> out = bytes;
  const std::vector<uint8_t> junk = test_payload(at * 31 + n, n);
  out.insert(out.begin() + static_cast<ptrdiff_t>(at), junk.begin(), junk.end());
  return out;
}

namespace {
uint32_t type_code(const std::string& type) { return make_fourcc(type[0], type[1], type[2], type[3]); }
uint64_t load(const std::vector<uint8_t>& b, uint64_t at, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(b[at + i]) << (8 * i);
  return v;
}
void store(std::vector<uint8_t>& b, uint64_t at, uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b[at + i] = static_cast<uint8_t>(v >> (8 * i));
}
}  // namespace

std::vector<uint8_t> chunk(const std::string& type, const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> out(8 + payload.size() + 8);
  store(out, 0, payload.size(), 4);
  store(out, 4, type_code(type), 4);
  std::copy(payload.begin(), payload.end(), out.begin() + 8);
  reseal_chunk(out, 0);
  return out;
}

void reseal_chunk(std::vector<uint8_t>& bytes, uint64_t offset) {
  const uint64_t length = load(bytes, offset, 4);
  store(bytes, offset + 8 + length, xxh3_64(bytes.data() + offset + 4, 4 + length), 8);
}

void put_u64(std::vector<uint8_t>& bytes, uint64_t offset, uint64_t value) { store(bytes, offset, value, 8); }
void put_u32(std::vector<uint8_t>& bytes, uint64_t offset, uint32_t value) { store(bytes, offset, value, 4); }

std::string temp_path(const std::string& name) {
  // Memory when it is there: repair tests fsync hundreds of times, which on a
  // shared disk costs seconds and tests nothing more.
  const char* dir = std::getenv("TMPDIR");
  std::string base = dir ? dir : ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  return base + "/ultron_container_test_" + std::to_string(::getpid()) + "_" + name;
}

void write_file(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

namespace {
std::string describe(const Demuxer::Event& e) {
  using K = Demuxer::Event::Kind;
  std::string s = "@" + std::to_string(e.offset) + " ";
  switch (e.kind) {
    case K::kHeader: return s + "header " + fourcc_name(e.header.codec_id);
    case K::kMetadata: return s + "metadata " + e.metadata;
    case K::kSegment: {
      s += "segment " + std::to_string(e.segment.info.number) + " frames";
      for (int64_t t : e.segment.info.timestamps) s += " " + std::to_string(t);
      return s + " payload " + std::to_string(e.segment.payload.size()) + " hash " +
             std::to_string(xxh3_64(e.segment.payload.data(), e.segment.payload.size()));
    }
    case K::kIndex: return s + "index of " + std::to_string(e.index.size());
    case K::kEnd: return s + "end";
    case K::kError: return s + "error " + e.error.message();
  }
  return s + "?";
}
}  // namespace

std::vector<std::string> demux_events(const std::vector<uint8_t>& bytes, const std::vector<size_t>& pieces,
                                      ContainerLimits limits) {
  Demuxer d(limits);
  std::vector<std::string> out;
  Status status;
  size_t at = 0;
  for (size_t k = 0; at < bytes.size() && status.ok(); ++k) {
    const size_t n = pieces.empty() ? bytes.size() : std::min(pieces[k % pieces.size()], bytes.size() - at);
    status = d.feed(bytes.data() + at, n);
    at += n;
    while (auto e = d.next()) out.push_back(describe(*e));
  }
  if (status.ok()) status = d.finish();
  while (auto e = d.next()) out.push_back(describe(*e));
  out.push_back("status " + std::string(error_code_name(status.code())) + " " + status.message());
  return out;
}

}  // namespace ultron::test
