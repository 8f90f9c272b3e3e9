// Bytes in arrival order, in blocks of up to 64 KiB so that a producer
// writing one byte at a time costs about as much memory as one writing
// megabytes: memory follows size(), not the number of writes. Not locked:
// TcpByteSource guards it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <deque>
#include <vector>

namespace ultron::net {

class ByteFifo {
 public:
  static constexpr size_t kBlock = 1 << 16;

  void append(const uint8_t* data, size_t n) {
    while (n > 0) {
      if (blocks_.empty() || blocks_.back().size() >= kBlock) {
        blocks_.emplace_back();
        blocks_.back().reserve(kBlock);
      }
      std::vector<uint8_t>& back = blocks_.back();
      const size_t take = std::min(n, kBlock - back.size());
      back.insert(back.end(), data, data + take);
      data += take;
      n -= take;
      size_ += take;
    }
  }

  // Moves up to `capacity` bytes out; returns how many.
  size_t take(uint8_t* dst, size_t capacity) {
    size_t done = 0;
    while (done < capacity && !blocks_.empty()) {
      std::vector<uint8_t>& front = blocks_.front();
      const size_t n = std::min(capacity - done, front.size() - front_pos_);
      std::memcpy(dst + done, front.data() + front_pos_, n);
      done += n;
      front_pos_ += n;
      if (front_pos_ == front.size()) {
        blocks_.pop_front();
        front_pos_ = 0;
      }
    }
    size_ -= done;
    return done;
  }

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }

 private:
  std::deque<std::vector<uint8_t>> blocks_;
  size_t front_pos_ = 0;
  size_t size_ = 0;
};

}  // namespace ultron::net
