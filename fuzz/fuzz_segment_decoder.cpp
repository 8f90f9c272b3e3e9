// decode_segment, inspect_segment, extract_key_frame and decode_codec_config
// on arbitrary payloads. Input: byte 0 says which frame count the container
// claims (the payload's own, or one more), the rest is the codec payload.
// A payload that decodes gives frame_count meshes of the header's size, one
// connectivity, indices in range, coordinates finite.
#include <algorithm>

#include "fuzz_util.h"
#include "ultron/codec.h"

using namespace ultron;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes in(data, size);
  const uint8_t mode = in.u8();
  const uint8_t* payload = in.data();
  const size_t n = in.left();

  Result<CodecOptions> config = decode_codec_config(payload, std::min<size_t>(n, 6));
  if (!config.ok()) fuzz::check_error(config.status());

  Result<SegmentStats> stats = inspect_segment(payload, n);
  Result<std::vector<uint8_t>> key = extract_key_frame(payload, n);
  FUZZ_CHECK(stats.ok() == key.ok());
  if (!stats.ok()) {
    fuzz::check_error(stats.status());
    fuzz::check_error(key.status());
  } else {
    FUZZ_CHECK(key->size() == stats->key_bytes && stats->key_bytes <= n);
  }
  const uint32_t claimed = stats.ok() ? stats->frames + (mode & 1) : 1 + mode % 4;
  // The library's default limits: what every reader of untrusted files uses.
  Result<std::vector<Mesh>> frames = decode_segment(payload, n, claimed);
  if (!frames.ok()) {
    fuzz::check_error(frames.status());
    return 0;
  }
  FUZZ_CHECK(stats.ok(), "decoded a payload that inspect_segment rejects");
  FUZZ_CHECK(frames->size() == claimed && claimed == stats->frames);
  const Mesh& first = frames->front();
  FUZZ_CHECK(first.vertex_count() == stats->key_vertices && first.triangle_count() == stats->key_triangles);
  for (const Mesh& m : *frames) {
    fuzz::check_mesh_read(m);
    FUZZ_CHECK(m.triangles == first.triangles && m.vertex_count() == first.vertex_count());
    FUZZ_CHECK(m.uvs.size() == first.uvs.size() && m.normals.size() == first.normals.size());
    FUZZ_CHECK(m.color_channels == first.color_channels);
  }
  return 0;
}
