// Adaptive binary range coder: the entropy coder of every per-frame stream.
// Probabilities are 16-bit estimates of P(bit = 0), each the mean of a fast
// and a slow adapting counter (they track both sudden and steady statistics).
// The encoder/decoder pair is exact: same bits and models in, same bits out.
#pragma once

#include <cstddef>
#include <cmath>
#include <cstdint>
#include <vector>

namespace ultron::codec {

class AdaptiveBit {
 public:
  uint32_t p0() const { return (static_cast<uint32_t>(fast_) + slow_) >> 1; }
  // Ideal code length of `bit` in bits (encoder estimates only: the coder
  // itself never takes logarithms).
  double cost(int bit) const {
    const uint32_t p = bit ? 65536 - p0() : p0();
    return 16.0 - std::log2(double(p > 0 ? p : 1));
  }
  void update(int bit) {
    if (bit) {
      fast_ = static_cast<uint16_t>(fast_ - (fast_ >> 4));
      slow_ = static_cast<uint16_t>(slow_ - (slow_ >> 7));
    } else {
      fast_ = static_cast<uint16_t>(fast_ + ((65536 - fast_) >> 4));
      slow_ = static_cast<uint16_t>(slow_ + ((65536 - slow_) >> 7));
    }
  }

 private:
  uint16_t fast_ = 32768;
  uint16_t slow_ = 32768;
};

class RangeEncoder {
 public:
  explicit RangeEncoder(std::vector<uint8_t>& out) : out_(out) {}
  void encode(AdaptiveBit& model, int bit) {
    const uint32_t bound = (range_ >> 16) * model.p0();
    if (bit) {
      low_ += bound;
      range_ -= bound;
    } else {
      range_ = bound;
    }
    model.update(bit);
    while (range_ < (1u << 24)) {
      range_ <<= 8;
      shift_low();
    }
  }
  // Equiprobable bits (the low bits of large escapes).
  void encode_bits(uint32_t value, int count) {
    for (int i = count - 1; i >= 0; --i) {
      range_ >>= 1;
      if ((value >> i) & 1) low_ += range_;
      while (range_ < (1u << 24)) {
        range_ <<= 8;
        shift_low();
      }
    }
  }
  // Writes the last bytes; the encoder must not be used afterwards.
  void finish() {
    for (int i = 0; i < 5; ++i) shift_low();
  }

 private:
  // Carry propagation: a byte is held back (with any 0xFF run after it) until
  // it is known that no carry will reach it.
  void shift_low() {
    if (static_cast<uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
      const uint8_t carry = static_cast<uint8_t>(low_ >> 32);
      if (have_cache_) out_.push_back(static_cast<uint8_t>(cache_ + carry));
      for (; pending_ff_ > 0; --pending_ff_) out_.push_back(static_cast<uint8_t>(0xFF + carry));
      cache_ = static_cast<uint8_t>(low_ >> 24);
      have_cache_ = true;
    } else {
      ++pending_ff_;
    }
    low_ = (low_ & 0x00FFFFFFu) << 8;
  }

  std::vector<uint8_t>& out_;
  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  bool have_cache_ = false;
  uint64_t pending_ff_ = 0;
};

class RangeDecoder {
 public:
  RangeDecoder(const uint8_t* data, size_t size) : data_(data), size_(size) {
    for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
  }
  int decode(AdaptiveBit& model) {
    const uint32_t bound = (range_ >> 16) * model.p0();
    int bit;
    if (code_ < bound) {
      range_ = bound;
      bit = 0;
    } else {
      code_ -= bound;
      range_ -= bound;
      bit = 1;
    }
    model.update(bit);
    while (range_ < (1u << 24)) {
      range_ <<= 8;
      code_ = (code_ << 8) | next_byte();
    }
    return bit;
  }
  uint32_t decode_bits(int count) {
    uint32_t value = 0;
    for (int i = 0; i < count; ++i) {
      range_ >>= 1;
      int bit = code_ >= range_;
      if (bit) code_ -= range_;
      value = (value << 1) | static_cast<uint32_t>(bit);
      while (range_ < (1u << 24)) {
        range_ <<= 8;
        code_ = (code_ << 8) | next_byte();
      }
    }
    return value;
  }
  // True when the decoder needed bytes the stream does not have: the input
  // was truncated (or is not this stream).
  bool overran() const { return overrun_ > 0; }
  // Bytes of the stream not consumed (the encoder's flush leaves none).
  size_t unread() const { return size_ - pos_; }

 private:
  uint8_t next_byte() {
    if (pos_ < size_) return data_[pos_++];
    ++overrun_;
    return 0;
  }

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  size_t overrun_ = 0;
  uint32_t code_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
};

}  // namespace ultron::codec
