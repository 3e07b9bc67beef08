// Adaptive binary range coder (LZMA-style carry handling) and the binarizations built on it.
// Written once for both sides: the encoder writes into a caller buffer (a full buffer sets
// `overflow`, the caller retries with more room), the decoder reads a bounded byte range and
// returns zeros past its end (counted in `overrun`), so no input can make it read outside.
#pragma once
#include "deps.h"

// The decoder's per-bit paths are forced inline: a call would keep the coder's state in
// memory (its callers copy it into locals so that it stays in registers). Not in builds for
// size (-Os: the microcontroller images), where the compiler's choice is kept.
#if defined(__OPTIMIZE_SIZE__)
#define STRATA_RC_INLINE inline
#else
#define STRATA_RC_INLINE inline __attribute__((always_inline))
#endif
// A routine with several callers that builds for size keep out of line: -Os otherwise inlines
// it where a change elsewhere happens to tip the compiler's estimate (a second copy costs more
// than the call).
#if defined(__OPTIMIZE_SIZE__)
#define STRATA_SIZE_NOINLINE __attribute__((noinline))
#else
#define STRATA_SIZE_NOINLINE
#endif

// Measurement builds (CMake option STRATA_COUNT_DECISIONS, off by default): the range decoder
// counts in strata_decision_counts (status.cpp), which `strata bench` prints: [0] its adaptive
// decisions, [1] its equiprobable bits, [2] the unsigned values get_uint decodes (get_sint's
// magnitudes included), [3] and [4] the decisions of their length prefixes and of their two
// adaptive mantissa bits, [5] get_sint's sign decisions. Never in a product build: a store per
// bit into a global that concurrent decoders would race on.
#ifdef STRATA_COUNT_DECISIONS
extern "C" unsigned long long strata_decision_counts[6];
#define STRATA_COUNT_DECISION(i, n) (strata_decision_counts[i] += (unsigned long long)(n))
#else
#define STRATA_COUNT_DECISION(i, n) ((void)0)
#endif

namespace strata {

constexpr int kProbBits = 15;
constexpr uint32_t kProbOne = 1u << kProbBits;

// Two-rate adaptive probability of a 0 bit: the mean of a fast (shift 4) and a slow (shift 6)
// estimator.
struct Prob {
  uint16_t fast, slow;
};
static inline void prob_init(Prob* p, size_t n) {
  for (size_t i = 0; i < n; ++i) p[i].fast = p[i].slow = (uint16_t)(kProbOne / 2);
}
// Sets every probability of a model set (a struct made of Prob only: arrays and nested model
// structs included) to one half, in one flat loop.
template <class T>
static inline void prob_fill(T& models) {
  static_assert(sizeof(T) % sizeof(Prob) == 0, "a model set holds Prob only");
  const Prob half = {(uint16_t)(kProbOne / 2), (uint16_t)(kProbOne / 2)};
  unsigned char* p = reinterpret_cast<unsigned char*>(&models);
  STRATA_MEMCPY(p, &half, sizeof(Prob));
  for (size_t done = sizeof(Prob); done < sizeof(T);) {  // doubling copies of what is set
    const size_t n = done < sizeof(T) - done ? done : sizeof(T) - done;
    STRATA_MEMCPY(p + done, p, n);
    done += n;
  }
}
static inline uint32_t prob_p0(const Prob& p) { return ((uint32_t)p.fast + p.slow) >> 1; }
static inline void prob_update(Prob& p, int bit) {
  if (bit) {
    p.fast = (uint16_t)(p.fast - (p.fast >> 4));
    p.slow = (uint16_t)(p.slow - (p.slow >> 6));
  } else {
    p.fast = (uint16_t)(p.fast + ((kProbOne - p.fast) >> 4));
    p.slow = (uint16_t)(p.slow + ((kProbOne - p.slow) >> 6));
  }
}

struct RangeEncoder {
  uint8_t* out;
  size_t cap, pos;
  uint64_t low;
  uint32_t range;
  uint8_t cache;
  uint64_t cache_size;
  bool overflow;
  double* cost_acc = nullptr;  // encoder statistics only: ideal cost in bits

