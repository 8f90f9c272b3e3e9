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
    out.attributes = (s.uvs ? kAttributeUvs : 0) | (s.normals ? kAttributeNormals : 0) |
                     (s.color_channels > 0 ? kAttributeColors : 0);
    return out;
  });
}

}  // namespace ultron::cli
