// GET /NAME.ult/index.json: the segment table, so that a client can seek with
// plain range requests (the prefix, then the bytes of segments N..) against
// this server or any static copy of the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ultron/container.h"

namespace ultron::server {

struct IndexView {
  std::string name;
  uint64_t bytes = 0;        // of the file now
  bool closed = false;       // has its index and footer
  bool live = false;         // still being written
  uint32_t timebase_num = 1, timebase_den = 1;
  uint64_t prefix_size = 0;  // bytes 0..prefix_size-1: signature, stream header, metadata
  const std::vector<IndexEntry>* segments = nullptr;
};

// {"name", "bytes", "closed", "live", "timebase": [num, den], "prefix_size",
//  "frames", "segments": [{"number", "offset", "size", "first_frame", "frames",
//  "first_timestamp", "first_time_s"}]}; offset and size are those of the
// whole segment chunk, so segment k is bytes offset..offset+size-1.
std::string render_index_json(const IndexView& view);

}  // namespace ultron::server
