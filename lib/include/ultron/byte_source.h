// Pull-based byte input for parsers that must work on files, pipes and sockets
// alike: read() returns what is available (at least one byte) or 0 at end.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ultron/status.h"

namespace ultron {

class StopSignal;

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  // Reads up to `capacity` bytes into `dst`; 0 means end of stream.
  virtual Result<size_t> read(uint8_t* dst, size_t capacity) = 0;
  virtual std::string name() const = 0;
};

// Reads a file descriptor (stdin, a pipe, a socket, a file); does not own it
// unless `owns` is set. With a `stop` signal, a read waiting for bytes returns
// kCancelled as soon as the signal is raised (Ctrl-C on a silent producer).
class FdByteSource : public ByteSource {
 public:
  FdByteSource(int fd, std::string name, bool owns = false, const StopSignal* stop = nullptr)
      : fd_(fd), name_(std::move(name)), owns_(owns), stop_(stop) {}
  ~FdByteSource() override;
  FdByteSource(const FdByteSource&) = delete;
  FdByteSource& operator=(const FdByteSource&) = delete;
  Result<size_t> read(uint8_t* dst, size_t capacity) override;
  std::string name() const override { return name_; }

 private:
  int fd_;
  std::string name_;
  bool owns_;
  const StopSignal* stop_;
};

Result<std::unique_ptr<FdByteSource>> open_file_source(const std::string& path);

// Serves a buffer, at most `max_chunk` bytes per read (tests use 1 to check that
// parsers do not depend on how input is split).
class MemoryByteSource : public ByteSource {
 public:
  MemoryByteSource(const uint8_t* data, size_t size, std::string name = "memory", size_t max_chunk = SIZE_MAX)
      : data_(data), size_(size), name_(std::move(name)), max_chunk_(max_chunk) {}
  Result<size_t> read(uint8_t* dst, size_t capacity) override;
  std::string name() const override { return name_; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  std::string name_;
  size_t max_chunk_;
};

// Reads a whole file; refuses files over `max_bytes`.
Result<std::vector<uint8_t>> read_file_bytes(const std::string& path, uint64_t max_bytes = 1ull << 32);
// Writes atomically enough for tools: to path, truncating.
Status write_file_bytes(const std::string& path, const uint8_t* data, size_t size);

}  // namespace ultron
