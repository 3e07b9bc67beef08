// The only place where common/ and decoder/ touch the C library: memcpy, memmove, memset.
#pragma once
#include <stddef.h>
#include <stdint.h>

#define STRATA_MEMCPY(d, s, n) __builtin_memcpy((d), (s), (n))
#define STRATA_MEMMOVE(d, s, n) __builtin_memmove((d), (s), (n))
#define STRATA_MEMSET(d, v, n) __builtin_memset((d), (v), (n))

#define STRATA_LIKELY(x) __builtin_expect(!!(x), 1)
#define STRATA_UNLIKELY(x) __builtin_expect(!!(x), 0)

namespace strata {

static inline uint32_t load_le32(const uint8_t* p) {
  return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}
static inline uint16_t load_le16(const uint8_t* p) { return (uint16_t)(p[0] | (p[1] << 8)); }
static inline uint64_t load_le64(const uint8_t* p) {
  return (uint64_t)load_le32(p) | ((uint64_t)load_le32(p + 4) << 32);
}
static inline void store_le32(uint8_t* p, uint32_t v) {
  p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); p[2] = (uint8_t)(v >> 16); p[3] = (uint8_t)(v >> 24);
}
static inline void store_le16(uint8_t* p, uint16_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }
static inline void store_le64(uint8_t* p, uint64_t v) {
  store_le32(p, (uint32_t)v); store_le32(p + 4, (uint32_t)(v >> 32));
}
static inline float load_lef32(const uint8_t* p) {
  uint32_t u = load_le32(p); float f; STRATA_MEMCPY(&f, &u, 4); return f;
}
static inline void store_lef32(uint8_t* p, float f) {
  uint32_t u; STRATA_MEMCPY(&u, &f, 4); store_le32(p, u);
}

}  // namespace strata
