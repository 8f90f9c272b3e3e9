#include "ultron/decoder.h"

namespace ultron {

Result<std::vector<DecodedFrame>> decode_packet(const StreamHeader& header, const SegmentPacket& packet,
                                                const SegmentDecodeLimits& limits) {
  if (header.codec_id != kSegmentCodecId)
    return unsupported("segments use codec " + fourcc_name(header.codec_id) + ", this decoder reads USC1");
  if (header.codec_version != kSegmentCodecVersion)
    return unsupported("codec version " + std::to_string(header.codec_version) + " (this decoder reads version " +
                       std::to_string(kSegmentCodecVersion) + ")");
  const std::string where = "segment " + std::to_string(packet.info.number);
  auto meshes = decode_segment(packet.payload.data(), packet.payload.size(), packet.info.frame_count(), limits);
  if (!meshes.ok()) return meshes.status().with_context(where);
  std::vector<DecodedFrame> frames(meshes->size());
  const double seconds_per_tick = double(header.timebase_num) / double(header.timebase_den);
  for (size_t i = 0; i < frames.size(); ++i) {
    frames[i].index = packet.info.first_frame + i;
    frames[i].segment = packet.info.number;
    frames[i].ticks = packet.info.timestamps[i];
    frames[i].time_seconds = double(frames[i].ticks) * seconds_per_tick;
    frames[i].mesh = std::move((*meshes)[i]);
  }
  return frames;
}

}  // namespace ultron
