// Chunk checksums: XXH3-64 (seed 0), from libxxhash.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ultron {

uint64_t xxh3_64(const void* data, size_t size);

// Incremental form, so a chunk's type and payload are hashed without copying them together.
class Xxh3Hasher {
 public:
  Xxh3Hasher();
  ~Xxh3Hasher();
  Xxh3Hasher(const Xxh3Hasher&) = delete;
  Xxh3Hasher& operator=(const Xxh3Hasher&) = delete;
  void update(const void* data, size_t size);
  uint64_t digest() const;

 private:
  void* state_;
};

}  // namespace ultron
