// A whole .ult decoded two ways: the push StreamingDecoder (fed in two
// pieces, split where the input says), and random access through
// UltReader::open_bytes + decode_packet per segment (what SegmentReader
// does). Neither may crash; every frame is a well-formed mesh; on a clean
// file both ways give the same frames.
#include <map>

#include "fuzz_util.h"
#include "ultron/decoder.h"

using namespace ultron;

namespace {

struct Key {
  uint64_t segment, index;
  bool operator<(const Key& o) const { return segment != o.segment ? segment < o.segment : index < o.index; }
};

void check_frame(const DecodedFrame& f) { fuzz::check_mesh_read(f.mesh); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Push decoding.
  StreamingDecoder dec;
  const size_t split = size ? (data[size - 1] * size) / 256 : 0;
  std::map<Key, Mesh> streamed;
  bool stream_clean = true;
  Status s = dec.feed(data, split);
  if (s.ok()) s = dec.feed(data + split, size - split);
  if (s.ok()) s = dec.finish();
  if (!s.ok()) {
    fuzz::check_error(s);
    stream_clean = false;
  }
  size_t frames = 0;
  while (std::optional<DecodedFrame> f = dec.next_frame()) {
    check_frame(*f);
    if (++frames <= 4096) streamed[{f->segment, f->index}] = std::move(f->mesh);
  }
  for (const Status& p : dec.take_problems()) {
    fuzz::check_error(p);
    stream_clean = false;
  }

  // Random access.
  Result<std::unique_ptr<UltReader>> r = UltReader::open_bytes(std::vector<uint8_t>(data, data + size), {},
                                                               OpenMode::kVerify);
  if (!r.ok()) {
    fuzz::check_error(r.status());
    return 0;
  }
  const UltReader& reader = **r;
  const bool clean = stream_clean && reader.problems().empty() && frames <= 4096;
  size_t random_frames = 0;
  for (size_t i = 0; i < reader.segments().size(); ++i) {
    Result<SegmentPacket> packet = reader.read_segment(i);
    if (!packet.ok()) {
      fuzz::check_error(packet.status());
      FUZZ_CHECK(!clean);
      continue;
    }
    Result<std::vector<DecodedFrame>> decoded = decode_packet(reader.header(), *packet);
    if (!decoded.ok()) {
      fuzz::check_error(decoded.status());
      FUZZ_CHECK(!clean, "a segment the stream decoded fails by random access: " + decoded.status().message());
      continue;
    }
    for (const DecodedFrame& f : *decoded) {
      check_frame(f);
      ++random_frames;
      if (!clean) continue;
      auto it = streamed.find({f.segment, f.index});
      FUZZ_CHECK(it != streamed.end(), "a frame decoded by random access is missing from the stream");
      FUZZ_CHECK(fuzz::same_mesh(it->second, f.mesh), "random access and the stream decode a frame differently");
    }
  }
  if (clean) FUZZ_CHECK(random_frames == frames, std::to_string(random_frames) + " vs " + std::to_string(frames));
  return 0;
}
