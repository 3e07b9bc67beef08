#include "checksum.h"

namespace strata {
namespace {
// Slicing-by-8 (8 KiB of tables) for speed; a build for size (-Os: __OPTIMIZE_SIZE__, e.g. the
// Cortex-M images) or with STRATA_CRC_SMALL keeps the one 1 KiB table and goes byte by byte.
#if defined(__OPTIMIZE_SIZE__) || defined(STRATA_CRC_SMALL)
constexpr int kSlices = 1;
#else
constexpr int kSlices = 8;
#endif
// Table generated at compile time (no static constructor, no function-local static).
struct Crc32cTable {
  uint32_t t[kSlices][256];
};
constexpr Crc32cTable make_table() {
  Crc32cTable tab{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
    tab.t[0][i] = c;
  }
  for (uint32_t i = 0; i < 256; ++i)
    for (int s = 1; s < kSlices; ++s) tab.t[s][i] = (tab.t[s - 1][i] >> 8) ^ tab.t[0][tab.t[s - 1][i] & 0xFF];
  return tab;
}
constexpr Crc32cTable kTable = make_table();
}  // namespace

uint32_t crc32c(const void* data, size_t size, uint32_t crc) {
  const uint8_t* p = (const uint8_t*)data;
  crc = ~crc;
#if !(defined(__OPTIMIZE_SIZE__) || defined(STRATA_CRC_SMALL))
  while (size >= 8) {
    uint32_t lo = load_le32(p) ^ crc, hi = load_le32(p + 4);
    crc = kTable.t[7][lo & 0xFF] ^ kTable.t[6][(lo >> 8) & 0xFF] ^ kTable.t[5][(lo >> 16) & 0xFF] ^
          kTable.t[4][lo >> 24] ^ kTable.t[3][hi & 0xFF] ^ kTable.t[2][(hi >> 8) & 0xFF] ^
          kTable.t[1][(hi >> 16) & 0xFF] ^ kTable.t[0][hi >> 24];
    p += 8;
    size -= 8;
  }
#endif
  while (size--) crc = (crc >> 8) ^ kTable.t[0][(crc ^ *p++) & 0xFF];
  return ~crc;
}
}  // namespace strata
