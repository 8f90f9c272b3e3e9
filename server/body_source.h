// What a response body is made of (bytes in memory, byte ranges of the
// response's file) and where more of it comes from: all at once for a static
// file or a closed splice, piece by piece as a live file grows.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "served_file.h"
#include "splice_plan.h"

namespace ultron::server {

struct BodyPiece {
  std::vector<uint8_t> bytes;       // in memory, when length == 0
  uint64_t offset = 0, length = 0;  // else bytes offset..offset+length-1 of the file
  bool verify = false;              // the range is one whole segment chunk: check it as it is read
  static BodyPiece memory(std::vector<uint8_t> b) { return BodyPiece{std::move(b), 0, 0, false}; }
  static BodyPiece range(uint64_t offset, uint64_t length, bool verify = false) {
    return BodyPiece{{}, offset, length, verify};
  }
};

class BodySource {
 public:
  enum class Pull {
    kPieces,  // appended at least one piece
    kWait,    // nothing yet: call again when the file changed
    kEnd,     // the body is complete
    kFail,    // cannot go on (the file shrank, was replaced): drop the connection
  };
  virtual ~BodySource() = default;
  virtual Pull pull(std::deque<BodyPiece>& out, std::string* why) = 0;
};

// When a live body ends besides the writer closing the file: the file has
// not grown for `live_timeout_s` (a stalled or crashed writer), or the server
// is shutting down.
struct LiveContext {
  double live_timeout_s = 10;
  const bool* stopping = nullptr;
};

// Fixed pieces, all known at the start.
std::unique_ptr<BodySource> fixed_body(std::deque<BodyPiece> pieces);

// The file's bytes from `from` as it grows, whole chunks only, up to and
// including its footer once the writer adds it: what a client receives is then
// the file, byte for byte.
std::unique_ptr<BodySource> live_file_body(std::shared_ptr<ServedFile> file, uint64_t from, LiveContext ctx);

// A splice: the prefix, the segments of `span` (those there now and, while the
// file is live, those appended later), then an index and footer of what was
// sent, once the span's last segment was sent or the live body is over (the
// writer closed the file, stalled, or the server stops), so that every splice
// is a closed, seekable file. A segment after a gap (a damaged one was
// skipped) is not sent. Each segment is verified as it is read.
std::unique_ptr<BodySource> splice_body(std::shared_ptr<ServedFile> file, std::vector<uint8_t> prefix,
                                        SegmentSpan span, LiveContext ctx);

}  // namespace ultron::server