  void init(uint8_t* buf, size_t capacity) {
    out = buf; cap = capacity; pos = 0; low = 0; range = 0xFFFFFFFFu; cache = 0; cache_size = 1;
    overflow = false;
  }
  void put(uint8_t b) {
    if (pos < cap) out[pos] = b; else overflow = true;
    ++pos;
  }
  void shift_low() {
    if ((uint32_t)low < 0xFF000000u || (low >> 32) != 0) {
      uint8_t carry = (uint8_t)(low >> 32);
      uint8_t temp = cache;
      do {
        put((uint8_t)(temp + carry));
        temp = 0xFF;
      } while (--cache_size != 0);
      cache = (uint8_t)(low >> 24);
    }
    ++cache_size;
    low = (low & 0x00FFFFFFu) << 8;
  }
  void bit(Prob& p, int b) {
    if (cost_acc) {
      double p0 = prob_p0(p) / (double)kProbOne;
      *cost_acc -= __builtin_log2(b ? 1.0 - p0 : p0);
    }
    uint32_t bound = (range >> kProbBits) * prob_p0(p);
    if (!b) range = bound;
    else { low += bound; range -= bound; }
    prob_update(p, b);
    while (range < (1u << 24)) { range <<= 8; shift_low(); }
  }
  void direct(uint32_t value, int nbits) {  // equiprobable bits, most significant first
    if (cost_acc) *cost_acc += nbits;
    while (nbits-- > 0) {
      range >>= 1;
      if ((value >> nbits) & 1) low += range;
      while (range < (1u << 24)) { range <<= 8; shift_low(); }
    }
  }
  // Returns the number of bytes written (pos); check `overflow`. The final value is the one
  // in [low, low + range) with the most trailing zero bytes; those (up to 4) are not written,
  // nor is the first byte, which is always 0: the decoder reads zeros in their place.
  size_t finish() {
    const uint64_t top = low + range;
    for (int k = 32; k >= 24; k -= 8) {
      const uint64_t mask = (1ull << k) - 1, x = (low + mask) & ~mask;
      if (x < top) { low = x; break; }
    }
    for (int i = 0; i < 5; ++i) shift_low();
    if (!overflow && pos > 0) {
      STRATA_MEMMOVE(out, out + 1, pos - 1);
      --pos;
      for (int i = 0; i < 4 && pos > 0 && out[pos - 1] == 0; ++i) --pos;
    }
    return pos;
  }
};

struct RangeDecoder {
  const uint8_t* in;
  size_t size, pos;
  uint32_t range, code;
  uint32_t overrun;  // bytes requested past the end (read as zero)

