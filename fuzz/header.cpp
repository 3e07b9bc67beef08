// fuzz_header: strata_peek_header and strata_workspace_size on arbitrary bytes.
//
// 1. The raw input through strata_peek_header. Checks: the status is one the API documents;
//    NEED_INPUT only below 7 bytes (*need = 7) or below the header's length, its byte 6
//    (*need = that length, at most STRATA_HEADER_BYTES); bytes past the header change nothing;
//    every prefix of an accepted header gives NEED_INPUT; an accepted header obeys the field
//    rules and its workspace query succeeds.
// 2. The first STRATA_HEADER_BYTES bytes (zero-padded) with the magic, major version 2, a
//    length in range and a correct CRC-32C written in, so mutations reach the field checks. A
//    reference copy of the header rules (reference_accepts, below: keep it in step with
//    common/src/format.cpp and FORMAT.md) must agree with strata_peek_header on accept / refuse.
// 3. A hand-built strata_header (the count fields and level_count from the input's last 23
//    bytes, biased towards the format limits and 32-bit edge values; every other field 0):
//    strata_workspace_size refuses counts beyond the format limits with STRATA_E_LIMIT,
//    sizes every valid combination (counts_valid: keep it in step with the decoder), never
//    wraps (the size lies between what the arrays must hold and a generous per-element
//    bound), answers the same twice, and grows with V and T.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "fuzz_check.h"
#include "strata/decoder.h"

namespace {

constexpr uint32_t kMaxCount = 0x3FFFFFFFu;  // FORMAT.md: V, T <= 2^30 - 1
constexpr size_t kH = STRATA_HEADER_BYTES;  // the longest header
constexpr size_t kPrefix = 7;                // magic, major, minor, the header's length
constexpr size_t kMinH = 41;                 // every LEB128 field one byte

uint32_t crc32c(const uint8_t* p, size_t n) {  // bitwise, independent of common/
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0x82F63B78u & (0u - (c & 1)));
  }
  return ~c;
}
uint32_t le32(const uint8_t* p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24; }
float lef32(const uint8_t* p) {
  uint32_t u = le32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
void put32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = (uint8_t)(v >> (8 * i));
}

// Reads the header's fields in order from d[n, end), written out independently of common/.
struct Fields {
  const uint8_t* d;
  size_t n, end;
  bool bad = false;
  // LEB128 of at most `bits` bits: 7 bits a byte, low first, the shortest encoding only.
  uint64_t leb(unsigned bits) {
    uint64_t v = 0;
    for (unsigned i = 0;; ++i) {
      if (bad || n >= end || 7 * i >= bits) {
        bad = true;
        return 0;
      }
      const uint8_t b = d[n++];
      if (7 * i + 7 > bits && ((b & 0x7F) >> (bits - 7 * i)) != 0) bad = true;  // bits beyond the width
      v |= (uint64_t)(b & 0x7F) << (7 * i);
      if (!(b & 0x80)) {
        if (i > 0 && b == 0) bad = true;  // a longer encoding than needed
        return v;
      }
    }
  }
  unsigned byte() {
    if (n >= end) {
      bad = true;
      return 0;
    }
    return d[n++];
  }
  float f32() {
    if (end - n < 4) {
      bad = true;
      n = end;
      return 0.0f;
    }
    n += 4;
    return lef32(d + n - 4);
  }
};

size_t leb_bytes(uint64_t v) {
  size_t n = 1;
  for (; v >= 128; v >>= 7) ++n;
  return n;
}

