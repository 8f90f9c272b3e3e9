// Little-endian serialization with bounds: the writer appends to a vector, the
// reader never reads past its span and remembers the first failure, so a parser
// can read a whole header and check once (values read after a failure are 0).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "ultron/status.h"

namespace ultron {

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<uint8_t>& out) : out_(out) {}

  void u8(uint8_t v) { out_.push_back(v); }
  void u16(uint16_t v) { put_le(v, 2); }
  void u32(uint32_t v) { put_le(v, 4); }
  void u64(uint64_t v) { put_le(v, 8); }
  void i32(int32_t v) { put_le(static_cast<uint32_t>(v), 4); }
  void i64(int64_t v) { put_le(static_cast<uint64_t>(v), 8); }
  void f32(float v);
  void f64(double v);
  // LEB128: 7 bits per byte, low bits first, high bit set on all but the last byte.
  void varint(uint64_t v);
  // Zigzag then LEB128, so small negative numbers stay short.
  void svarint(int64_t v) { varint((static_cast<uint64_t>(v) << 1) ^ static_cast<uint64_t>(v >> 63)); }
  void bytes(const void* data, size_t size);
  void bytes(const std::vector<uint8_t>& data) { bytes(data.data(), data.size()); }

  size_t size() const { return out_.size(); }

 private:
  void put_le(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  std::vector<uint8_t>& out_;
};

class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size, std::string what = "input")
      : data_(data), size_(size), what_(std::move(what)) {}

  uint8_t u8();
  uint16_t u16() { return static_cast<uint16_t>(get_le(2)); }
  uint32_t u32() { return static_cast<uint32_t>(get_le(4)); }
  uint64_t u64() { return get_le(8); }
  int32_t i32() { return static_cast<int32_t>(get_le(4)); }
  int64_t i64() { return static_cast<int64_t>(get_le(8)); }
  float f32();
  double f64();
  uint64_t varint();
  int64_t svarint() {
    uint64_t z = varint();
    return static_cast<int64_t>(z >> 1) ^ -static_cast<int64_t>(z & 1);
  }
  // Points at `size` bytes inside the buffer and advances, or fails.
  const uint8_t* bytes(size_t size);
  void skip(size_t size) { (void)bytes(size); }

  // A count that will size an allocation: fails unless count <= limit and
  // count * min_bytes_each fits in what is left (so a lying header cannot
  // make us allocate more than the input could describe).
  uint64_t count(uint64_t value, uint64_t limit, size_t min_bytes_each, const char* name);

  // Records a failure (only the first one is kept) and returns false.
  bool fail(Status status);

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  size_t position() const { return pos_; }
  size_t remaining() const { return size_ - pos_; }
  const std::string& what() const { return what_; }

  // The reader's first error, or kTrailingBytes when bytes are left over.
  Status finish() const;

 private:
  uint64_t get_le(int n);
  bool need(size_t n);

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  std::string what_;
  Status status_;
};

}  // namespace ultron
