// Lets `ultron info` show each segment's key frame (the container tools do
// not depend on the codec; this is where the two meet).
#include "segment_summary.h"
#include "ultron/codec.h"

namespace ultron::cli {

void install_codec_summary() {
  set_segment_summarizer([](const StreamHeader& h, const SegmentPacket& p) -> Result<SegmentSummary> {
    if (h.codec_id != kSegmentCodecId) return unsupported("segments of codec " + fourcc_name(h.codec_id));
    ULTRON_ASSIGN_OR_RETURN(SegmentStats s, inspect_segment(p.payload.data(), p.payload.size()));
    SegmentSummary out;
    out.key_vertices = s.key_vertices;
    out.key_faces = s.key_triangles;
    const auto bit = [](bool has, uint32_t attribute) { return has ? attribute : 0u; };
    out.attributes = bit(s.uvs, kAttributeUvs) | bit(s.normals, kAttributeNormals) |
                     bit(s.color_channels > 0, kAttributeColors);
    return out;
  });
}

}  // namespace ultron::cli