// The header rules, written out independently of common/src/format.cpp.
bool reference_accepts(const uint8_t* d) {
  if (std::memcmp(d, "STRA", 4) != 0 || d[4] != 2) return false;
  const unsigned minor = d[5], hb = d[6];
  if (hb < kMinH || hb > kH) return false;
  if (crc32c(d, hb - 4) != le32(d + hb - 4)) return false;
  Fields f{d, kPrefix, hb - 4u};
  const uint64_t flags = f.leb(32);
  const unsigned bits = f.byte();
  const uint64_t V = f.leb(32), T = f.leb(32), levels = f.leb(32), maxp = f.leb(32), stream = f.leb(64);
  float mn[3];
  for (float& m : mn) m = f.f32();
  const float step = f.f32();
  f.leb(64);  // workspace_bytes: what the reference decoder needs; no rule
  const uint64_t Vb = f.leb(32), Tb = f.leb(32), E = f.leb(32), C = f.leb(32), BC = f.leb(32), CL = f.leb(32);
  // 2.1: with flag bit 5 (the zstd profile), unpacked_bytes, at least 1.
  const uint64_t U = (flags & 32) ? f.leb(32) : 1;
  // 2.2: with flag bit 6 (attribute seams), wedge_count.
  const uint64_t W = (flags & 64) ? f.leb(32) : 0;
  // 2.2: with flag bit 7 (separate bit budgets), refine_bits: 8 .. position_bits - 1.
  const unsigned RB = (flags & 128) ? f.byte() : bits;
  // 2.11: with flag bit 19 (layering parts), layering_packets.
  const uint64_t LP = (flags & 524288) ? f.leb(32) : 1;
  // 2.12: with flag bit 20 (normals packets), normal_packets.
  const uint64_t NP = (flags & 1048576) ? f.leb(32) : 0;
  // The fields end at the CRC (2.0 to 2.13); a later minor version may append fields.
  if (f.bad || (minor <= 13 && f.n != f.end)) return false;
  // Flag bit 0: a contracted base, with base_contour_count and contraction_levels.
  // Bits 1..4: colors, their alpha (only with colors), normals, uvs. Bit 5: the zstd profile,
  // which a decoder built without zstd refuses (E_UNSUPPORTED).
  const bool contracted = (flags & 1) != 0;
  // Bit 9: plane residuals (2.4), no fields, no rule. Bit 10: vertex placement (2.4), only
  // with bit 0. Bit 11: compact inter-layer records (2.5), bit 12: count
  // contexts (2.6), bit 13: primed residuals (2.7), no fields, no rule. Bit 14: ring records
  // (2.8), only with bit 0. Bit 15: star records (2.9), only with bit 14. Bit 16: primed base
  // geometry (2.9), no rule. Bit 17: wedge repeats (2.9), only with bit 6. Bit 21: wedge
  // history (2.13), only with bit 6.
  if ((flags & (1024 | 16384)) && !(flags & 1)) return false;
  if ((flags & 32768) && !(flags & 16384)) return false;
  if ((flags & 131072) && !(flags & 64)) return false;
  if ((flags & 2097152) && !(flags & 64)) return false;
  if (flags > 4194303 || ((flags & 4) && !(flags & 2)) || U == 0) return false;
  // Bit 8 (2.3): normals coded at the finest level; only with normals (bit 3). With seams (bit
  // 6) only with bit 18 (2.10), which is set exactly when bits 6 and 8 are.
  if ((flags & 256) && !(flags & 8)) return false;
  // Bit 20 (2.12): the finest level's normals in 1 .. V packets after it; only with bit 8, in a
  // stream of at least two levels.
  if ((flags & 1048576) && (!(flags & 256) || levels < 2 || NP < 1 || NP > V)) return false;
  if (((flags & (64 | 256)) == (64 | 256)) != ((flags & 262144) != 0)) return false;
  if ((flags & 128) && (RB < 8 || RB >= bits)) return false;
  // Bit 6: wedges hold attributes; at least one per vertex, each used by a corner (W <= 3T).
  if ((flags & 64) && (!(flags & 30) || W < V || W > 3 * T)) return false;
  if ((flags & 32) && !(strata_supported_flags() & STRATA_FLAG_ZSTD)) return false;
  if (!contracted && (BC || CL)) return false;
  if (C < 1 || C > V) return false;  // contours of the finest level
  if (bits < 8 || bits > 16) return false;
  if (V < 3 || V > kMaxCount || T < 1 || T > kMaxCount || V > 3 * T) return false;
  if (Vb < 3 || Vb > V || Tb < 1 || Tb > T || Vb > 3 * Tb) return false;
  if (!contracted && T - Tb > 2 * (V - Vb)) return false;  // a refinement adds one vertex, at most two triangles
  if (E > 3 * Tb) return false;
  if (levels < 1 || levels > 256) return false;
  if (contracted && (CL < 1 || CL >= levels || BC < 1 || BC > Vb)) return false;
  if (levels == 1 && (Vb != V || Tb != T)) return false;
  // Packets: the two base packets, one per level after the base, the layering packet when
  // layering levels follow the contraction levels (bit 19: in LP parts, 2 <= LP <= C, and only
  // then). Each has 6 .. 5 + LEB128(maxp) header bytes.
  const bool layering = contracted && CL + 1 < levels;
  if ((flags & 524288) && (!layering || LP < 2 || LP > C)) return false;
  const uint64_t packets = levels + 1 + (layering ? LP : 0) + NP;
  if (maxp == 0 || stream < hb + packets * 6 || stream > hb + packets * (5 + leb_bytes(maxp) + maxp)) return false;
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(mn[i])) return false;
  if (!std::isfinite(step) || !(step >= 0.0f)) return false;
  // Every grid point min + q * step, q <= 2^bits - 1, dequantizes (in float) to a finite value.
  const float top = (float)((1u << bits) - 1) * step;
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(top) || !std::isfinite(mn[i] + top)) return false;
  return true;
}

