// What seeking a .ult over HTTP needs of the file (where the prefix ends,
// where each segment is), and reading it from ultron-server's index.json.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "ultron/container.h"

namespace ultron::cli {

struct SeekTable {
  bool closed = true;
  uint64_t prefix_size = 0;
  std::vector<IndexEntry> segments;
};

// nullopt for anything but the server's shape with byte counts as JSON's
// non-negative integers (the caller then reads the footer instead).
std::optional<SeekTable> parse_index_json(const std::vector<uint8_t>& body);

}  // namespace ultron::cli
