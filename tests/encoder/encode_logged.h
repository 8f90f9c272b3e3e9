// Frames through a StreamEncoder with its decision log kept: what the encoder
// and tracking tests look at (one record per frame) and the .ult bytes.
#pragma once

#include <cstdint>
#include <vector>

#include "ultron/container.h"
#include "ultron/stream_encoder.h"

namespace ultron::test {

// Frame i is stamped i / 30 s. `tracker` (may be null) is what tracks the
// frames whose connectivity differs from the key's.
inline Result<std::vector<uint8_t>> encode_logged(const std::vector<Mesh>& frames, const StreamEncoderOptions& options,
                                                  FrameTracker* tracker, std::vector<DecisionRecord>* log) {
  MemoryByteSink sink;
  ULTRON_ASSIGN_OR_RETURN(std::unique_ptr<StreamEncoder> enc, StreamEncoder::create(sink, options, tracker));
  enc->on_decision([log](const DecisionRecord& r) { log->push_back(r); });
  for (size_t i = 0; i < frames.size(); ++i) ULTRON_RETURN_IF_ERROR(enc->add_frame(frames[i], i / 30.0));
  ULTRON_RETURN_IF_ERROR(enc->finish());
  return sink.bytes;
}

}  // namespace ultron::test