bool counts_valid(const strata_header& h) {
  return h.vertex_count <= kMaxCount && h.triangle_count <= kMaxCount && h.base_vertex_count <= h.vertex_count &&
         h.base_triangle_count <= h.triangle_count && (uint64_t)h.extra_edges <= 3ull * h.base_triangle_count &&
         h.contour_count <= h.vertex_count && h.base_contour_count <= h.base_vertex_count &&
         (!(h.flags & STRATA_FLAG_WEDGES) ||
          (h.output_vertex_count >= h.vertex_count && (uint64_t)h.output_vertex_count <= 3ull * h.triangle_count));
}

void check_workspace(const strata_header& h, strata_status s, size_t bytes) {
  if (h.vertex_count > kMaxCount || h.triangle_count > kMaxCount) {
    FUZZ_CHECK(s == STRATA_E_LIMIT);
    return;
  }
  const uint64_t V = h.vertex_count, T = h.triangle_count, Vb = h.base_vertex_count, E = h.extra_edges;
  const uint64_t floor = 12 * T + 6 * V;                      // triangles and quantized positions
  // Any sane layout: 64 bytes per element, plus 1 MiB for fixed tables and red zones.
  // The zstd profile adds its context (under 1 MiB) and its buffer of unpacked_bytes.
  const uint64_t ceiling = 64 * (V + T + Vb + E + (uint64_t)h.contour_count + h.base_contour_count) + (1u << 20) +
                           ((h.flags & STRATA_FLAG_ZSTD) ? h.unpacked_bytes + (1ull << 20) : 0) +
                           ((h.flags & STRATA_FLAG_WEDGES) ? 64ull * h.output_vertex_count : 0);
  if (counts_valid(h) && ceiling <= (uint64_t)SIZE_MAX) FUZZ_CHECK(s == STRATA_OK);
  if (s != STRATA_OK) {
    FUZZ_CHECK(s == STRATA_E_LIMIT);
    return;
  }
  FUZZ_CHECK(bytes >= floor && bytes <= ceiling);
}

