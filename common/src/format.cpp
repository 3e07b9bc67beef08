#include "format.h"

#include "checksum.h"

namespace strata {

strata_status leb_get(const uint8_t* d, size_t avail, unsigned max_bits, uint64_t* v, size_t* used) {
  const size_t max_bytes = (max_bits + 6) / 7;
  uint64_t x = 0;
  for (size_t i = 0; i < max_bytes; ++i) {
    if (i >= avail) return STRATA_NEED_INPUT;
    const uint8_t b = d[i];
    const unsigned shift = (unsigned)(7 * i);
    // The last byte a value may have carries only the bits left (4 for 32, 1 for 64).
    if (i + 1 == max_bytes && (b >> (max_bits - shift)) != 0) return STRATA_E_CORRUPT;
    x |= (uint64_t)(b & 0x7F) << shift;
    if (!(b & 0x80)) {
      if (i > 0 && b == 0) return STRATA_E_CORRUPT;  // not the shortest encoding
      *v = x;
      *used = i + 1;
      return STRATA_OK;
    }
  }
  return STRATA_E_CORRUPT;  // unreachable: the last byte's top bit is refused above
}

namespace {

// The fields after the 7-byte prefix, in order (FORMAT.md).
struct FieldWriter {
  uint8_t* o;  // null: measure only
  size_t n;
  void u8(uint8_t v) {
    if (o) o[n] = v;
    n += 1;
  }
  void leb(uint64_t v) {
    if (o) leb_put(o + n, v);
    n += leb_size(v);
  }
  void f32(float f) {
    if (o) store_lef32(o + n, f);
    n += 4;
  }
};

void write_fields(const Header& h, FieldWriter& w) {
  w.leb(h.flags);
  w.u8(h.position_bits);
  w.leb(h.vertex_count);
  w.leb(h.triangle_count);
  w.leb(h.level_count);
  w.leb(h.max_packet_bytes);
  w.leb(h.stream_bytes);
  for (int i = 0; i < 3; ++i) w.f32(h.position_min[i]);
  w.f32(h.position_step);
  w.leb(h.workspace_bytes);
  w.leb(h.base_vertex_count);
  w.leb(h.base_triangle_count);
  w.leb(h.extra_edges);
  w.leb(h.contour_count);
  w.leb(h.base_contour_count);
  w.leb(h.contraction_levels);
  if (h.flags & kFlagZstd) w.leb(h.unpacked_bytes);
  if (h.flags & kFlagWedges) w.leb(h.wedge_count);
  if (h.flags & kFlagRefineBits) w.u8(h.refine_bits);
  if (h.flags & kFlagLayeringParts) w.leb(h.layering_packets);
  if (h.flags & kFlagNormalParts) w.leb(h.normal_packets);
}

struct FieldReader {
  const uint8_t* d;
  size_t n, end;
  bool bad;
  uint64_t get(unsigned bits) {
    uint64_t v = 0;
    size_t used = 0;
    if (bad || leb_get(d + n, end - n, bits, &v, &used) != STRATA_OK) {
      bad = true;
      return 0;
    }
    n += used;
    return v;
  }
  uint32_t u32() { return (uint32_t)get(32); }
  uint64_t u64() { return get(64); }
  uint8_t u8() {
    if (bad || n >= end) {
      bad = true;
      return 0;
    }
    return d[n++];
  }
  float f32() {
    if (bad || end - n < 4) {
      bad = true;
      return 0.0f;
    }
    n += 4;
    return load_lef32(d + n - 4);
  }
};

bool finite_float(float f) {
  uint32_t u;
  STRATA_MEMCPY(&u, &f, 4);
  return ((u >> 23) & 0xFF) != 0xFF;
}

}  // namespace

size_t header_size(const Header& h) {
  FieldWriter w{nullptr, kHeaderPrefixBytes};
  write_fields(h, w);
  return w.n + 4;
}

size_t header_write(Header& h, uint8_t o[kMaxHeaderBytes]) {
  const size_t n = header_size(h);
  h.header_bytes = (uint8_t)n;
  STRATA_MEMCPY(o, kMagic, 4);
  o[4] = h.version_major;
  o[5] = h.version_minor;
  o[6] = h.header_bytes;
  FieldWriter w{o, kHeaderPrefixBytes};
  write_fields(h, w);
  store_le32(o + n - 4, crc32c(o, n - 4));
  return n;
}

strata_status header_read(const uint8_t* d, size_t size, Header* h) {
  if (size < 4) return STRATA_NEED_INPUT;
  for (int i = 0; i < 4; ++i)
    if (d[i] != kMagic[i]) return STRATA_E_MAGIC;
  if (size < kHeaderPrefixBytes) return STRATA_NEED_INPUT;
  h->version_major = d[4];
  h->version_minor = d[5];
  if (h->version_major != kVersionMajor) return STRATA_E_VERSION;
  h->header_bytes = d[6];
  if (h->header_bytes < kMinHeaderBytes || h->header_bytes > kMaxHeaderBytes) return STRATA_E_CORRUPT;
  if (size < h->header_bytes) return STRATA_NEED_INPUT;
  const size_t crc_at = h->header_bytes - 4u;
#ifndef STRATA_FUZZING_SKIP_CRC
  if (crc32c(d, crc_at) != load_le32(d + crc_at)) return STRATA_E_CHECKSUM;
#endif
  FieldReader r{d, kHeaderPrefixBytes, crc_at, false};
  h->flags = r.u32();
  h->position_bits = r.u8();
  h->vertex_count = r.u32();
  h->triangle_count = r.u32();
  h->level_count = r.u32();
  h->max_packet_bytes = r.u32();
  h->stream_bytes = r.u64();
  for (int i = 0; i < 3; ++i) h->position_min[i] = r.f32();
  h->position_step = r.f32();
  h->workspace_bytes = r.u64();
  h->base_vertex_count = r.u32();
  h->base_triangle_count = r.u32();
  h->extra_edges = r.u32();
  h->contour_count = r.u32();
  h->base_contour_count = r.u32();
  h->contraction_levels = r.u32();
  h->unpacked_bytes = (h->flags & kFlagZstd) ? r.u32() : 0;  // 2.1: only in the zstd profile
  h->wedge_count = (h->flags & kFlagWedges) ? r.u32() : 0;    // 2.2: only with attribute seams
  h->refine_bits = (h->flags & kFlagRefineBits) ? r.u8() : h->position_bits;  // 2.2: separate bit budgets
  h->layering_packets = (h->flags & kFlagLayeringParts) ? r.u32() : 1;  // 2.11: the layering packet's parts
  h->normal_packets = (h->flags & kFlagNormalParts) ? r.u32() : 0;  // 2.12: the finest level's normals packets
  // The fields fill the header; a later minor version may append fields, which this one skips.
  if (r.bad || (r.n != crc_at && h->version_minor <= kVersionMinor)) return STRATA_E_CORRUPT;
  h->packet_count = (uint32_t)expected_packets(*h);
  if (h->contour_count < 1 || h->contour_count > h->vertex_count) return STRATA_E_CORRUPT;
  // Field ranges and cross-checks, before anyone sizes anything from these numbers.
  if (h->flags & ~(kFlagContraction | kFlagAttributes | kFlagZstd | kFlagWedges | kFlagRefineBits | kFlagNormalsLast |
                   kFlagPlaneResiduals | kFlagVertexPlacement | kFlagCompactInter | kFlagCountContexts |
                   kFlagPrimedResiduals | kFlagCompactContraction | kFlagStarRecords | kFlagPrimedBase |
                   kFlagWedgeRepeats | kFlagSeamNormals | kFlagLayeringParts | kFlagNormalParts |
                   kFlagWedgeHistory))
    return STRATA_E_UNSUPPORTED;  // features this version lacks
  // (a decoder built without zstd refuses kFlagZstd itself: decoder.cpp)
  if ((h->flags & kFlagZstd) && h->unpacked_bytes == 0) return STRATA_E_CORRUPT;
  if ((h->flags & kFlagColorAlpha) && !(h->flags & kFlagColors)) return STRATA_E_CORRUPT;
  // Wedges hold attributes; each is used by a corner of the finest level (W <= 3T).
  if ((h->flags & kFlagWedges) && (!(h->flags & kFlagAttributes) || h->wedge_count < h->vertex_count ||
                                   (uint64_t)h->wedge_count > 3ull * h->triangle_count))
    return STRATA_E_CORRUPT;
  if ((h->flags & kFlagNormalsLast) && !(h->flags & kFlagNormals)) return STRATA_E_CORRUPT;
  // Normals at the finest level with seams: bit 18 says so (2.10), and needs both.
  const uint32_t seam_normals = kFlagWedges | kFlagNormalsLast;
  if (((h->flags & seam_normals) == seam_normals) != ((h->flags & kFlagSeamNormals) != 0)) return STRATA_E_CORRUPT;
  if ((h->flags & (kFlagVertexPlacement | kFlagCompactContraction)) && !(h->flags & kFlagContraction)) return STRATA_E_CORRUPT;
  if ((h->flags & kFlagStarRecords) && !(h->flags & kFlagCompactContraction)) return STRATA_E_CORRUPT;
  if ((h->flags & kFlagWedgeRepeats) && !(h->flags & kFlagWedges)) return STRATA_E_CORRUPT;
  if ((h->flags & kFlagWedgeHistory) && !(h->flags & kFlagWedges)) return STRATA_E_CORRUPT;
  const bool contracted = (h->flags & kFlagContraction) != 0;
  if (!contracted && (h->base_contour_count | h->contraction_levels)) return STRATA_E_CORRUPT;
  if (h->position_bits < kMinPositionBits || h->position_bits > kMaxPositionBits) return STRATA_E_CORRUPT;
  if ((h->flags & kFlagRefineBits) && (h->refine_bits < kMinPositionBits || h->refine_bits >= h->position_bits))
    return STRATA_E_CORRUPT;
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
  if (h->level_count < 1 || h->level_count > kMaxLevels + 1) return STRATA_E_CORRUPT;
  if (contracted && (h->contraction_levels < 1 || h->contraction_levels >= h->level_count ||
                     h->base_contour_count < 1 || h->base_contour_count > h->base_vertex_count))
    return STRATA_E_CORRUPT;
  if (h->level_count == 1 && (h->base_vertex_count != h->vertex_count || h->base_triangle_count != h->triangle_count))
    return STRATA_E_CORRUPT;
  if (h->max_packet_bytes == 0) return STRATA_E_CORRUPT;
  // Layering parts: only for a layering packet, at least two, each with a contour rank of its own.
  if ((h->flags & kFlagLayeringParts) &&
      (!has_layering_packet(*h) || h->layering_packets < 2 || h->layering_packets > h->contour_count))
    return STRATA_E_CORRUPT;
  // Normals packets: only with normals at the finest level of a stream of levels, each with a
  // vertex of its own.
  if ((h->flags & kFlagNormalParts) && (!(h->flags & kFlagNormalsLast) || h->level_count < 2 || h->normal_packets < 1 ||
                                        h->normal_packets > h->vertex_count))
    return STRATA_E_CORRUPT;
  // stream_bytes must fit packet_count packets of at most max_packet_bytes each.
  const uint64_t packets = expected_packets(*h);
  if (h->stream_bytes < h->header_bytes + packets * kMinPacketHeaderBytes) return STRATA_E_CORRUPT;
  if (h->stream_bytes > h->header_bytes + packets * (packet_header_size(h->max_packet_bytes) + (uint64_t)h->max_packet_bytes))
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

size_t packet_header_write(uint8_t type, uint8_t flags, const uint8_t* payload, uint32_t bytes,
                           uint8_t o[kMaxPacketHeaderBytes]) {
  o[0] = (uint8_t)(type | flags << 4);
  const size_t n = 1 + leb_put(o + 1, bytes);
  uint32_t c = crc32c(o, n);
  c = crc32c(payload, bytes, c);
  store_le32(o + n, c);
  return n + 4;
}

strata_status packet_header_parse(const uint8_t* d, size_t size, uint32_t max_payload, uint32_t* header_bytes,
                                  uint32_t* payload_bytes) {
  if (size < kMinPacketHeaderBytes) return STRATA_E_TRUNCATED;
  uint64_t len = 0;
  size_t used = 0;
  // Five bytes are there: the length is complete or malformed.
  if (leb_get(d + 1, size - 1, 32, &len, &used) != STRATA_OK || len > max_payload) return STRATA_E_CORRUPT;
  *header_bytes = (uint32_t)(1 + used + 4);
  *payload_bytes = (uint32_t)len;
  return STRATA_OK;
}

strata_status packet_read(const uint8_t* d, size_t size, uint32_t max_payload, PacketView* p,
                          size_t* consumed) {
  uint32_t hb = 0, n = 0;
  strata_status s = packet_header_parse(d, size, max_payload, &hb, &n);
  if (s != STRATA_OK) return s;
  if (size < hb || size - hb < n) return STRATA_E_TRUNCATED;  // the CRC or the payload is cut
  p->type = d[0] & 0x0F;
  p->flags = d[0] >> 4;
  p->payload_bytes = n;
  p->payload = d + hb;
#ifndef STRATA_FUZZING_SKIP_CRC
  uint32_t c = crc32c(d, hb - 4);
  c = crc32c(p->payload, p->payload_bytes, c);
  if (c != load_le32(d + hb - 4)) return STRATA_E_CHECKSUM;
#endif
  *consumed = hb + (size_t)p->payload_bytes;
  return STRATA_OK;
}

size_t level_prefix_write(uint32_t v_before, uint32_t t_before, uint32_t v_after, uint32_t t_after,
                          uint32_t connectivity_bytes, const uint32_t* geometry_bytes, uint8_t o[kMaxLevelPrefixBytes]) {
  const uint32_t dv = v_after - v_before;  // >= 1
  size_t n = leb_put(o, dv - 1);
  n += leb_put(o + n, zigzag((int64_t)t_after - (int64_t)t_before - 2 * (int64_t)dv));
  n += leb_put(o + n, connectivity_bytes);
  if (geometry_bytes) n += leb_put(o + n, *geometry_bytes);
  return n;
}

strata_status level_prefix_read(const uint8_t* p, uint32_t bytes, uint32_t v_before, uint32_t t_before, uint32_t V,
                                uint32_t T, bool attributes, LevelPrefix* out) {
  uint64_t f[4] = {0, 0, 0, 0};
  size_t n = 0;
  for (int i = 0; i < (attributes ? 4 : 3); ++i) {
    size_t used = 0;
    if (leb_get(p + n, bytes - n, 32, &f[i], &used) != STRATA_OK) return STRATA_E_CORRUPT;
    n += used;
  }
  const uint64_t v_after = (uint64_t)v_before + 1 + f[0];
  if (v_after > V) return STRATA_E_CORRUPT;
  const int64_t t_after = (int64_t)t_before + 2 * (int64_t)(v_after - v_before) + unzigzag((uint32_t)f[1]);
  if (t_after < 0 || t_after > (int64_t)T || f[2] > bytes - n) return STRATA_E_CORRUPT;
  if (attributes && f[3] > bytes - n - f[2]) return STRATA_E_CORRUPT;
  out->vertex_count = (uint32_t)v_after;
  out->triangle_count = (uint32_t)t_after;
  out->connectivity_bytes = (uint32_t)f[2];
  out->geometry_bytes = attributes ? (uint32_t)f[3] : (uint32_t)(bytes - n - f[2]);
  out->attribute_bytes = (uint32_t)(bytes - n - f[2] - out->geometry_bytes);
  out->bytes = (uint32_t)n;
  return STRATA_OK;
}

}  // namespace strata
