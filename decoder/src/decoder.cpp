// One-shot decoder: header, packets, base connectivity and geometry, export.
#include "strata/decoder.h"

#include "arena.h"
#include "format.h"
#include "geom.h"

using namespace strata;

namespace {

void to_public(const Header& h, strata_header* o) {
  o->version_major = h.version_major;
  o->version_minor = h.version_minor;
  o->flags = h.flags;
  o->vertex_count = h.vertex_count;
  o->triangle_count = h.triangle_count;
  o->level_count = h.level_count;
  o->packet_count = h.packet_count;
  o->max_packet_bytes = h.max_packet_bytes;
  o->stream_bytes = h.stream_bytes;
  o->position_bits = h.position_bits;
  for (int i = 0; i < 3; ++i) o->position_min[i] = h.position_min[i];
  o->position_step = h.position_step;
  o->workspace_bytes = h.workspace_bytes;
  o->extra_edges = h.extra_edges;
}

struct Layout {
  uint8_t* vflag;
  uint32_t* first_a;  // 2 * V entries: first_a then last_a; reused for the incidence offsets
  uint32_t* tris;
  uint32_t* list;
  uint16_t* q;
  uint32_t* ext_off;
  uint32_t* ext_list;
};

// The single layout routine (measure mode when arena.base is null).
void layout(Arena& a, uint32_t V, uint32_t T, uint32_t E, Layout* l) {
  l->vflag = a.array<uint8_t>(V);
  l->first_a = a.array<uint32_t>(2ull * V + 1);
  l->tris = a.array<uint32_t>(3ull * T);
  l->list = a.array<uint32_t>(3ull * T);
  l->q = a.array<uint16_t>(3ull * V);
  l->ext_off = a.array<uint32_t>(1ull + V);
  l->ext_list = a.array<uint32_t>(1ull + E);
}

strata_status decode_impl(const uint8_t* d, size_t size, void* ws, size_t ws_size, strata_mesh_view* out,
                          uint16_t* qout) {
  if (!d || !out || (!ws && ws_size)) return STRATA_E_ARG;
  Header h;
  strata_status s = header_read(d, size, &h);
  if (s == STRATA_NEED_INPUT) return STRATA_E_TRUNCATED;
  if (s != STRATA_OK) return s;
  if (out->index_size != 2 && out->index_size != 4) return STRATA_E_ARG;
  if (out->vertex_capacity < h.vertex_count || out->triangle_capacity < h.triangle_count ||
      (out->index_size == 2 && h.vertex_count > 65536u) || !out->positions || !out->indices) {
    out->vertex_count = h.vertex_count;
    out->triangle_count = h.triangle_count;
    return STRATA_E_OUTPUT;
  }
  if (((uintptr_t)ws & (STRATA_WORKSPACE_ALIGN - 1)) != 0) return STRATA_E_WORKSPACE;
  Arena arena;
  arena.init(ws, ws_size);
  Layout l;
  layout(arena, h.vertex_count, h.triangle_count, h.extra_edges, &l);
  if (arena.failed) return STRATA_E_WORKSPACE;

  // Packets.
  size_t pos = kHeaderBytes;
  PacketView pk[2];
  for (uint32_t i = 0; i < 2; ++i) {
    size_t used;
    s = packet_read(d + pos, size - pos, h.max_packet_bytes, &pk[i], &used);
    if (s != STRATA_OK) { arena.release(); return s; }
    if (pk[i].type != (i == 0 ? kPacketBaseConnectivity : kPacketBaseGeometry) || pk[i].flags != 0) {
      arena.release();
      return STRATA_E_CORRUPT;
    }
    pos += used;
  }
  if (pos != size || pos != h.stream_bytes) { arena.release(); return STRATA_E_CORRUPT; }

  const uint32_t V = h.vertex_count, T = h.triangle_count;
  ConnWork w;
  w.vertex_count = V;
  w.triangle_count = T;
  w.vflag = l.vflag;
  w.first_a = l.first_a;
  w.last_a = l.first_a + V;
  w.tris = l.tris;
  w.ext_off = l.ext_off;
  w.ext_list = l.ext_list;
  w.ext_cap = h.extra_edges;
  ConnDecCoder cd;
  cd.rc.init(pk[0].payload, pk[0].payload_bytes);
  NullOracle none;
  s = conn_code(cd, none, w);
  if (s == STRATA_OK && cd.rc.overran()) s = STRATA_E_CORRUPT;
  if (s != STRATA_OK) { arena.release(); return s; }

  uint32_t* off = l.first_a;  // V + 1 entries, the traversal's arrays are no longer needed
  build_incidence(l.tris, T, V, off, l.list);
  ConnDecCoder gd;
  gd.rc.init(pk[1].payload, pk[1].payload_bytes);
  s = geom_code(gd, V, l.tris, off, l.list, h.position_bits, l.q);
  if (s == STRATA_OK && gd.rc.overran()) s = STRATA_E_CORRUPT;
  if (s != STRATA_OK) { arena.release(); return s; }

  // Export into the caller's buffers.
  for (uint32_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k)
      out->positions[3 * (size_t)v + k] = h.position_min[k] + (float)l.q[3 * (size_t)v + k] * h.position_step;
  if (qout) STRATA_MEMCPY(qout, l.q, 6 * (size_t)V);
  if (out->index_size == 4) {
    STRATA_MEMCPY(out->indices, l.tris, 12 * (size_t)T);
  } else {
    uint16_t* o16 = (uint16_t*)out->indices;
    for (size_t i = 0; i < 3 * (size_t)T; ++i) o16[i] = (uint16_t)l.tris[i];
  }
  out->vertex_count = V;
  out->triangle_count = T;
  arena.release();
  return STRATA_OK;
}

}  // namespace

