#include "chunk_check.h"

#include <algorithm>
#include <string>

namespace ultron::server {
namespace {
uint64_t load_le(const uint8_t* p, int n) {
  uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = v << 8 | p[i];
  return v;
}
}  // namespace

ChunkCheck::ChunkCheck(uint64_t size, uint32_t type) : size_(size), type_(type) {}

Status ChunkCheck::update(const uint8_t* data, size_t n) {
  if (size_ < 16) return corrupt("a chunk has at least 16 bytes");
  if (n > size_ - seen_) return invalid_argument("more bytes than the chunk holds");
  const uint64_t begin = seen_, end = seen_ + n;
  // [0, 8): length and type; [4, size - 8): hashed; [size - 8, size): the checksum.
  for (uint64_t i = begin; i < std::min<uint64_t>(end, 8); ++i) head_[i] = data[i - begin];
  const uint64_t hash_begin = std::max<uint64_t>(begin, 4), hash_end = std::min<uint64_t>(end, size_ - 8);
  if (hash_begin < hash_end) hash_->update(data + (hash_begin - begin), hash_end - hash_begin);
  for (uint64_t i = std::max<uint64_t>(begin, size_ - 8); i < end; ++i) stored_[i - (size_ - 8)] = data[i - begin];
  seen_ = end;
  if (begin < 8 && end >= 8 &&
      (load_le(head_, 4) + 16 != size_ || static_cast<uint32_t>(load_le(head_ + 4, 4)) != type_))
    return corrupt("the chunk there is not the one the index names");
  if (seen_ == size_ && hash_->digest() != load_le(stored_, 8)) return corrupt("checksum mismatch");
  return ok_status();
}

}  // namespace ultron::server