void check_accepted(const strata_header& h) {
  // The layering packet, when the levels after the contraction ones need it: with bit 19 in 2 to
  // contour_count parts. The normals packets (bit 20): 1 to vertex_count, else none.
  const bool layering = (h.flags & STRATA_FLAG_CONTRACTION) && h.contraction_levels + 1 < h.level_count;
  if (h.flags & STRATA_FLAG_NORMAL_PARTS)
    FUZZ_CHECK((h.flags & STRATA_FLAG_NORMALS_LAST) && h.level_count >= 2 && h.normal_packets >= 1 &&
               h.normal_packets <= h.vertex_count);
  else FUZZ_CHECK(h.normal_packets == 0);
  FUZZ_CHECK(h.version_major == 2 && h.header_bytes >= kMinH && h.header_bytes <= kH && h.flags <= 4194303 &&
             h.level_count >= 1 && h.packet_count >= 1ull + h.level_count + h.normal_packets);
  const uint64_t parts = (uint64_t)h.packet_count - 1 - h.level_count - h.normal_packets;
  if (h.flags & STRATA_FLAG_LAYERING_PARTS) FUZZ_CHECK(layering && parts >= 2 && parts <= h.contour_count);
  else FUZZ_CHECK(parts == (layering ? 1u : 0u));
  FUZZ_CHECK(h.vertex_count >= 3 && h.vertex_count <= kMaxCount);
  FUZZ_CHECK(h.triangle_count >= 1 && h.triangle_count <= kMaxCount);
  FUZZ_CHECK((uint64_t)h.vertex_count <= 3ull * h.triangle_count);
  FUZZ_CHECK(h.base_vertex_count >= 3 && h.base_vertex_count <= h.vertex_count);
  FUZZ_CHECK(h.base_triangle_count >= 1 && h.base_triangle_count <= h.triangle_count);
  FUZZ_CHECK((uint64_t)h.extra_edges <= 3ull * h.base_triangle_count);
  FUZZ_CHECK(h.position_bits >= 8 && h.position_bits <= 16);
  FUZZ_CHECK(h.max_packet_bytes > 0);
  FUZZ_CHECK((h.flags & STRATA_FLAG_ZSTD) ? h.unpacked_bytes >= 1 : h.unpacked_bytes == 0);
  FUZZ_CHECK((h.flags & STRATA_FLAG_WEDGES) ? h.output_vertex_count >= h.vertex_count &&
                                                   (uint64_t)h.output_vertex_count <= 3ull * h.triangle_count
                                             : h.output_vertex_count == h.vertex_count);
  FUZZ_CHECK((h.flags & STRATA_FLAG_REFINE_BITS) ? h.refine_bits >= 8 && h.refine_bits < h.position_bits
                                                 : h.refine_bits == h.position_bits);
  FUZZ_CHECK(h.stream_bytes >= h.header_bytes + 6ull * h.packet_count);
  FUZZ_CHECK(h.stream_bytes <=
             h.header_bytes + (uint64_t)h.packet_count * (5 + leb_bytes(h.max_packet_bytes) + (uint64_t)h.max_packet_bytes));
  for (int k = 0; k < 3; ++k) FUZZ_CHECK(std::isfinite(h.position_min[k]));
  FUZZ_CHECK(std::isfinite(h.position_step) && h.position_step >= 0.0f);
  FUZZ_CHECK(h.contour_count >= 1 && h.contour_count <= h.vertex_count);
  const float top = (float)((1u << h.position_bits) - 1) * h.position_step;
  for (int k = 0; k < 3; ++k) FUZZ_CHECK(std::isfinite(top) && std::isfinite(h.position_min[k] + top));
  size_t bytes = 0;
  const strata_status s = strata_workspace_size(&h, &bytes);
  FUZZ_CHECK(s == STRATA_OK);
  check_workspace(h, s, bytes);
}

bool documented_peek_status(strata_status s) {
  return s == STRATA_OK || s == STRATA_NEED_INPUT || s == STRATA_E_MAGIC || s == STRATA_E_VERSION ||
         s == STRATA_E_CHECKSUM || s == STRATA_E_CORRUPT || s == STRATA_E_UNSUPPORTED;
}

uint32_t pick_count(uint32_t raw, unsigned sel) {
  static const uint32_t edges[] = {0,           1,           2,           3,           4,
                                   0x3FFFFFFEu, 0x3FFFFFFFu, 0x40000000u, 0x55555555u, 0x7FFFFFFFu,
                                   0x80000000u, 0xAAAAAAABu, 0xFFFFFFFEu, 0xFFFFFFFFu};
  switch (sel & 3) {
    case 0: return raw;
    case 1: return raw & kMaxCount;
    case 2: return kMaxCount - (raw & 0xFFFF);
    default: return edges[raw % (sizeof edges / sizeof edges[0])];
  }
}