extern "C" strata_status strata_peek_header(const void* data, size_t size, strata_header* header, size_t* need) {
  if (!header || (!data && size)) return STRATA_E_ARG;
  Header h;
  strata_status s = header_read((const uint8_t*)data, size, &h);
  if (s == STRATA_NEED_INPUT) {
    if (need) *need = kHeaderBytes;
    return s;
  }
  if (need) *need = 0;
  if (s != STRATA_OK) return s;
  to_public(h, header);
  return STRATA_OK;
}

extern "C" strata_status strata_workspace_size(const strata_header* header, size_t* bytes) {
  if (!header || !bytes) return STRATA_E_ARG;
  if (header->vertex_count > kMaxVertices || header->triangle_count > kMaxTriangles) return STRATA_E_LIMIT;
  Arena a;
  a.init(nullptr, 0);
  Layout l;
  if ((uint64_t)header->extra_edges > 3ull * header->triangle_count) return STRATA_E_LIMIT;
  layout(a, header->vertex_count, header->triangle_count, header->extra_edges, &l);
  if (a.failed || a.used > (uint64_t)(size_t)-1) return STRATA_E_LIMIT;
  *bytes = (size_t)a.used;
  return STRATA_OK;
}

namespace strata {
// Workspace of a release build for V vertices and T triangles: what a stream header states.
uint64_t nominal_workspace_bytes(uint32_t V, uint32_t T, uint32_t E) {
  Arena a;
  a.init_nominal();
  Layout l;
  layout(a, V, T, E, &l);
  return a.used;
}
}  // namespace strata

extern "C" strata_status strata_decode(const void* data, size_t size, void* workspace, size_t workspace_size,
                                       strata_mesh_view* out) {
  return decode_impl((const uint8_t*)data, size, workspace, workspace_size, out, nullptr);
}

extern "C" strata_status strata_decode_quantized(const void* data, size_t size, void* workspace,
                                                 size_t workspace_size, strata_mesh_view* out,
                                                 uint16_t* quantized_positions) {
  return decode_impl((const uint8_t*)data, size, workspace, workspace_size, out, quantized_positions);
}
