// Shared by the fuzz targets: a reader of fuzzer bytes that never fails
// (exhausted input reads as zeros), a deterministic generator for the sizes a
// target derives from its input, and checks that abort with a message (a
// failed check is a finding, like a crash).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "ultron/mesh.h"
#include "ultron/status.h"

namespace ultron::fuzz {

[[noreturn]] inline void fail(const char* what, const char* file, int line, const std::string& detail = {}) {
  std::fprintf(stderr, "fuzz check failed at %s:%d: %s%s%s\n", file, line, what, detail.empty() ? "" : ": ",
               detail.c_str());
  std::abort();
}

#define FUZZ_CHECK(cond, ...) \
  do {                        \
    if (!(cond)) ::ultron::fuzz::fail(#cond, __FILE__, __LINE__, ##__VA_ARGS__); \
  } while (0)

// Every error is a value with a one-line message a user can act on.
inline void check_error(const Status& s) {
  FUZZ_CHECK(!s.ok());
  FUZZ_CHECK(!s.message().empty(), "an error without a message");
  FUZZ_CHECK(s.message().find('\n') == std::string::npos, s.message());
}

// Reads the fuzzer's bytes front to back; past the end every value is 0.
class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : p_(data), n_(size) {}
  uint8_t u8() { return n_ ? (--n_, *p_++) : 0; }
  uint16_t u16() { return static_cast<uint16_t>(u8() | u8() << 8); }
  uint32_t u32() { return u16() | static_cast<uint32_t>(u16()) << 16; }
  // A value in [lo, hi].
  uint32_t range(uint32_t lo, uint32_t hi) { return lo + (hi > lo ? u32() % (hi - lo + 1) : 0); }
  bool flag() { return u8() & 1; }
  size_t left() const { return n_; }
  const uint8_t* data() const { return p_; }
  void skip(size_t k) { k = k < n_ ? k : n_, p_ += k, n_ -= k; }

 private:
  const uint8_t* p_;
  size_t n_;
};

// splitmix64: piece sizes and other choices that must not consume input.
class Rng {
 public:
  explicit Rng(uint64_t seed) : s_(seed) {}
  uint64_t next() {
    uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  size_t below(size_t n) { return n ? static_cast<size_t>(next() % n) : 0; }

 private:
  uint64_t s_;
};

inline uint64_t hash_bytes(const void* data, size_t size) {
  uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a
  const auto* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < size; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

inline bool same_mesh(const Mesh& a, const Mesh& b) {
  return same_bits(a.positions, b.positions) && a.triangles == b.triangles && same_bits(a.normals, b.normals) &&
         same_bits(a.uvs, b.uvs) && a.colors == b.colors && a.color_channels == b.color_channels;
}

// What every reader promises about a mesh it returns: sizes agree, indices
// are in range, coordinates are finite, it is not empty.
inline void check_mesh_shape(const Mesh& m) {
  const size_t n = m.vertex_count();
  FUZZ_CHECK(m.positions.size() == 3 * n && n > 0);
  FUZZ_CHECK(!m.triangles.empty() && m.triangles.size() % 3 == 0);
  FUZZ_CHECK(m.normals.empty() || m.normals.size() == 3 * n);
  FUZZ_CHECK(m.uvs.empty() || m.uvs.size() == 2 * n);
  FUZZ_CHECK(m.color_channels == 0 || m.color_channels == 3 || m.color_channels == 4);
  FUZZ_CHECK(m.colors.size() == size_t(m.color_channels) * n);
  for (uint32_t t : m.triangles) FUZZ_CHECK(t < n, "triangle index out of range");
}

inline void check_mesh_read(const Mesh& m) {
  check_mesh_shape(m);
  for (float x : m.positions) FUZZ_CHECK(std::isfinite(x), "a reader returned a non-finite coordinate");
}

}  // namespace ultron::fuzz
