// Playing a .ult back: a push decoder for streams (bytes in any chunking,
// frames out as soon as their segment is complete) and a random-access reader
// for files (seek by segment, frame or time through the index).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ultron/codec.h"
#include "ultron/container.h"
#include "ultron/mesh.h"

namespace ultron {

struct DecodedFrame {
  uint64_t index = 0;    // frame number in the original stream
  uint64_t segment = 0;  // segment number
  int64_t ticks = 0;
  double time_seconds = 0;
  Mesh mesh;
};

struct DecoderOptions {
  ContainerLimits container;
  SegmentDecodeLimits segment;
  uint64_t from_segment = 0;  // frames of earlier segments are skipped undecoded
};

// Decodes every segment of a SegmentPacket into frames.
Result<std::vector<DecodedFrame>> decode_packet(const StreamHeader& header, const SegmentPacket& packet,
                                                const SegmentDecodeLimits& limits = {});

class StreamingDecoder {
 public:
  explicit StreamingDecoder(DecoderOptions options = {});
  ~StreamingDecoder();

  // Fatal problems (not a .ult, another codec) are returned; a bad segment is
  // skipped and reported by take_problems(), decoding goes on.
  Status feed(const uint8_t* data, size_t size);
  // End of input: a stream cut inside a chunk is reported (kTruncated). The
  // decoder is then done: later feeds are refused (or, after a failed
  // finish, return its error again); frames already decoded still come out.
  Status finish();
  // Frames in order. Several streams fed one after another (chained: a new
  // stream header after a footer) each number their frames from 0.
  std::optional<DecodedFrame> next_frame();
  std::vector<Status> take_problems();

  // From now on, skip segments numbered below `segment` (a player seeking
  // forward in a live stream); decoded frames of those segments not yet
  // taken by next_frame() are dropped too. A chained stream's segments are
  // numbered from 0 again and are skipped the same way.
  void seek(uint64_t segment);
  // The bytes fed next are their file's from byte `offset` on (after a gap,
  // e.g. byte ranges fetched over HTTP); problems name the file's offsets.
  void set_source_offset(uint64_t offset);
  const StreamHeader* header() const;
  uint64_t segments_decoded() const;
  // The footer of the last stream begun has arrived: its writer closed it
  // (false again when a chained stream's header follows).
  bool ended() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Random access over a complete or growing file.
class SegmentReader {
 public:
  static Result<std::unique_ptr<SegmentReader>> open(const std::string& path, DecoderOptions options = {});
  ~SegmentReader();

  const UltReader& container() const;
  size_t segment_count() const;
  Result<std::vector<DecodedFrame>> decode(size_t position) const;  // position in container().segments()
  // Position of the segment holding frame `frame` (original numbering), if any.
  std::optional<size_t> find_frame(uint64_t frame) const;
  // Re-reads a growing file (new segments appended).
  Status refresh();

 private:
  SegmentReader();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ultron
