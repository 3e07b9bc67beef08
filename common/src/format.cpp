#include "format.h"

#include "checksum.h"

namespace strata {

void header_write(const Header& h, uint8_t o[kHeaderBytes]) {
  STRATA_MEMSET(o, 0, kHeaderBytes);
  STRATA_MEMCPY(o, kMagic, 4);
  store_le16(o + 4, h.version_major);
  store_le16(o + 6, h.version_minor);
  store_le32(o + 8, h.flags);
  store_le32(o + 12, h.vertex_count);
  store_le32(o + 16, h.triangle_count);
  store_le32(o + 20, h.level_count);
  store_le32(o + 24, h.packet_count);
  store_le32(o + 28, h.max_packet_bytes);
  store_le64(o + 32, h.stream_bytes);
  o[40] = h.position_bits;
  for (int i = 0; i < 3; ++i) store_lef32(o + 44 + 4 * i, h.position_min[i]);
  store_lef32(o + 56, h.position_step);
  store_le64(o + 60, h.workspace_bytes);
  store_le32(o + 68, h.base_vertex_count);
  store_le32(o + 72, h.base_triangle_count);
  store_le32(o + 76, h.extra_edges);
  store_le32(o + 80, h.contour_count);
  store_le32(o + 84, h.base_contour_count);
  store_le32(o + 88, h.contraction_levels);
  store_le32(o + 92, crc32c(o, 92));
}

static bool finite_float(float f) {
  uint32_t u;
  STRATA_MEMCPY(&u, &f, 4);
  return ((u >> 23) & 0xFF) != 0xFF;
}

strata_status header_read(const uint8_t* d, size_t size, Header* h) {
  if (size < 4) return STRATA_NEED_INPUT;
  for (int i = 0; i < 4; ++i)
    if (d[i] != kMagic[i]) return STRATA_E_MAGIC;
  if (size < 8) return STRATA_NEED_INPUT;
  h->version_major = load_le16(d + 4);
  h->version_minor = load_le16(d + 6);
  if (h->version_major != kVersionMajor) return STRATA_E_VERSION;
  if (size < kHeaderBytes) return STRATA_NEED_INPUT;
#ifndef STRATA_FUZZING_SKIP_CRC
  if (crc32c(d, 92) != load_le32(d + 92)) return STRATA_E_CHECKSUM;
#endif
  h->flags = load_le32(d + 8);
  h->vertex_count = load_le32(d + 12);
  h->triangle_count = load_le32(d + 16);
  h->level_count = load_le32(d + 20);
  h->packet_count = load_le32(d + 24);
  h->max_packet_bytes = load_le32(d + 28);
  h->stream_bytes = load_le64(d + 32);
  h->position_bits = d[40];
  for (int i = 0; i < 3; ++i) h->position_min[i] = load_lef32(d + 44 + 4 * i);
  h->position_step = load_lef32(d + 56);
  h->workspace_bytes = load_le64(d + 60);
  h->base_vertex_count = load_le32(d + 68);
  h->base_triangle_count = load_le32(d + 72);
  h->extra_edges = load_le32(d + 76);
  h->contour_count = load_le32(d + 80);
  h->base_contour_count = load_le32(d + 84);
  h->contraction_levels = load_le32(d + 88);
  if (h->contour_count < 1 || h->contour_count > h->vertex_count) return STRATA_E_CORRUPT;
  // Field ranges and cross-checks, before anyone sizes anything from these numbers.
  if (d[41] | d[42] | d[43]) return STRATA_E_CORRUPT;
  if (h->flags & ~(kFlagContraction | kFlagAttributes)) return STRATA_E_UNSUPPORTED;  // features this version lacks
  if ((h->flags & kFlagColorAlpha) && !(h->flags & kFlagColors)) return STRATA_E_CORRUPT;
  const bool contracted = (h->flags & kFlagContraction) != 0;
  if (!contracted && (h->base_contour_count | h->contraction_levels)) return STRATA_E_CORRUPT;
  if (h->position_bits < kMinPositionBits || h->position_bits > kMaxPositionBits) return STRATA_E_CORRUPT;
  if (h->vertex_count < 3 || h->vertex_count > kMaxVertices) return STRATA_E_CORRUPT;
  if (h->triangle_count < 1 || h->triangle_count > kMaxTriangles) return STRATA_E_CORRUPT;
  // Every vertex is used by a triangle: V <= 3T.
  if ((uint64_t)h->vertex_count > 3ull * h->triangle_count) return STRATA_E_CORRUPT;
  // The base mesh is a valid mesh no larger than the finest level; every intra-layer
  // refinement adds one vertex and at most two triangles.
  if (h->base_vertex_count < 3 || h->base_vertex_count > h->vertex_count) return STRATA_E_CORRUPT;
  if (h->base_triangle_count < 1 || h->base_triangle_count > h->triangle_count) return STRATA_E_CORRUPT;
  if ((uint64_t)h->base_vertex_count > 3ull * h->base_triangle_count) return STRATA_E_CORRUPT;
  // (a contraction's expansion can add more triangles than that: type II and III.)
  if (!contracted &&
      (uint64_t)h->triangle_count - h->base_triangle_count > 2ull * ((uint64_t)h->vertex_count - h->base_vertex_count))
    return STRATA_E_CORRUPT;
  // Transversal edges lie in triangles: at most 3 per triangle.
  if ((uint64_t)h->extra_edges > 3ull * h->base_triangle_count) return STRATA_E_CORRUPT;
  if (h->level_count < 1 || h->level_count > kMaxLevels + 1 || h->packet_count != expected_packets(*h))
    return STRATA_E_CORRUPT;
  if (contracted && (h->contraction_levels < 1 || h->contraction_levels >= h->level_count ||
                     h->base_contour_count < 1 || h->base_contour_count > h->base_vertex_count))
    return STRATA_E_CORRUPT;
  if (h->level_count == 1 && (h->base_vertex_count != h->vertex_count || h->base_triangle_count != h->triangle_count))
    return STRATA_E_CORRUPT;
  if (h->max_packet_bytes == 0) return STRATA_E_CORRUPT;
  if (h->stream_bytes < kHeaderBytes + (uint64_t)h->packet_count * kPacketHeaderBytes) return STRATA_E_CORRUPT;
  if (h->stream_bytes > kHeaderBytes + (uint64_t)h->packet_count * (kPacketHeaderBytes + h->max_packet_bytes))
    return STRATA_E_CORRUPT;
  for (int i = 0; i < 3; ++i)
    if (!finite_float(h->position_min[i])) return STRATA_E_CORRUPT;
  if (!finite_float(h->position_step) || !(h->position_step >= 0.0f)) return STRATA_E_CORRUPT;
  // Every grid point must dequantize to a finite float: min + q * step for q up to 2^bits - 1.
  const float top = (float)((1u << h->position_bits) - 1);
  for (int i = 0; i < 3; ++i)
    if (!finite_float(h->position_min[i] + top * h->position_step) || !finite_float(top * h->position_step))
      return STRATA_E_CORRUPT;
  return STRATA_OK;
}

void packet_header_write(uint8_t type, uint8_t flags, const uint8_t* payload, uint32_t bytes,
                         uint8_t o[kPacketHeaderBytes]) {
  o[0] = type;
  o[1] = flags;
  o[2] = o[3] = 0;
  store_le32(o + 4, bytes);
  uint32_t c = crc32c(o, 8);
  c = crc32c(payload, bytes, c);
  store_le32(o + 8, c);
}

strata_status packet_read(const uint8_t* d, size_t size, uint32_t max_payload, PacketView* p,
                          size_t* consumed) {
  if (size < kPacketHeaderBytes) return STRATA_E_TRUNCATED;
  p->type = d[0];
  p->flags = d[1];
  p->payload_bytes = load_le32(d + 4);
  if (d[2] | d[3]) return STRATA_E_CORRUPT;
  if (p->payload_bytes > max_payload) return STRATA_E_CORRUPT;
  if (size - kPacketHeaderBytes < p->payload_bytes) return STRATA_E_TRUNCATED;
  p->payload = d + kPacketHeaderBytes;
#ifndef STRATA_FUZZING_SKIP_CRC
  uint32_t c = crc32c(d, 8);
  c = crc32c(p->payload, p->payload_bytes, c);
  if (c != load_le32(d + 8)) return STRATA_E_CHECKSUM;
#endif
  *consumed = kPacketHeaderBytes + (size_t)p->payload_bytes;
  return STRATA_OK;
}

}  // namespace strata