  STRATA_RC_INLINE uint8_t next() {
    if (STRATA_LIKELY(pos < size)) return in[pos++];
    ++overrun;
    return 0;
  }
  void init(const uint8_t* data, size_t n) {
    in = data; size = n; pos = 0; range = 0xFFFFFFFFu; code = 0; overrun = 0;
    for (int i = 0; i < 4; ++i) code = (code << 8) | next();  // the encoder's first byte, 0, is not stored
  }
  // Branch-free in the decoded bit (it is data the caller usually only stores): the same
  // arithmetic as the encoder's, selected rather than branched.
  STRATA_RC_INLINE int bit(Prob& p) {
    STRATA_COUNT_DECISION(0, 1);
    const uint32_t bound = (range >> kProbBits) * prob_p0(p);
    const uint32_t b = code >= bound ? 1u : 0u;
    const uint32_t mask = 0u - b;
    code -= bound & mask;
    range = b ? range - bound : bound;
    const uint32_t f = p.fast, sl = p.slow;
    const uint32_t f1 = f - (f >> 4), f0 = f + ((kProbOne - f) >> 4);
    const uint32_t s1 = sl - (sl >> 6), s0 = sl + ((kProbOne - sl) >> 6);
    p.fast = (uint16_t)(b ? f1 : f0);
    p.slow = (uint16_t)(b ? s1 : s0);
    while (range < (1u << 24)) { range <<= 8; code = (code << 8) | next(); }
    return (int)b;
  }
  STRATA_RC_INLINE uint32_t direct(int nbits) {
    STRATA_COUNT_DECISION(1, nbits > 0 ? nbits : 0);
    uint32_t v = 0;
    while (nbits-- > 0) {
      range >>= 1;
      uint32_t b = code >= range ? 1u : 0u;
      code -= range & (0u - b);
      v = (v << 1) | b;
      while (range < (1u << 24)) { range <<= 8; code = (code << 8) | next(); }
    }
    return v;
  }
  // True when the decoder read well past the end of its data: the section was malformed.
  bool overran() const { return overrun > 4; }
};

// Adaptive Exp-Golomb binarization of unsigned integers: the bit length of v+1 in unary with
// one adaptive context per position, then the mantissa: the two highest bits adaptive (per
// length), the rest equiprobable. Values up to 2^32-2.
constexpr int kUintMaxLen = 32;
struct UintModel {
  static constexpr int kLen = kUintMaxLen;  // the unary prefix is refused at this length
  Prob len[kUintMaxLen + 1];
  Prob hi[kUintMaxLen + 1][3];
  void init() { prob_fill(*this); }
};
// The same binarization for values known to lie below 2^L - 1 (a longer prefix is refused
// where it would reach length L): only the contexts such values use. The coded bits are
// those of a UintModel (whose contexts of lengths L and more such values never touch), so a
// stream does not tell the two apart; a value that needs the longer prefix is malformed at
// every use of this model anyway.
template <int L>
struct UintModelN {
  static constexpr int kLen = L;
  Prob len[L];
  Prob hi[L][3];  // hi[0] unused, as in UintModel
  void init() { prob_fill(*this); }
};

template <class M>
static inline void put_uint(RangeEncoder& rc, M& m, uint32_t v) {
  uint64_t x = (uint64_t)v + 1;
  int n = 63 - __builtin_clzll(x);  // x in [2^n, 2^(n+1))
  // A bounded model's callers code only values it holds (coordinate residuals: |r| < 2^16);
  // one that does not fit is not written rather than written past the model.
  if (M::kLen < kUintMaxLen && n >= M::kLen) return;
  for (int i = 0; i < n; ++i) rc.bit(m.len[i], 1);
  if (n < M::kLen) rc.bit(m.len[n], 0);
  if (n == 0) return;
  int b1 = (int)((x >> (n - 1)) & 1);
  rc.bit(m.hi[n][0], b1);
  if (n == 1) return;
  int b2 = (int)((x >> (n - 2)) & 1);
  rc.bit(m.hi[n][1 + b1], b2);
  if (n > 2) rc.direct((uint32_t)(x & ((1ull << (n - 2)) - 1)), n - 2);
}

// Returns false on a malformed prefix (M::kLen long: for UintModel, longer than 32).
template <class M>
static inline bool get_uint(RangeDecoder& rc_ref, M& m, uint32_t* out) {
  RangeDecoder rc = rc_ref;  // a local copy: its state stays in registers
  int n = 0;
  while (n < M::kLen && rc.bit(m.len[n])) ++n;
  STRATA_COUNT_DECISION(2, 1);
  STRATA_COUNT_DECISION(3, n + (n < M::kLen));
  if (n == M::kLen) {  // UintModel: 2^32 <= x, v >= 2^32-1: out of range
    rc_ref = rc;
    *out = 0;
    return false;
  }
  STRATA_COUNT_DECISION(4, (n >= 1) + (n >= 2));
  uint64_t x = 1;
  if (n >= 1) {
    int b1 = rc.bit(m.hi[n][0]);
    x = (x << 1) | (uint64_t)b1;
    if (n >= 2) {
      int b2 = rc.bit(m.hi[n][1 + b1]);
      x = (x << 1) | (uint64_t)b2;
      if (n > 2) x = (x << (n - 2)) | rc.direct(n - 2);
    }
  }
  rc_ref = rc;
  *out = (uint32_t)(x - 1);
  return true;
}

// A model's probabilities after coding v, without a coder: the updates put_uint makes (the
// equiprobable bits have no state). For models that start primed (levels.h).
template <class M>
static inline void train_uint(M& m, uint32_t v) {
  const uint64_t x = (uint64_t)v + 1;
  const int n = 63 - __builtin_clzll(x);
  if (M::kLen < kUintMaxLen && n >= M::kLen) return;
  for (int i = 0; i < n; ++i) prob_update(m.len[i], 1);
  if (n < M::kLen) prob_update(m.len[n], 0);
  if (n == 0) return;
  const int b1 = (int)((x >> (n - 1)) & 1);
  prob_update(m.hi[n][0], b1);
  if (n > 1) prob_update(m.hi[n][1 + b1], (int)((x >> (n - 2)) & 1));
}

// Signed integers: magnitude with a UintModel, then an adaptive sign bit.
template <class U>
struct SintModelT {
  U mag;
  Prob sign;
  void init() { prob_fill(*this); }
};
using SintModel = SintModelT<UintModel>;
// Residuals of quantized coordinates (at most kMaxPositionBits = 16 bits): magnitudes up to
// 2^16 - 1, so lengths up to 16; a 17-long prefix is refused (the residual would be out of
// range). A quarter of a SintModel's contexts, half its bytes.
using ResidualModel = SintModelT<UintModelN<17>>;

template <class M>
static inline void put_sint(RangeEncoder& rc, M& m, int32_t v) {
  uint32_t a = v < 0 ? (uint32_t)(-(int64_t)v) : (uint32_t)v;
  put_uint(rc, m.mag, a);
  if (a) rc.bit(m.sign, v < 0);
}
template <class M>
static inline void train_sint(M& m, int32_t v) {
  const uint32_t a = v < 0 ? (uint32_t)(-(int64_t)v) : (uint32_t)v;
  train_uint(m.mag, a);
  if (a) prob_update(m.sign, v < 0);
}
template <class M>
static inline bool get_sint(RangeDecoder& rc, M& m, int32_t* out) {
  uint32_t a;
  if (!get_uint(rc, m.mag, &a) || a > 0x7FFFFFFFu) { *out = 0; return false; }
  if (a == 0) { *out = 0; return true; }
  STRATA_COUNT_DECISION(5, 1);
  const uint32_t neg = (uint32_t)rc.bit(m.sign);
  *out = (int32_t)((a ^ (0u - neg)) + neg);  // -a when neg, branch free
  return true;
}

// Models that start primed (format 2.7 on) are trained with the quantiles of an exponential
// law: +e_0, -e_1, +e_2, ..., -e_63 with e_i = (m * kPrimeQuantiles[i] + 128) >> 8: the 64
// quantiles of an exponential law of mean m / 16 grid steps (m: sixteenths of a step).
constexpr uint8_t kPrimeQuantiles[64] = {0,  0,  1,  1,  1,  1,  2,  2,  2,  3,  3,  3,  3,  4,  4,  4,
                                         5,  5,  5,  6,  6,  7,  7,  7,  8,  8,  9,  9,  9,  10, 10, 11,
                                         11, 12, 12, 13, 14, 14, 15, 15, 16, 17, 17, 18, 19, 20, 21, 22,
                                         23, 24, 25, 26, 27, 29, 31, 32, 34, 37, 39, 42, 46, 52, 60, 78};
template <class M>
static inline void prime_exponential(M& model, uint32_t m) {
  for (int i = 0; i < 64; ++i) {
    const int32_t e = (int32_t)((m * kPrimeQuantiles[i] + 128) >> 8);
    train_sint(model, (i & 1) ? -e : e);
  }
}

}  // namespace strata
