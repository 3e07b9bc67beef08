// The byte form of a section (the zstd profile, header flag bit 5; FORMAT.md, "Entropy
// profiles"): the very symbols the range coder codes, written byte-aligned so that a general
// compressor (zstd) does the entropy coding and the decoder reads them with a few byte loads.
// The models are ignored on both sides.
//
//   uint      LEB128 (1..5 bytes, the shortest encoding; 2^32-1 is out of range, as for the
//             range coder's UintModel)
//   sint      zigzag (2x for x >= 0, -2x-1 below), then as a uint (so INT32_MIN is out of
//             range, as for SintModel)
//   bit       packed: the first bit of a run of bits takes the next byte of the section (the
//             bit byte), and the bits fill it from its lowest bit up; the ninth bit takes a
//             new one. Values between bits do not disturb the bit byte.
//   direct    n equiprobable bits as ceil(n / 8) bytes, little-endian
//
// The encoder side records through ConnEncCoder (conn.h) into a buffer the caller grows; the
// decoder side reads a bounded range, returns zeros past its end (counted in `overrun`), and
// a section is valid only if it is consumed exactly.
#pragma once
#include "rc.h"

namespace strata {

struct ByteEncoder {
  uint8_t* buf;
  size_t cap, pos;
  size_t bit_at;  // the bit byte being filled
  int bit_n;      // its bits used; 8: none pending
  bool failed;    // the buffer could not grow
  // Grows the buffer to at least `need` bytes (keeping its contents); returns the buffer and
  // sets *cap, or nullptr.
  uint8_t* (*grow)(void* ctx, size_t need, size_t* cap);
  void* ctx;

  void init(uint8_t* (*g)(void*, size_t, size_t*), void* c) {
    buf = nullptr; cap = pos = bit_at = 0; bit_n = 8; failed = false; grow = g; ctx = c;
  }
  uint8_t* room(size_t n) {
    if (pos + n > cap) {
      uint8_t* nb = failed ? nullptr : grow(ctx, pos + n, &cap);
      if (!nb) { failed = true; return nullptr; }
      buf = nb;
    }
    return buf + pos;
  }
  void u(uint32_t v) {
    uint8_t* o = room(5);
    if (!o) return;
    size_t n = 0;
    while (v >= 0x80) { o[n++] = (uint8_t)(v | 0x80); v >>= 7; }
    o[n++] = (uint8_t)v;
    pos += n;
  }
  void s(int32_t v) { u(((uint32_t)v << 1) ^ (uint32_t)(v >> 31)); }
  void b(int bit) {
    if (bit_n == 8) {
      uint8_t* o = room(1);
      if (!o) return;
      *o = 0;
      bit_at = pos++;
      bit_n = 0;
    }
    if (bit) buf[bit_at] = (uint8_t)(buf[bit_at] | (1u << bit_n));
    ++bit_n;
  }
  void direct(uint32_t v, int nbits) {
    const int nb = (nbits + 7) / 8;
    uint8_t* o = room((size_t)nb);
    if (!o) return;
    for (int i = 0; i < nb; ++i) o[i] = (uint8_t)(v >> (8 * i));
    pos += (size_t)nb;
  }
};

// The decoder's coder for byte-form sections: the same interface as ConnDecCoder (conn.h).
struct ByteDecCoder {
  static constexpr bool kEnc = false;
  const uint8_t* in;
  size_t size, pos;
  uint32_t overrun;  // bytes requested past the end (read as zero)
  uint32_t bits;     // the bit byte
  int bit_n;         // its bits read; 8: none

  void init(const uint8_t* data, size_t n) { in = data; size = n; pos = 0; overrun = 0; bits = 0; bit_n = 8; }
  uint8_t next() {
    if (STRATA_LIKELY(pos < size)) return in[pos++];
    ++overrun;
    return 0;
  }
  bool get_u(uint32_t* out) {
    if (STRATA_LIKELY(pos < size) && in[pos] < 0x80) {
      *out = in[pos++];
      return true;
    }
    uint32_t v = 0;
    for (int i = 0; i < 5; ++i) {
      const uint32_t b = next();
      if (i == 4 && b > 0x0F) break;  // beyond 32 bits
      v |= (b & 0x7F) << (7 * i);
      if (!(b & 0x80)) {
        if (b == 0 && i > 0) break;  // not the shortest encoding
        if (v == 0xFFFFFFFFu) break;  // out of the range coder's domain
        *out = v;
        return true;
      }
    }
    *out = 0;
    return false;
  }
  template <class M>
  bool u(M&, uint32_t& v) { return get_u(&v); }
  template <class M>
  bool s(M&, int32_t& v) {
    uint32_t z;
    if (!get_u(&z)) { v = 0; return false; }
    v = (int32_t)((z >> 1) ^ (0u - (z & 1)));
    return true;
  }
  void b(Prob&, int& bit) {
    if (bit_n == 8) {
      bits = next();
      bit_n = 0;
    }
    bit = (int)((bits >> bit_n) & 1);
    ++bit_n;
  }
  uint32_t direct(int nbits) {
    uint32_t v = 0;
    const int nb = (nbits + 7) / 8;
    for (int i = 0; i < nb; ++i) v |= (uint32_t)next() << (8 * i);
    return nbits >= 32 ? v : v & ((1u << nbits) - 1);
  }
  bool exhausted() const { return overrun != 0; }
  // The section is malformed: it was read past its end, or not to its end.
  bool failed() const { return overrun != 0 || pos != size; }
};

}  // namespace strata
