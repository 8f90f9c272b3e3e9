#include "ultron/byte_io.h"

namespace ultron {

void ByteWriter::f32(float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  u32(bits);
}

void ByteWriter::f64(double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  u64(bits);
}

void ByteWriter::varint(uint64_t v) {
  while (v >= 0x80) {
    out_.push_back(static_cast<uint8_t>(v | 0x80));
    v >>= 7;
  }
  out_.push_back(static_cast<uint8_t>(v));
}

void ByteWriter::bytes(const void* data, size_t size) {
  if (size == 0) return;
  const auto* p = static_cast<const uint8_t*>(data);
  out_.insert(out_.end(), p, p + size);
}

bool ByteReader::fail(Status status) {
  if (status_.ok()) status_ = std::move(status);
  pos_ = size_;  // later reads fail fast and return zeros
  return false;
}

bool ByteReader::need(size_t n) {
  if (!status_.ok()) return false;
  if (n > size_ - pos_) {
    return fail(truncated(what_ + " ends at byte " + std::to_string(size_) + ", " + std::to_string(n) +
                          " more byte(s) needed at byte " + std::to_string(pos_)));
  }
  return true;
}

uint64_t ByteReader::get_le(int n) {
  if (!need(static_cast<size_t>(n))) return 0;
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(data_[pos_ + i]) << (8 * i);
  pos_ += static_cast<size_t>(n);
  return v;
}

uint8_t ByteReader::u8() {
  if (!need(1)) return 0;
  return data_[pos_++];
}

float ByteReader::f32() {
  uint32_t bits = u32();
  float v;
  std::memcpy(&v, &bits, 4);
  return v;
}

double ByteReader::f64() {
  uint64_t bits = u64();
  double v;
  std::memcpy(&v, &bits, 8);
  return v;
}

uint64_t ByteReader::varint() {
  uint64_t v = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    if (!need(1)) return 0;
    uint8_t b = data_[pos_++];
    // The tenth byte may only carry the single remaining bit.
    if (shift == 63 && b > 1) break;
    v |= static_cast<uint64_t>(b & 0x7f) << shift;
    if (!(b & 0x80)) return v;
  }
  fail(corrupt(what_ + ": varint longer than 64 bits at byte " + std::to_string(pos_)));
  return 0;
}

const uint8_t* ByteReader::bytes(size_t size) {
  if (!need(size)) return nullptr;
  const uint8_t* p = data_ + pos_;
  pos_ += size;
  return p;
}

uint64_t ByteReader::count(uint64_t value, uint64_t limit, size_t min_bytes_each, const char* name) {
  if (!status_.ok()) return 0;
  if (value > limit) {
    fail(limit_exceeded(what_ + ": " + name + " " + std::to_string(value) + " exceeds the limit " +
                        std::to_string(limit)));
    return 0;
  }
  if (min_bytes_each > 0 && value > remaining() / min_bytes_each) {
    fail(truncated(what_ + ": " + name + " " + std::to_string(value) + " needs at least " +
                   std::to_string(value * min_bytes_each) + " bytes, only " + std::to_string(remaining()) +
                   " left"));
    return 0;
  }
  return value;
}

Status ByteReader::finish() const {
  if (!status_.ok()) return status_;
  if (pos_ != size_) {
    return trailing_bytes(what_ + ": " + std::to_string(size_ - pos_) + " unused byte(s) after byte " +
                          std::to_string(pos_));
  }
  return ok_status();
}

}  // namespace ultron
