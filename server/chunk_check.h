// Checking a chunk's checksum while its bytes stream through in pieces, so a
// splice verifies each segment (format-spec/ult.md, "Splicing") without
// holding it whole: the verdict comes with the last piece, before that piece
// is sent, so a client never receives a complete bad chunk.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "ultron/checksum.h"
#include "ultron/status.h"

namespace ultron::server {

class ChunkCheck {
 public:
  // `size`: bytes of the whole chunk (header, payload, checksum); `type`: the
  // four-character code it must have.
  ChunkCheck(uint64_t size, uint32_t type);
  // The next `n` bytes of the chunk, in order. Fails as soon as the header
  // disagrees, and with the last byte when the checksum does not match.
  Status update(const uint8_t* data, size_t n);
  bool complete() const { return seen_ == size_; }

 private:
  uint64_t size_;
  uint32_t type_;
  uint64_t seen_ = 0;
  uint8_t head_[8] = {};
  uint8_t stored_[8] = {};
  std::unique_ptr<Xxh3Hasher> hash_ = std::make_unique<Xxh3Hasher>();
};

}  // namespace ultron::server
