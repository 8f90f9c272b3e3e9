// Internal: positioned reads from a file or a buffer, for the reader and the
// scanner. size() is a snapshot that refresh() updates (a growing file).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ultron/status.h"

namespace ultron::ult {

class RandomAccess {
 public:
  virtual ~RandomAccess() = default;
  uint64_t size() const { return size_; }
  const std::string& name() const { return name_; }
  // Reads bytes [offset, offset + n), which must lie within size().
  virtual Status read(uint64_t offset, size_t n, uint8_t* dst) const = 0;
  Result<std::vector<uint8_t>> read_bytes(uint64_t offset, size_t n) const;
  // Picks up the current size of the underlying file.
  virtual Status refresh() = 0;

 protected:
  uint64_t size_ = 0;
  std::string name_;
};

Result<std::unique_ptr<RandomAccess>> open_file_access(const std::string& path);
std::unique_ptr<RandomAccess> memory_access(std::vector<uint8_t> bytes);

}  // namespace ultron::ult