strata_status workspace(const strata_header& h, size_t* bytes) {
  *bytes = 0;
  return strata_workspace_size(&h, bytes);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // 1. Raw bytes.
  strata_header h;
  std::memset(&h, 0, sizeof h);
  size_t need = 777;
  const strata_status s = strata_peek_header(data, size, &h, &need);
  FUZZ_CHECK(documented_peek_status(s));
  // NEED_INPUT: fewer than 7 bytes, or fewer than the length byte 6 gives (within its range).
  auto need_ok = [&](size_t n, size_t nd) {
    return n < kPrefix ? nd == kPrefix : (n < data[6] && nd == data[6] && data[6] >= kMinH && data[6] <= kH);
  };
  if (s == STRATA_NEED_INPUT) FUZZ_CHECK(need_ok(size, need));
  if (size >= kH) {
    strata_header hh;
    std::memset(&hh, 0, sizeof hh);
    FUZZ_CHECK(strata_peek_header(data, kH, &hh, nullptr) == s);
    if (s == STRATA_OK) FUZZ_CHECK(std::memcmp(&h, &hh, sizeof h) == 0);
  }
  if (s == STRATA_OK) {
    check_accepted(h);
    FUZZ_CHECK(h.header_bytes == data[6]);
    strata_header hh;
    std::memset(&hh, 0, sizeof hh);
    FUZZ_CHECK(strata_peek_header(data, h.header_bytes, &hh, nullptr) == STRATA_OK);  // nothing past it is read
    FUZZ_CHECK(std::memcmp(&h, &hh, sizeof h) == 0);
    for (size_t n = 0; n < h.header_bytes; ++n) {
      strata_header hp;
      FUZZ_CHECK(strata_peek_header(data, n, &hp, &need) == STRATA_NEED_INPUT && need_ok(n, need));
    }
  }
  FUZZ_CHECK(strata_peek_header(data, size, nullptr, &need) == STRATA_E_ARG);

  // 2. The same bytes with the magic, the major version, the length and the CRC made right
  //    (the minor version stays the input's).
  uint8_t hd[kH] = {0};
  std::memcpy(hd, data, size < kH ? size : kH);
  std::memcpy(hd, "STRA", 4);
  hd[4] = 2;
  if (hd[6] < kMinH || hd[6] > kH) hd[6] = (uint8_t)(kMinH + hd[6] % (kH - kMinH + 1));
  put32(hd + hd[6] - 4, crc32c(hd, hd[6] - 4u));
  std::memset(&h, 0, sizeof h);
  const strata_status s2 = strata_peek_header(hd, kH, &h, nullptr);
  FUZZ_CHECK(documented_peek_status(s2) && s2 != STRATA_NEED_INPUT && s2 != STRATA_E_MAGIC && s2 != STRATA_E_VERSION &&
             s2 != STRATA_E_CHECKSUM);
  FUZZ_CHECK((s2 == STRATA_OK) == reference_accepts(hd));
  if (s2 == STRATA_OK) check_accepted(h);

  // 3. Hand-built headers: the size arithmetic at and beyond the limits.
  uint8_t tail[23] = {0};
  const size_t n = size < sizeof tail ? size : sizeof tail;
  if (n) std::memcpy(tail + sizeof tail - n, data + size - n, n);
  const uint32_t sel = tail[20] | (uint32_t)tail[21] << 8 | (uint32_t)tail[22] << 16;
  strata_header hz;  // the counts; every other field 0
  std::memset(&hz, 0, sizeof hz);
  hz.vertex_count = pick_count(le32(tail), sel);
  hz.triangle_count = pick_count(le32(tail + 4), sel >> 2);
  hz.base_vertex_count = pick_count(le32(tail + 8), sel >> 4);
  hz.base_triangle_count = pick_count(le32(tail + 12), sel >> 6);
  hz.extra_edges = pick_count((uint32_t)tail[16] << 8 | tail[17], sel >> 8);
  hz.contour_count = pick_count((uint32_t)tail[18] << 8 | tail[19], sel >> 10);
  if (sel & (1u << 12)) hz.base_vertex_count = hz.vertex_count;  // make valid combinations likely
  if (sel & (1u << 13)) hz.base_triangle_count = hz.triangle_count;
  if (sel & (1u << 14)) hz.contour_count = (uint32_t)(hz.contour_count % (hz.vertex_count + 1ull));
  hz.level_count = (sel & (1u << 15)) ? le32(tail + 16) : 1u + tail[16] % 256u;  // sizes the level mesh
  size_t bytes = 0;
  const strata_status s3 = workspace(hz, &bytes);
  check_workspace(hz, s3, bytes);
  if (s3 == STRATA_OK) {
    // The same query twice gives the same answer; one more vertex or triangle of the finest
    // level never needs less.
    size_t again = 0, more = 0;
    FUZZ_CHECK(workspace(hz, &again) == STRATA_OK && again == bytes);
    strata_header hm = hz;
    if (hm.vertex_count < kMaxCount) {
      ++hm.vertex_count;
      if (workspace(hm, &more) == STRATA_OK) FUZZ_CHECK(more >= bytes);
    }
    hm = hz;
    if (hm.triangle_count < kMaxCount) {
      ++hm.triangle_count;
      if (workspace(hm, &more) == STRATA_OK) FUZZ_CHECK(more >= bytes);
    }
  }
  FUZZ_CHECK(strata_workspace_size(nullptr, &bytes) == STRATA_E_ARG);
  FUZZ_CHECK(strata_workspace_size(&hz, nullptr) == STRATA_E_ARG);
  return 0;
}
