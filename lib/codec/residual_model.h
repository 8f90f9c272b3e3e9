// Binarization and context models of one integer residual stream: a zero
// flag, a sign and a unary magnitude, each bit with its own adaptive
// probability chosen by the local activity (how large nearby residuals were)
// and by where the prediction fell between two grid values; magnitudes past
// the unary range escape to an Exp-Golomb code.
#pragma once

#include <cstdint>
#include <cstdlib>

#include "range_coder.h"
#include "ultron/status.h"

namespace ultron::codec {

constexpr int kActivityContexts = 16;
constexpr int kFractionContexts = 8;
constexpr int kUnaryMagnitudes = 18;
constexpr int kEscapeBits = 32;

// Activity in quarter units -> context: 0 for none, then two per octave.
inline int activity_context(uint32_t activity4) {
  if (activity4 == 0) return 0;
  if (activity4 >= (1u << 20)) return kActivityContexts - 1;
  int log2x2 = 0;  // floor(2 * log2(1 + a))
  const uint64_t v = 1 + static_cast<uint64_t>(activity4);
  int msb = 63 - __builtin_clzll(v);
  // Half-octave step: v >= 2^msb * sqrt(2), compared as v^2 >= 2^(2 msb + 1).
  log2x2 = 2 * msb + (v * v >= (1ull << (2 * msb + 1)) ? 1 : 0);
  const int c = 1 + log2x2;
  return c < kActivityContexts ? c : kActivityContexts - 1;
}

class ResidualModel {
 public:
  void encode(RangeEncoder& rc, int32_t r, int activity, int fraction) {
    rc.encode(zero_[activity][fraction], r != 0);
    if (r == 0) return;
    rc.encode(sign_[activity][fraction], r < 0);
    uint32_t m = static_cast<uint32_t>(r < 0 ? -static_cast<int64_t>(r) : r) - 1;
    for (int i = 0; i < kUnaryMagnitudes; ++i) {
      const int more = m > static_cast<uint32_t>(i);
      rc.encode(magnitude_[activity][i], more);
      if (!more) return;
    }
    // Exp-Golomb of v = m - kUnaryMagnitudes: e ones, a zero, e low bits of v + 1.
    const uint64_t v1 = static_cast<uint64_t>(m - kUnaryMagnitudes) + 1;
    const int e = 63 - __builtin_clzll(v1);
    for (int i = 0; i < e; ++i) rc.encode(escape_[i], 1);
    rc.encode(escape_[e], 0);
    if (e > 0) rc.encode_bits(static_cast<uint32_t>(v1 & ((1ull << e) - 1)), e);
  }

  // What encode(r) would cost now, in bits (ideal code lengths of its
  // decisions; an escape counts as 20): the encoder's rate-distortion
  // choice between grid values (surface_rounding.h).
  double cost(int32_t r, int activity, int fraction) const {
    double bits = zero_[activity][fraction].cost(r != 0);
    if (r == 0) return bits;
    bits += sign_[activity][fraction].cost(r < 0);
    const uint32_t m = static_cast<uint32_t>(r < 0 ? -static_cast<int64_t>(r) : r) - 1;
    for (int i = 0; i < kUnaryMagnitudes; ++i) {
      const int more = m > static_cast<uint32_t>(i);
      bits += magnitude_[activity][i].cost(more);
      if (!more) return bits;
    }
    return bits + 20;
  }

  // Returns false on a magnitude no encoder writes (garbage input).
  bool decode(RangeDecoder& rc, int activity, int fraction, int32_t* r) {
    if (!rc.decode(zero_[activity][fraction])) {
      *r = 0;
      return true;
    }
    const int negative = rc.decode(sign_[activity][fraction]);
    uint32_t m = 0;
    for (; m < kUnaryMagnitudes; ++m) {
      if (!rc.decode(magnitude_[activity][m])) break;
    }
    if (m == kUnaryMagnitudes) {
      int e = 0;
      while (rc.decode(escape_[e])) {
        if (++e >= 31) return false;
      }
      const uint64_t v1 = (1ull << e) | (e > 0 ? rc.decode_bits(e) : 0);
      const uint64_t mag = v1 - 1 + kUnaryMagnitudes;
      if (mag >= (1u << 30)) return false;
      m = static_cast<uint32_t>(mag);
    }
    const int32_t value = static_cast<int32_t>(m) + 1;
    *r = negative ? -value : value;
    return true;
  }

 private:
  AdaptiveBit zero_[kActivityContexts][kFractionContexts];
  AdaptiveBit sign_[kActivityContexts][kFractionContexts];
  AdaptiveBit magnitude_[kActivityContexts][kUnaryMagnitudes];
  AdaptiveBit escape_[kEscapeBits];
};

}  // namespace ultron::codec
