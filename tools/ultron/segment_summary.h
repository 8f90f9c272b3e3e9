// What `ultron info` can say about a segment beyond the container's view
// (key-frame vertices and faces). The codec's side of the tool installs a
// summarizer when it is linked, e.g. from its register_* function:
//   set_segment_summarizer([](const StreamHeader& h, const SegmentPacket& p) -> Result<SegmentSummary> {...});
// so that `info` never depends on the codec library.
#pragma once

#include <cstdint>

#include "ultron/container.h"

namespace ultron::cli {

struct SegmentSummary {
  uint64_t key_vertices = 0;
  uint64_t key_faces = 0;
  uint32_t attributes = 0;  // kAttribute* bits: what its frames carry
};
using SegmentSummarizer = Result<SegmentSummary> (*)(const StreamHeader& header, const SegmentPacket& segment);

// nullptr (the default): info shows no key-frame columns.
void set_segment_summarizer(SegmentSummarizer summarizer);
SegmentSummarizer segment_summarizer();

}  // namespace ultron::cli
