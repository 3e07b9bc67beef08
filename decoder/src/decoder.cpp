// One-shot decoder: header, packets, base connectivity and geometry, the levels, export.
#include "strata/decoder.h"

#include "arena.h"
#include "format.h"
#include "contract.h"
#include "attr.h"

#if STRATA_HAVE_ZSTD
// The zstd profile: decompression only, through a DCtx placed in the workspace
// (ZSTD_initStaticDCtx; the static-linking API). zstd.h needs only <limits.h> and <stddef.h>.
#define ZSTD_STATIC_LINKING_ONLY
#include <zstd.h>
#endif

using namespace strata;

namespace {

// Walking budget of the refinements, per vertex and triangle of the finest level: far above
// what any real mesh needs, so only a hostile stream reaches it (STRATA_E_LIMIT).
constexpr uint64_t kWorkPerElement = 4096;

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
  o->base_vertex_count = h.base_vertex_count;
  o->base_triangle_count = h.base_triangle_count;
  o->extra_edges = h.extra_edges;
  o->contour_count = h.contour_count;
  o->base_contour_count = h.base_contour_count;
  o->contraction_levels = h.contraction_levels;
  o->header_bytes = h.header_bytes;
  o->unpacked_bytes = h.unpacked_bytes;
  o->output_vertex_count = output_vertices(h);
  o->refine_bits = h.refine_bits;
  o->normal_packets = normal_packets(h);
}

// The header flags this build decodes.
constexpr uint32_t kSupportedFlags = kFlagContraction | kFlagAttributes | kFlagWedges | kFlagRefineBits | kFlagNormalsLast |
                                     kFlagPlaneResiduals | kFlagVertexPlacement | kFlagCompactInter |
                                     kFlagCountContexts | kFlagPrimedResiduals | kFlagCompactContraction |
                                     kFlagStarRecords | kFlagPrimedBase | kFlagWedgeRepeats |
                                     kFlagSeamNormals | kFlagLayeringParts | kFlagNormalParts | kFlagWedgeHistory
#if STRATA_HAVE_ZSTD
                                     | kFlagZstd
#endif
    ;

// A stream whose header names a profile this build lacks (header_read accepts every flag of
// the format) is refused before anything is sized.
strata_status header_supported(uint32_t flags) {
  return (flags & ~kSupportedFlags) ? STRATA_E_UNSUPPORTED : STRATA_OK;
}

#if STRATA_HAVE_ZSTD
size_t zstd_context_bytes() { return ZSTD_estimateDCtxSize(); }
#else
size_t zstd_context_bytes() { return 0; }
#endif

bool from_public(const strata_header* p, Header* h) {
  h->vertex_count = p->vertex_count;
  h->triangle_count = p->triangle_count;
  h->base_vertex_count = p->base_vertex_count;
  h->base_triangle_count = p->base_triangle_count;
  h->extra_edges = p->extra_edges;
  h->contour_count = p->contour_count;
  h->level_count = p->level_count;
  h->flags = p->flags;
  h->base_contour_count = p->base_contour_count;
  h->contraction_levels = p->contraction_levels;
  h->unpacked_bytes = p->unpacked_bytes;
  h->wedge_count = (p->flags & kFlagWedges) ? p->output_vertex_count : 0;
  // Header bit 20: the normals packets; bit 19: the layering packet's parts, the rest of
  // packet_count (expected_packets).
  h->normal_packets = (p->flags & kFlagNormalParts) ? p->normal_packets : 0;
  const bool parts = (p->flags & kFlagLayeringParts) != 0;
  if (parts && (uint64_t)p->packet_count < 3ull + p->level_count + h->normal_packets) return false;
  h->layering_packets = parts ? p->packet_count - 1 - p->level_count - h->normal_packets : 1;
  return h->contour_count <= h->vertex_count && h->base_contour_count <= h->base_vertex_count && h->vertex_count <= kMaxVertices && h->triangle_count <= kMaxTriangles &&
         h->base_vertex_count <= h->vertex_count && h->base_triangle_count <= h->triangle_count &&
         (uint64_t)h->extra_edges <= 3ull * h->base_triangle_count &&
         (!(h->flags & kFlagWedges) ||
          (h->wedge_count >= h->vertex_count && (uint64_t)h->wedge_count <= 3ull * h->triangle_count));
}

struct Layout {
  // The level mesh, at the finest level's capacity.
  uint32_t* tri;          // 3T
  uint32_t* corner_next;  // 3T; before the base geometry is decoded: its incidence list
  uint32_t* vfirst;       // V
  uint16_t* q;            // 3V
  uint32_t* layer;        // V
  uint32_t* cnext;        // V
  uint32_t* starts;       // contour_count: first vertex per contour rank
  uint32_t* runs;         // V: an inter-layer record's run lengths
  uint32_t* parent;       // 2V: geomorph parents
  LevelStateCompact* lstate;  // the levels' adaptive models, kept from level to level (bounded
                              // ones for every stream, bit 7's too: see LevelStateCompact)
  ContractModels* cmodels;   // kFlagContraction: the expansions' models
  LayeringModels* laymodels;
  uint16_t* attr;         // attribute components * V (attr.h), when the stream has attributes
  AttrModels* amodels;
  uint16_t* pnorm;        // kFlagNormalsLast: 2V, the normals of the level before (geomorph starts)
  // kFlagWedges: the extra wedges (attr.h): per-vertex prefix sums, their records, the corners'
  // wedges and the models.
  uint32_t* xoff;         // V + 1
  uint16_t* xval;         // attribute components * (wedge_count - V)
  uint8_t* cw;            // 3T
  uint8_t* ctag;          // 3T, header bit 21: the vertices' low bytes of the wedge history (cw holds its wedges)
  WedgeModels* wmodels;
  // kFlagZstd: the decompression context and the buffer of one packet's decompressed sections.
  void* zctx;
  uint8_t* zbuf;
  // The base packets' models, in the workspace rather than on the stack, whose deepest frames
  // they were (17 and 10 KB), and in bytes that are idle while they are used: with levels,
  // both in lstate's (set up after the base); with one level, the traversal's in the corner
  // links (the incidence list only from the base geometry on) and the geometry's in first_a
  // (whose incidence offsets went to ext_off), or, for a mesh too small to hold them there,
  // in their own bytes.
  ConnModels* conn_models;
  GeomModels* geom_models;
  // The base traversal's scratch.
  uint8_t* vflag;         // Vb
  uint32_t* first_a;      // 2Vb + 1: first_a, last_a
  uint32_t* ext_off;      // Vb + 1; then the base's incidence offsets
  uint32_t* ext_list;     // E + 1
};

// The single layout routine (measure mode when arena.base is null).
void layout(Arena& a, const Header& h, Layout* l) {
  const uint64_t V = h.vertex_count, T = h.triangle_count, Vb = h.base_vertex_count;
  // A single-level stream needs no level mesh: only the triangles, the positions and the base
  // traversal's scratch.
  const bool levels = h.level_count > 1;
  l->tri = a.array<uint32_t>(3 * T);
  l->corner_next = a.array<uint32_t>(3 * T);
  l->vfirst = levels ? a.array<uint32_t>(V) : nullptr;
  l->q = a.array<uint16_t>(3 * V);
  l->layer = levels ? a.array<uint32_t>(V) : nullptr;
  l->cnext = levels ? a.array<uint32_t>(V) : nullptr;
  l->starts = a.array<uint32_t>(start_entries(h));
  l->runs = levels ? a.array<uint32_t>(V) : nullptr;
  l->parent = levels ? a.array<uint32_t>(2 * V) : nullptr;
  l->lstate = levels ? (LevelStateCompact*)a.take(1, sizeof(LevelStateCompact)) : nullptr;
  const bool contracted = levels && (h.flags & kFlagContraction);
  l->cmodels = contracted ? (ContractModels*)a.take(1, sizeof(ContractModels)) : nullptr;
  l->laymodels = contracted ? (LayeringModels*)a.take(1, sizeof(LayeringModels)) : nullptr;
  const uint32_t ac = attr_components(h.flags);
  l->attr = ac ? a.array<uint16_t>((uint64_t)ac * V) : nullptr;
  l->amodels = ac ? (AttrModels*)a.take(1, sizeof(AttrModels)) : nullptr;
  l->pnorm = levels && (h.flags & kFlagNormalsLast) ? a.array<uint16_t>(2 * V) : nullptr;
  const bool wedges = ac && (h.flags & kFlagWedges);
  const uint64_t extra = wedges && h.wedge_count > V ? h.wedge_count - V : 0;
  l->xoff = wedges ? a.array<uint32_t>(V + 1) : nullptr;
  l->xval = wedges ? a.array<uint16_t>((uint64_t)ac * extra) : nullptr;
  l->cw = wedges ? a.array<uint8_t>(3 * T) : nullptr;
  l->ctag = wedges && (h.flags & kFlagWedgeHistory) ? a.array<uint8_t>(3 * T) : nullptr;
  l->wmodels = wedges ? (WedgeModels*)a.take(1, sizeof(WedgeModels)) : nullptr;
  const bool zstd = (h.flags & kFlagZstd) != 0;
  l->zctx = zstd ? a.take(1, zstd_context_bytes()) : nullptr;
  l->zbuf = zstd ? a.array<uint8_t>(h.unpacked_bytes) : nullptr;
  static_assert(sizeof(LevelStateCompact) >= sizeof(ConnModels) && sizeof(LevelStateCompact) >= sizeof(GeomModels),
                "the base packets' models fit in the level models' bytes");
  const bool in_place = !levels && 12 * T >= sizeof(ConnModels) && 4 * (2 * Vb + 1) >= sizeof(GeomModels);
  void* own = levels || in_place ? nullptr
                                 : a.take(1, sizeof(ConnModels) > sizeof(GeomModels) ? sizeof(ConnModels) : sizeof(GeomModels));
  l->vflag = a.array<uint8_t>(Vb);
  l->first_a = a.array<uint32_t>(2 * Vb + 1);
  l->ext_off = a.array<uint32_t>(Vb + 1);
  l->ext_list = a.array<uint32_t>(1ull + h.extra_edges);
  l->conn_models = (ConnModels*)(levels ? (void*)l->lstate : in_place ? (void*)l->corner_next : own);
  l->geom_models = (GeomModels*)(levels ? (void*)l->lstate : in_place ? (void*)l->first_a : own);
}

// Writes the current mesh into the caller's view (capacities checked by the caller).
void export_mesh(const Header& h, const uint16_t* q, const uint32_t* tri, uint32_t nv, uint32_t nt, strata_mesh_view* out,
                 uint16_t* qout) {
  for (uint32_t v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k)
      out->positions[3 * (size_t)v + k] = h.position_min[k] + (float)q[3 * (size_t)v + k] * h.position_step;
  if (qout) STRATA_MEMCPY(qout, q, 6 * (size_t)nv);
  if (out->index_size == 4) {
    STRATA_MEMCPY(out->indices, tri, 12 * (size_t)nt);
  } else {
    uint16_t* o16 = (uint16_t*)out->indices;
    for (size_t i = 0; i < 3 * (size_t)nt; ++i) o16[i] = (uint16_t)tri[i];
  }
  out->vertex_count = nv;
  out->triangle_count = nt;
}

// The sections of a packet that makes a level. Level and contraction packets: the level
// prefix (the counts after the level, the connectivity section's size, with attributes the
// geometry section's size: level_prefix_read), then the sections, the attribute section
// last. The base geometry packet: with attributes the geometry section's size (LEB128), the
// geometry, then the attribute part (its descriptor first). False when the sizes do not fit.
struct Sections {
  uint32_t v_after, t_after;
  const uint8_t *conn, *geom, *attr;
  uint32_t conn_bytes, geom_bytes, attr_bytes;
};

bool split_level(const PacketView& pk, bool attrs, uint32_t v_before, uint32_t t_before, uint32_t V, uint32_t T,
                 Sections* o) {
  LevelPrefix lp;
  if (level_prefix_read(pk.payload, pk.payload_bytes, v_before, t_before, V, T, attrs, &lp) != STRATA_OK) return false;
  o->v_after = lp.vertex_count;
  o->t_after = lp.triangle_count;
  o->conn = pk.payload + lp.bytes;
  o->conn_bytes = lp.connectivity_bytes;
  o->geom = o->conn + lp.connectivity_bytes;
  o->geom_bytes = lp.geometry_bytes;
  o->attr = o->geom + lp.geometry_bytes;
  o->attr_bytes = lp.attribute_bytes;
  return true;
}

bool split_base_geometry(const PacketView& pk, bool attrs, Sections* o) {
  o->v_after = o->t_after = 0;
  o->conn = nullptr;
  o->conn_bytes = 0;
  uint64_t g = pk.payload_bytes;
  size_t used = 0;
  if (attrs && (leb_get(pk.payload, pk.payload_bytes, 32, &g, &used) != STRATA_OK || g > pk.payload_bytes - used))
    return false;
  o->geom = pk.payload + used;
  o->geom_bytes = (uint32_t)g;
  o->attr = o->geom + g;
  o->attr_bytes = (uint32_t)(pk.payload_bytes - used - g);
  return true;
}

// The decoding state both entry points share: the one-shot decode keeps it on the stack and
// reads the packets in place; the streaming decoder keeps it at the head of its workspace and
// stages each packet first. Packets are processed by the same function either way.
struct Session {
  Header h;
  Layout l;
  DynMesh m;
  uint32_t packets_done;  // packets processed so far
  uint32_t level;         // the level the mesh is at (valid once packets_done >= 2)
  uint32_t prev_vcount;   // vertices of the level before (geomorph)
  uint32_t first_changed; // the smallest index whose data the last level changed
  int level_reached;      // the last packet completed a level
  AttrLayout al;          // the attribute channels (from the flags, then the descriptor)
  void* dctx;             // kFlagZstd: the static ZSTD_DCtx in the workspace
  uint32_t zused;         // bytes of zbuf the current packet's sections fill
  // A level packet in progress (strata_decoder_step_budget pauses inside one): the phase, its
  // sections' coders, where each loop is.
  uint32_t phase;         // kPhase*
  bool expansion;         // a contraction level
  uint32_t v_after, t_after, nmode, preview_at;
  // kFlagNormalsLast: the levels [preview_from, preview_to) whose computed normals (previews)
  // are computed. They only show (no later section reads them), so a strict one-shot decode
  // computes the exported level's and the one before it's (its geomorph starts) alone, and not
  // the finest level's when its normals packets (header bit 20) replace them all; else all.
  uint32_t preview_from, preview_to;
  uint64_t awork;         // the attribute section's triangle visits so far
  PacketCursor pc;
  ContractCursor cc;
  LayeringCursor lc;  // the layering packet's place (across its parts, header bit 19, and pauses)
  AttrCursor ac;
  WedgeCursor wc;  // with seams: the level's attribute section
  uint32_t part_from, part_end;  // a normals packet's first vertex, and the end of its vertices (kNone: not begun)
  ConnWork cwork;     // the base connectivity packet's traversal: its arrays and counts,
  ConnCursor conn;    // and its place
  IncidenceCursor inc;  // the base geometry packet's incidence lists, then
  GeomCursor gc;        // its place in the positions
  uint32_t preds[kAttrKinds];
  ConnDecCoder rcoders[3];  // connectivity, geometry, attributes
#if STRATA_HAVE_ZSTD
  ByteDecCoder zcoders[3];
#endif
};

// The phases of a packet that pauses: a level's (start, records, attributes, previews); the base
// geometry's builds its incidence lists first (start, incidence, records: the positions, ...).
enum : uint32_t { kPhaseStart = 0, kPhaseRecords = 1, kPhaseAttributes = 2, kPhasePreviews = 3, kPhaseIncidence = 4 };

template <class Dec>
Dec* pending_coders(Session& S);
template <>
ConnDecCoder* pending_coders<ConnDecCoder>(Session& S) { return S.rcoders; }
#if STRATA_HAVE_ZSTD
template <>
ByteDecCoder* pending_coders<ByteDecCoder>(Session& S) { return S.zcoders; }
#endif

bool session_start(Session& S, const Header& h, void* ws, size_t ws_size, Arena& arena) {
  S.h = h;
  arena.init(ws, ws_size);
  layout(arena, h, &S.l);
  if (arena.failed) return false;
  S.packets_done = 0;
  S.level = 0;
  S.prev_vcount = h.base_vertex_count;
  S.first_changed = h.base_vertex_count;
  S.level_reached = 0;
  S.preview_from = 0;
  S.preview_to = kNone;
  attr_layout_from_flags(h.flags, &S.al);
  S.dctx = nullptr;
  S.zused = 0;
  S.phase = kPhaseStart;
#if STRATA_HAVE_ZSTD
  if (h.flags & kFlagZstd) {
    S.dctx = ZSTD_initStaticDCtx(S.l.zctx, zstd_context_bytes());
    if (!S.dctx) return false;
  }
#endif
  return true;
}

// A section of the packet, ready for its coder. The range profile reads it in place; the zstd
// profile decompresses its frame into the next free bytes of the packet's buffer first (an
// empty section is an empty byte form). False when the section is malformed.
bool open_section(Session&, ConnDecCoder& c, const uint8_t* p, uint32_t n) {
  c.init(p, n);
  return true;
}
#if STRATA_HAVE_ZSTD
bool open_section(Session& S, ByteDecCoder& c, const uint8_t* p, uint32_t n) {
  const uint32_t room = S.h.unpacked_bytes - S.zused;
  uint8_t* dst = S.l.zbuf + S.zused;
  if (n == 0) {
    c.init(dst, 0);
    return true;
  }
  // One whole frame, nothing after it, whose declared size fits what the header promised.
  if (ZSTD_findFrameCompressedSize(p, n) != n) return false;
  const unsigned long long want = ZSTD_getFrameContentSize(p, n);
  if (want == ZSTD_CONTENTSIZE_UNKNOWN || want == ZSTD_CONTENTSIZE_ERROR || want > room) return false;
  const size_t got = ZSTD_decompressDCtx((ZSTD_DCtx*)S.dctx, dst, (size_t)want, p, n);
  if (ZSTD_isError(got) || got != want) return false;
  S.zused += (uint32_t)got;
  c.init(dst, got);
  return true;
}
#endif

// kFlagNormalsLast: how the section of the level the mesh reaches next codes the normals.
// (kFlagNormalParts: the last level's normals come in the normals packets after it.)
uint32_t normal_mode(const Session& S, uint32_t next_level) {
  if (!(S.h.flags & kFlagNormalsLast)) return kNormalsCoded;
  return next_level + 1 == S.h.level_count && !(S.h.flags & kFlagNormalParts) ? kNormalsAll : kNormalsPreview;
}

// The attribute values of the stream (with seams its wedges, the corners' and their history).
WedgeView wedge_view(Session& S) {
  Layout& l = S.l;
  WedgeView W{l.attr, l.xval, l.xoff, l.cw, S.al.comps,
              l.xoff && (S.h.flags & kFlagWedgeRepeats) ? &l.wmodels->rep : nullptr};
  W.hcw = l.ctag ? l.cw : nullptr;
  W.htag = l.ctag;
  return W;
}

// The normal channel's predictor among a section's (kNormalsPreview: it orients the previews).
uint32_t normal_pred(const AttrLayout& L, const uint32_t* preds) {
  for (uint32_t i = 0; i < L.count; ++i)
    if (L.ch[i].kind == kAttrNormal) return preds[i];
  return kAttrPredNormal;
}

// kFlagNormalsLast: keeps the normals of vertices [0, n) before a level replaces them.
void save_normals(Session& S, uint32_t n) {
  if (!S.l.pnorm) return;
  for (uint32_t i = 0; i < S.al.count; ++i) {
    const AttrChannel& ch = S.al.ch[i];
    if (ch.kind != kAttrNormal) continue;
    for (uint32_t v = 0; v < n; ++v) {
      S.l.pnorm[2 * (size_t)v] = S.l.attr[(size_t)v * S.al.comps + ch.offset];
      S.l.pnorm[2 * (size_t)v + 1] = S.l.attr[(size_t)v * S.al.comps + ch.offset + 1];
    }
  }
}

// The first of vertices [0, n) whose normal differs from the saved one (else first). With
// seams, of any of its wedges: a level before the last gave them all the saved value.
uint32_t first_normal_changed(const Session& S, uint32_t n, uint32_t first) {
  if (!S.l.pnorm) return first;
  const uint32_t C = S.al.comps;
  for (uint32_t i = 0; i < S.al.count; ++i) {
    const AttrChannel& ch = S.al.ch[i];
    if (ch.kind != kAttrNormal) continue;
    for (uint32_t v = 0; v < n && v < first; ++v) {
      const uint16_t* p = S.l.pnorm + 2 * (size_t)v;
      const uint16_t* r = S.l.attr + (size_t)v * C + ch.offset;
      bool same = p[0] == r[0] && p[1] == r[1];
      for (uint32_t x = S.l.xoff ? S.l.xoff[v] : 0; same && S.l.xoff && x < S.l.xoff[v + 1]; ++x) {
        const uint16_t* e = S.l.xval + (size_t)x * C + ch.offset;
        same = p[0] == e[0] && p[1] == e[1];
      }
      if (!same) return v;
    }
  }
  return first;
}

// The base geometry packet's positions (geom_code_k), in a function of its own: the loop over
// every base vertex compiles better outside session_packet_with (a single-rate stream's
// decode is mostly this loop).
template <class Dec>
__attribute__((noinline)) strata_status base_positions(Session& S, Dec& gd, uint64_t* budget) {
  const Header& h = S.h;
  Layout& l = S.l;
  Dec c = gd;  // (a local coder stays in registers: 1-3% of bunny00's single-rate decode; stored back)
  const strata_status s =
      geom_code_k(c, *l.geom_models, h.base_vertex_count, l.tri, l.ext_off, l.corner_next, h.position_bits, l.q,
                  (h.flags & kFlagPlaneResiduals) != 0, 0, (h.flags & kFlagPrimedBase) != 0, 0, S.gc, budget);
  gd = c;
  return s;
}

// A section's attributes begin: those of level lev (0: the base).
void attributes_begin(Session& S, uint32_t lev) {
  S.nmode = normal_mode(S, lev);
  S.ac.init();
  S.wc.init();
  S.awork = 0;
  S.phase = kPhaseAttributes;
}

// The attributes of vertices [first, last) of level lev, which has nt triangles (with seams
// their corners' wedges, then the values), then the level's normal previews if it shows them:
// kSuspended when the budget runs out (a unit per vertex, attr.h), else STRATA_OK with the
// phase back at its start, or an error.
template <class Dec>
strata_status attributes_k(Session& S, Dec& ad, const AttrStar& star, uint32_t first, uint32_t last, uint32_t nt,
                           uint32_t lev, uint64_t* budget) {
  const Header& h = S.h;
  Layout& l = S.l;
  const uint32_t V = h.vertex_count, T = h.triangle_count;
  if (S.phase == kPhaseAttributes) {
    strata_status s;
    if (l.xoff)
      s = attr_code_wedges_k(ad, star, nt, l.q, S.al, *l.amodels, *l.wmodels, wedge_view(S), (uint64_t)h.wedge_count - V,
                             first, last, S.preds, &S.awork, attr_work_limit(V, T), S.nmode, S.wc, budget);
    else
      s = attr_code_values_k(ad, star, l.q, S.al, *l.amodels, vertex_values(l.attr, S.al.comps), first, last, S.preds,
                             &S.awork, attr_work_limit(V, T), S.nmode, S.ac, budget);
    if (s == kSuspended) return s;
    if (s == STRATA_OK && ad.failed()) s = STRATA_E_CORRUPT;
    if (s != STRATA_OK) return s;
    S.preview_at = 0;
    S.phase = S.nmode == kNormalsPreview && lev >= S.preview_from && lev < S.preview_to ? kPhasePreviews : kPhaseStart;
  }
  if (S.phase == kPhasePreviews) {  // the level's own normals, a budget unit per vertex
    while (S.preview_at < last) {
      if (*budget == 0) return kSuspended;
      const uint64_t n = *budget < (uint64_t)(last - S.preview_at) ? *budget : (uint64_t)(last - S.preview_at);
      attr_normal_previews_range(star, l.q, S.al, l.attr, S.preview_at, S.preview_at + (uint32_t)n,
                                 normal_pred(S.al, S.preds), &S.awork, l.xoff, l.xval);
      S.preview_at += (uint32_t)n;
      *budget -= n;
    }
  }
  S.phase = kPhaseStart;
  return STRATA_OK;
}

// Processes the next packet of the stream (its type is checked against its place). Dec is the
// sections' coder: ConnDecCoder (range profile) or ByteDecCoder (zstd profile). A level packet
// (layering or contraction) spends at most about *budget work units (levels.h, contract.h,
// attr.h) and returns kSuspended when they run out: the next call, with the same packet, goes
// on from there. So do the two base packets (conn.h, conn_code_k; geom.h, geom_code_k, and the
// attributes as a level's), the layering packet (contract.h, layering_code_k) and a normals
// packet (attr.h, attr_code_normal_part).
template <class Dec>
strata_status session_packet_with(Session& S, const PacketView& pk, uint64_t* budget) {
  const Header& h = S.h;
  Layout& l = S.l;
  const uint32_t V = h.vertex_count, T = h.triangle_count, Vb = h.base_vertex_count, Tb = h.base_triangle_count;
  if (S.packets_done >= h.packet_count || (pk.flags & ~(pk.type == kPacketContraction ? kPacketFlagTopology : 0)))
    return STRATA_E_CORRUPT;
  const bool contracted = (h.flags & kFlagContraction) != 0;
  const uint32_t layering_packet = 2 + h.contraction_levels;  // contracted streams only
  S.level_reached = 0;
  if (S.phase == kPhaseStart) S.zused = 0;
  if (S.packets_done == 0) {
    // Resumable (conn_code_k): a unit per component, layer, contour, extra-edge vertex, pass
    // edge, fan triangle and triangle.
    Dec& cd = pending_coders<Dec>(S)[0];
    ConnWork& w = S.cwork;
    if (S.phase == kPhaseStart) {
      if (pk.type != kPacketBaseConnectivity) return STRATA_E_CORRUPT;
      w = ConnWork{};
      w.vertex_count = Vb;
      w.triangle_count = Tb;
      w.vflag = l.vflag;
      w.first_a = l.first_a;
      w.last_a = l.first_a + Vb;
      w.tris = l.tri;
      w.ext_off = l.ext_off;
      w.ext_list = l.ext_list;
      w.ext_cap = h.extra_edges;
      w.layer_out = l.layer;
      w.starts = l.starts;
      w.n_ranks = contracted ? h.base_contour_count : h.contour_count;
      STRATA_MEMSET(l.starts, 0xFF, sizeof(uint32_t) * (size_t)w.n_ranks);  // kNone
      if (!open_section(S, cd, pk.payload, pk.payload_bytes)) return STRATA_E_CORRUPT;
      S.conn.init();
      S.phase = kPhaseRecords;
    }
    NullOracle none;
    strata_status s = conn_code_k(cd, none, w, *l.conn_models, S.conn, budget);
    if (s == kSuspended) return s;
    S.phase = kPhaseStart;
    if (s == STRATA_OK && cd.failed()) s = STRATA_E_CORRUPT;
    if (s != STRATA_OK) return s;
  } else if (S.packets_done == 1) {
    // Resumable: the incidence lists (build_incidence_k), the positions a unit per vertex
    // (geom_code_k), the attributes as a level's.
    Dec* const dc = pending_coders<Dec>(S);
    Dec &gd = dc[1], &ad = dc[2];
    uint32_t* const off = l.ext_off;  // Vb + 1 entries: the traversal's arrays are no longer needed
    strata_status s = STRATA_OK;
    if (S.phase == kPhaseStart) {
      if (pk.type != kPacketBaseGeometry) return STRATA_E_CORRUPT;
      S.inc.init();
      S.phase = kPhaseIncidence;
    }
    if (S.phase == kPhaseIncidence) {
      if ((s = build_incidence_k(l.tri, Tb, Vb, off, l.corner_next, S.inc, budget)) == kSuspended) return s;
      Sections sec;
      if (!split_base_geometry(pk, S.al.count != 0, &sec)) return STRATA_E_CORRUPT;
      if (!open_section(S, gd, sec.geom, sec.geom_bytes)) return STRATA_E_CORRUPT;
      if (S.al.count) {
        // The attribute descriptor, then the base's attributes over its incidence lists.
        if (!attr_descriptor_read(sec.attr, sec.attr_bytes, &S.al)) return STRATA_E_CORRUPT;
        const uint32_t db = attr_descriptor_bytes(S.al);
        if (!open_section(S, ad, sec.attr + db, sec.attr_bytes - db)) return STRATA_E_CORRUPT;
      }
      S.gc.init();
      S.phase = kPhaseRecords;
    }
    if (S.phase == kPhaseRecords) {
      s = base_positions(S, gd, budget);
      if (s == kSuspended) return s;
      if (s == STRATA_OK && gd.failed()) s = STRATA_E_CORRUPT;
      if (s != STRATA_OK) return s;
      if (S.al.count) {
        l.amodels->init();
        if (l.xoff) {
          l.xoff[0] = 0;
          l.wmodels->init();
          if (l.ctag) {  // header bit 21: no corner slot has been coded yet (attr.h, kWedgeUncoded)
            STRATA_MEMSET(l.cw, kWedgeUncoded, 3 * (size_t)T);
            STRATA_MEMSET(l.ctag, 0, 3 * (size_t)T);
          }
        }
        attributes_begin(S, 0);
      }
    }
    if (S.phase == kPhaseAttributes || S.phase == kPhasePreviews) {
      s = attributes_k(S, ad, csr_star(l.tri, off, l.corner_next), 0, Vb, Tb, 0, budget);
      if (s != STRATA_OK) return s;
    }
    S.phase = kPhaseStart;
    DynMesh& m = S.m;
    m.vcap = V;
    m.tcap = T;
    m.vcount = Vb;
    m.tcount = Tb;
    m.tri = l.tri;
    m.corner_next = l.corner_next;
    m.vfirst = l.vfirst;
    m.q = l.q;
    m.layer = l.layer;
    m.cnext = l.cnext;
    m.parent = l.parent;
    m.work = 0;
    m.work_limit = kWorkPerElement * ((uint64_t)V + T) + (1u << 20);
    m.refine_shift = refine_shift(h);
    m.plane_residuals = (h.flags & kFlagPlaneResiduals) != 0;
    m.vertex_placement = (h.flags & kFlagVertexPlacement) != 0;
    m.compact_inter = (h.flags & kFlagCompactInter) != 0;
    m.count_contexts = (h.flags & kFlagCountContexts) != 0;
    m.compact_contraction = (h.flags & kFlagCompactContraction) != 0;
    m.star_records = (h.flags & kFlagStarRecords) != 0;
    if (h.level_count > 1) {  // a single-level stream has no level mesh
      if (!contracted) level_setup(m, l.vflag, Vb);  // else the layering packet sets it
      dm_relink_all(m);
      // The base vertices have no geomorph parents: an export reads theirs (dm_moved_in) and
      // must not find whatever the caller's workspace held there.
      for (uint32_t v = 0; v < Vb; ++v) l.parent[2 * (size_t)v] = l.parent[2 * (size_t)v + 1] = kNone;
      l.lstate->init(h.flags);
      if (contracted) {
        l.cmodels->init();
        if (h.flags & kFlagPrimedResiduals) l.cmodels->prime_residuals();
        l.laymodels->init();
      }
    }
    S.level_reached = 1;
  } else if (S.packets_done >= layering_packet && S.packets_done < layering_packet + layering_packets(h)) {
    // The layering of the mesh the expansions rebuilt, in one packet or (header bit 19) in
    // parts: no new level.
    // Resumable like a level (its coder kept in the session): a unit per contour and per
    // contour vertex.
    Dec& cd = pending_coders<Dec>(S)[0];
    if (S.phase == kPhaseStart) {
      if (pk.type != kPacketLayering) return STRATA_E_CORRUPT;
      if (S.packets_done == layering_packet) S.lc.init();
      if (!open_section(S, cd, pk.payload, pk.payload_bytes)) return STRATA_E_CORRUPT;
      S.phase = kPhaseRecords;
    }
    NullLayeringOracle none;
    bool done = false;
    strata_status s = layering_code_k(cd, none, S.m, *l.laymodels, l.starts, h.contour_count, S.lc,
                                      (h.flags & kFlagLayeringParts) != 0, 0, &done, budget);
    if (s == kSuspended) return s;
    S.phase = kPhaseStart;
    if (s == STRATA_OK && cd.failed()) s = STRATA_E_CORRUPT;
    // The last part codes the last rank, and only the last one does.
    if (s == STRATA_OK && done != (S.packets_done + 1 == layering_packet + layering_packets(h))) s = STRATA_E_CORRUPT;
    if (s != STRATA_OK) return s;
  } else if (S.packets_done >= h.packet_count - normal_packets(h)) {
    // Header bit 20: a run of the finest level's normals. The finest level again (which the
    // levels must have reached).
    // Resumable like a level's attributes (its coder kept in the session).
    Dec& ad = pending_coders<Dec>(S)[2];
    if (S.phase == kPhaseStart) {
      if (pk.type != kPacketNormals || S.m.vcount != V || S.m.tcount != T) return STRATA_E_CORRUPT;
      if (S.packets_done == h.packet_count - normal_packets(h)) S.ac.init();
      S.part_from = S.ac.v;
      S.part_end = kNone;
      if (!open_section(S, ad, pk.payload, pk.payload_bytes)) return STRATA_E_CORRUPT;
      S.awork = 0;
      S.phase = kPhaseAttributes;
    }
    const AttrStar star = dyn_star(l.tri, &S.m);
    const WedgeView W = wedge_view(S);
    bool done = false;
    strata_status s = attr_code_normal_part(ad, star, l.q, S.al, *l.amodels, W, V, S.preds, &S.awork,
                                            attr_work_limit(V, T), S.ac, 0, &done, &S.part_end, budget);
    if (s == kSuspended) return s;
    S.phase = kPhaseStart;
    if (s == STRATA_OK && ad.failed()) s = STRATA_E_CORRUPT;
    // The last packet codes the last vertex, and only the last one does.
    if (s == STRATA_OK && done != (S.packets_done + 1 == h.packet_count)) s = STRATA_E_CORRUPT;
    if (s != STRATA_OK) return s;
    if (S.part_from < S.first_changed) S.first_changed = S.part_from;
    S.level_reached = 1;
  } else {
    // A level: contraction levels first in a contracted stream, then the layering levels. Both
    // payloads are the counts after the level, the connectivity section's size, the sections.
    DynMesh& m = S.m;
    Dec* const dc = pending_coders<Dec>(S);
    Dec &cd = dc[0], &gd = dc[1], &ad = dc[2];
    strata_status s = STRATA_OK;
    if (S.phase == kPhaseStart) {
      const bool expansion = contracted && S.packets_done < layering_packet;
      if (pk.type != (expansion ? kPacketContraction : kPacketLevel)) return STRATA_E_CORRUPT;
      Sections sec;
      if (!split_level(pk, S.al.count != 0, m.vcount, m.tcount, V, T, &sec)) return STRATA_E_CORRUPT;
      if (!open_section(S, cd, sec.conn, sec.conn_bytes) || !open_section(S, gd, sec.geom, sec.geom_bytes) ||
          (S.al.count && !open_section(S, ad, sec.attr, sec.attr_bytes)))
        return STRATA_E_CORRUPT;
      S.expansion = expansion;
      S.v_after = sec.v_after;
      S.t_after = sec.t_after;
      S.prev_vcount = m.vcount;
      S.first_changed = m.vcount;
      S.pc.init();
      S.cc.init();
      S.phase = kPhaseRecords;
    }
    if (S.phase == kPhaseRecords) {
      if (S.expansion) {
        NullContractOracle none;
        m.level = S.level + 1;
        s = contract_level_code_k(cd, gd, none, m, *l.cmodels, h.position_bits, &S.first_changed, S.cc, budget);
      } else {
        NullPacketOracle none;
        s = level_packet_code_k(cd, gd, none, m, *l.lstate, l.starts, h.contour_count, h.position_bits, l.runs, V,
                                S.pc, budget);
      }
      if (s == kSuspended) return s;
      if (s == STRATA_OK && (cd.failed() || gd.failed() || m.vcount != S.v_after || m.tcount != S.t_after))
        s = STRATA_E_CORRUPT;
      if (s != STRATA_OK) return s;
      if (S.al.count) {
        save_normals(S, S.prev_vcount);
        attributes_begin(S, S.level + 1);
      }
    }
    if (S.phase == kPhaseAttributes || S.phase == kPhasePreviews) {
      // The attributes of the vertices the level added, over its corner lists.
      s = attributes_k(S, ad, dyn_star(l.tri, &m), S.prev_vcount, m.vcount, m.tcount, S.level + 1, budget);
      if (s != STRATA_OK) return s;
    }
    if (S.al.count) S.first_changed = first_normal_changed(S, S.prev_vcount, S.first_changed);
    S.phase = kPhaseStart;
    S.level++;
    S.level_reached = 1;
  }
  S.packets_done++;
  // The last level is the finest one (with seams: with every wedge the header counts).
  if (S.packets_done == h.packet_count && (S.m.vcount != V || S.m.tcount != T)) return STRATA_E_CORRUPT;
  if (S.packets_done == h.packet_count && l.xoff && V + l.xoff[V] != h.wedge_count) return STRATA_E_CORRUPT;
  return STRATA_OK;
}

strata_status session_packet(Session& S, const PacketView& pk, uint64_t* budget) {
#if STRATA_HAVE_ZSTD
  if (S.h.flags & kFlagZstd) return session_packet_with<ByteDecCoder>(S, pk, budget);
#endif
  return session_packet_with<ConnDecCoder>(S, pk, budget);
}

strata_status session_packet(Session& S, const PacketView& pk) {
  uint64_t budget = kUnlimited;
  return session_packet(S, pk, &budget);
}

// With seams (kFlagWedges) the output has one vertex per wedge: vertex v's wedges are output
// vertices v + xoff[v] .. v + xoff[v + 1], positions repeated; the indices name the corners'
// wedges. Geomorph starts are computed per stream vertex, on its first wedge, then repeated.
strata_status session_export(const Session& S, strata_mesh_view* out, uint16_t* qout) {
  const DynMesh& m = S.m;
  const Header& h = S.h;
  const uint32_t* xoff = S.l.xoff;
  const uint32_t nv = m.vcount, nt = m.tcount;
  const uint32_t nout = xoff ? nv + xoff[nv] : nv;
  if (out->index_size != 2 && out->index_size != 4) return STRATA_E_ARG;
  if (out->vertex_capacity < nout || out->triangle_capacity < nt || (out->index_size == 2 && nout > 65536u) ||
      !out->positions || !out->indices) {
    out->vertex_count = nout;
    out->triangle_count = nt;
    return STRATA_E_OUTPUT;
  }
  // The output vertex of v's first wedge.
  auto first = [&](uint32_t v) { return xoff ? v + xoff[v] : v; };
  auto wedges = [&](uint32_t v) { return xoff ? xoff[v + 1] - xoff[v] + 1 : 1u; };
  if (!xoff) {
    export_mesh(h, S.l.q, S.l.tri, nv, nt, out, qout);
  } else {
    const uint16_t* q = S.l.q;
    for (uint32_t v = 0; v < nv; ++v) {
      const uint32_t o = first(v), n = wedges(v);
      for (uint32_t x = 0; x < n; ++x)
        for (int k = 0; k < 3; ++k) {
          out->positions[3 * (size_t)(o + x) + k] = h.position_min[k] + (float)q[3 * (size_t)v + k] * h.position_step;
          if (qout) qout[3 * (size_t)(o + x) + k] = q[3 * (size_t)v + k];
        }
    }
    const uint32_t* tri = S.l.tri;
    const uint8_t* cw = S.l.cw;
    for (size_t c = 0; c < 3 * (size_t)nt; ++c) {
      const uint32_t v = tri[c];
      const uint32_t id = first(v) + (xoff[v + 1] != xoff[v] ? cw[c] : 0u);
      if (out->index_size == 4) ((uint32_t*)out->indices)[c] = id;
      else ((uint16_t*)out->indices)[c] = (uint16_t)id;
    }
    out->vertex_count = nout;
    out->triangle_count = nt;
  }
  if (out->source_vertices)
    for (uint32_t v = 0; v < nv; ++v)
      for (uint32_t x = 0, o = first(v); x < wedges(v); ++x) out->source_vertices[o + x] = v;
  const uint32_t first_new = S.packets_done > 2 ? S.prev_vcount : nv;
  out->first_new_vertex = first(S.packets_done > 2 ? S.first_changed : nv);
  if (out->parent_positions) {
    float* pp = out->parent_positions;
    // An older vertex keeps its place, unless the level's expansions moved it (a contraction
    // survivor): then it starts where it was.
    for (uint32_t v = 0; v < first_new; ++v) {
      const uint32_t o = first(v);
      uint16_t qb[3];
      if (S.packets_done > 2 && v >= S.first_changed && dm_moved_in(S.l.parent, v, S.level, qb)) {
        for (int k = 0; k < 3; ++k) pp[3 * (size_t)o + k] = h.position_min[k] + (float)qb[k] * h.position_step;
      } else {
        for (int k = 0; k < 3; ++k) pp[3 * (size_t)o + k] = out->positions[3 * (size_t)o + k];
      }
    }
    // A new vertex starts at the midpoint of its two parents' starts (a parent new in this
    // level too, from a finer round of the same packet, has its own start already: it has the
    // smaller index).
    for (uint32_t v = first_new; v < nv; ++v) {
      const uint32_t a = S.l.parent[2 * (size_t)v], b = S.l.parent[2 * (size_t)v + 1];
      const uint32_t o = first(v);
      for (int k = 0; k < 3; ++k)
        pp[3 * (size_t)o + k] = (a < v && b < v) ? 0.5f * pp[3 * (size_t)first(a) + k] + 0.5f * pp[3 * (size_t)first(b) + k]
                                                : out->positions[3 * (size_t)o + k];
    }
    if (xoff)
      for (uint32_t v = 0; v < nv; ++v)
        for (uint32_t x = 1, o = first(v); x < wedges(v); ++x)
          for (int k = 0; k < 3; ++k) pp[3 * (size_t)(o + x) + k] = pp[3 * (size_t)o + k];
  }
  for (uint32_t ci = 0; ci < S.al.count; ++ci) {
    const AttrChannel& ch = S.al.ch[ci];
    float* dst = ch.kind == kAttrColor ? out->colors : ch.kind == kAttrNormal ? out->normals : out->uvs;
    float* par = ch.kind == kAttrColor ? out->parent_colors : ch.kind == kAttrNormal ? out->parent_normals : out->parent_uvs;
    if (!dst && !par) continue;
    if (!dst) return STRATA_E_OUTPUT;  // parents need the values themselves
    const uint32_t n = ch.kind == kAttrColor ? ch.comps : ch.kind == kAttrNormal ? 3 : 2;
    if (!xoff) {
      attr_export(S.al, ch, S.l.attr, nv, dst);
    } else {
      // Wedge 0 from the vertex records, the others from the wedge records.
      for (uint32_t v = 0; v < nv; ++v) {
        const uint32_t o = first(v);
        attr_export(S.al, ch, S.l.attr + (size_t)v * S.al.comps, 1, dst + (size_t)n * o);
        for (uint32_t x = 1; x < wedges(v); ++x)
          attr_export(S.al, ch, S.l.xval + (size_t)(xoff[v] + x - 1) * S.al.comps, 1, dst + (size_t)n * (o + x));
      }
    }
    if (!par) continue;
    for (uint32_t v = 0; v < nv; ++v) {
      const uint32_t o = first(v), a = v < first_new ? kNone : S.l.parent[2 * (size_t)v],
                     b = v < first_new ? kNone : S.l.parent[2 * (size_t)v + 1];
      // A new vertex's value starts at its parents' mean, unless a seam makes that ambiguous (a
      // vertex or parent with several wedges): then at its own value.
      const bool blend = a < v && b < v && wedges(v) == 1 && wedges(a) == 1 && wedges(b) == 1;
      // kFlagNormalsLast: an older vertex's normal starts where the level before had it.
      // (With seams the level before gave every wedge of the vertex that normal.)
      if (ch.kind == kAttrNormal && S.l.pnorm && v < first_new && S.packets_done > 2) {
        for (uint32_t x = 0; x < wedges(v); ++x) attr_oct_dequantize(S.l.pnorm + 2 * (size_t)v, ch.bits, par + (size_t)n * (o + x));
        continue;
      }
      for (uint32_t x = 0; x < wedges(v); ++x) {
        float* p = par + (size_t)n * (o + x);
        if (!blend) {
          for (uint32_t k = 0; k < n; ++k) p[k] = dst[(size_t)n * (o + x) + k];
          continue;
        }
        for (uint32_t k = 0; k < n; ++k) p[k] = 0.5f * par[(size_t)n * first(a) + k] + 0.5f * par[(size_t)n * first(b) + k];
        if (ch.kind == kAttrNormal) attr_normalize3(p, dst + (size_t)n * o);
      }
    }
  }
  return STRATA_OK;
}

strata_status decode_impl(const uint8_t* d, size_t size, void* ws, size_t ws_size, const strata_decode_options* opt,
                          strata_mesh_view* out, uint16_t* qout, strata_decode_result* res) {
  if (!d || !out || (!ws && ws_size)) return STRATA_E_ARG;
  const uint32_t max_level = opt ? opt->max_level : STRATA_ALL_LEVELS;
  const bool partial = opt && opt->allow_partial;
  Header h;
  strata_status s = header_read(d, size, &h);
  if (s == STRATA_NEED_INPUT) return STRATA_E_TRUNCATED;
  if (s == STRATA_OK) s = header_supported(h.flags);
  if (s != STRATA_OK) return s;
  if (out->index_size != 2 && out->index_size != 4) return STRATA_E_ARG;
  if (((uintptr_t)ws & (STRATA_WORKSPACE_ALIGN - 1)) != 0) return STRATA_E_WORKSPACE;
  Session S;
  Arena arena;
  if (!session_start(S, h, ws, ws_size, arena)) return STRATA_E_WORKSPACE;
  // A strict decode knows the level it exports: the computed normals of the levels more than
  // one below it are never seen.
  const uint32_t target = max_level < h.level_count ? max_level : h.level_count - 1;
  if (!partial && target > 0) S.preview_from = target - 1;
  if (!partial && target + 1 == h.level_count && (h.flags & kFlagNormalParts)) S.preview_to = target;
  size_t pos = h.header_bytes, bytes_used = 0;
  // The base mesh (two packets), then levels up to max_level.
  // (The normals packets, header bit 20, complete the finest level.)
  while (S.packets_done < h.packet_count && (S.packets_done < 2 || S.level < max_level || S.level + 1 == h.level_count)) {
    PacketView pk;
    size_t used = 0;
    s = packet_read(d + pos, size - pos, h.max_packet_bytes, &pk, &used);
    if (s == STRATA_E_TRUNCATED && partial && S.packets_done >= 2) break;
    if (s == STRATA_OK) s = session_packet(S, pk);
    if (s != STRATA_OK) { arena.release(); return s; }
    pos += used;
    if (S.level_reached) bytes_used = pos;
  }
  // The last packet ends where the header says the stream does; a strict decode's input ends
  // there too (a partial one may go on).
  if (S.packets_done == h.packet_count && (pos != h.stream_bytes || (!partial && pos != size))) {
    arena.release();
    return STRATA_E_CORRUPT;
  }
  s = session_export(S, out, qout);
  if (s == STRATA_OK && res) {
    res->level = S.level;
    res->level_count = h.level_count;
    res->bytes_used = bytes_used;
  }
  arena.release();
  return s;
}

}  // namespace

namespace strata {
// Workspace of a release build for this stream: what a stream header states.
uint64_t nominal_workspace_bytes(const Header& h) {
  Arena a;
  a.init_nominal();
  Layout l;
  layout(a, h, &l);
  return a.used;
}
}  // namespace strata

extern "C" strata_status strata_peek_header(const void* data, size_t size, strata_header* header, size_t* need) {
  if (!header || (!data && size)) return STRATA_E_ARG;
  Header h;
  strata_status s = header_read((const uint8_t*)data, size, &h);
  if (s == STRATA_NEED_INPUT) {
    // The header's length once its prefix is in, else the prefix.
    if (need) *need = size < kHeaderPrefixBytes ? kHeaderPrefixBytes : ((const uint8_t*)data)[6];
    return s;
  }
  if (need) *need = 0;
  if (s == STRATA_OK) s = header_supported(h.flags);
  if (s != STRATA_OK) return s;
  to_public(h, header);
  return STRATA_OK;
}

extern "C" uint32_t strata_supported_flags(void) { return kSupportedFlags; }

extern "C" strata_status strata_workspace_size(const strata_header* header, size_t* bytes) {
  if (!header || !bytes) return STRATA_E_ARG;
  if (header_supported(header->flags) != STRATA_OK) return STRATA_E_UNSUPPORTED;
  Header h;
  if (!from_public(header, &h)) return STRATA_E_LIMIT;
  Arena a;
  a.init(nullptr, 0);
  Layout l;
  layout(a, h, &l);
  if (a.failed || a.used > (uint64_t)(size_t)-1) return STRATA_E_LIMIT;
  *bytes = (size_t)a.used;
  return STRATA_OK;
}

extern "C" strata_status strata_decode(const void* data, size_t size, void* workspace, size_t workspace_size,
                                       strata_mesh_view* out) {
  return decode_impl((const uint8_t*)data, size, workspace, workspace_size, nullptr, out, nullptr, nullptr);
}

extern "C" strata_status strata_decode_quantized(const void* data, size_t size, void* workspace,
                                                 size_t workspace_size, strata_mesh_view* out,
                                                 uint16_t* quantized_positions) {
  return decode_impl((const uint8_t*)data, size, workspace, workspace_size, nullptr, out, quantized_positions,
                     nullptr);
}

extern "C" strata_status strata_decode_ex(const void* data, size_t size, void* workspace, size_t workspace_size,
                                          const strata_decode_options* options, strata_mesh_view* out,
                                          uint16_t* quantized_positions, strata_decode_result* result) {
  return decode_impl((const uint8_t*)data, size, workspace, workspace_size, options, out, quantized_positions,
                     result);
}

extern "C" strata_status strata_stream_levels(const void* data, size_t size, strata_level_info* levels,
                                              uint32_t capacity, uint32_t* count) {
  if (!data || !count || (!levels && capacity)) return STRATA_E_ARG;
  *count = 0;
  const uint8_t* d = (const uint8_t*)data;
  Header h;
  strata_status s = header_read(d, size, &h);
  if (s == STRATA_NEED_INPUT) return STRATA_E_TRUNCATED;
  if (s != STRATA_OK) return s;
  size_t pos = h.header_bytes;
  uint32_t cbytes = 0, vcount = h.base_vertex_count, tcount = h.base_triangle_count;
  for (uint32_t i = 0; i < h.packet_count; ++i) {
    PacketView pk;
    size_t used;
    s = packet_read(d + pos, size - pos, h.max_packet_bytes, &pk, &used);
    if (s == STRATA_E_TRUNCATED) return STRATA_OK;
    if (s != STRATA_OK) return s;
    pos += used;
    strata_level_info li{};
    if (i == 0) {
      if (pk.type != kPacketBaseConnectivity) return STRATA_E_CORRUPT;
      cbytes = pk.payload_bytes;
      continue;
    }
    if (i == 1) {
      if (pk.type != kPacketBaseGeometry) return STRATA_E_CORRUPT;
      li.vertex_count = h.base_vertex_count;
      li.triangle_count = h.base_triangle_count;
      Sections sec;
      if (!split_base_geometry(pk, attr_components(h.flags) != 0, &sec)) return STRATA_E_CORRUPT;
      li.connectivity_bytes = cbytes;
      li.geometry_bytes = sec.geom_bytes;
      li.attribute_bytes = sec.attr_bytes;
      li.kind = STRATA_LEVEL_BASE;
      li.changes_topology = 0;
    } else if (i >= 2 + h.contraction_levels && i < 2 + h.contraction_levels + layering_packets(h)) {
      if (pk.type != kPacketLayering) return STRATA_E_CORRUPT;
      continue;  // the layering packet (or a part of it): no level of its own
    } else if (i >= h.packet_count - normal_packets(h)) {
      // The finest level's normals packets (header bit 20): its attributes (the level is reached
      // at its own packet).
      if (pk.type != kPacketNormals) return STRATA_E_CORRUPT;
      if (*count - 1 < capacity) levels[*count - 1].attribute_bytes += pk.payload_bytes;
      continue;
    } else {
      const bool contraction = (h.flags & kFlagContraction) && i < 2 + h.contraction_levels;
      Sections sec;
      if (pk.type != (contraction ? kPacketContraction : kPacketLevel) ||
          !split_level(pk, attr_components(h.flags) != 0, vcount, tcount, h.vertex_count, h.triangle_count, &sec))
        return STRATA_E_CORRUPT;
      li.vertex_count = vcount = sec.v_after;
      li.triangle_count = tcount = sec.t_after;
      li.connectivity_bytes = sec.conn_bytes;
      li.geometry_bytes = sec.geom_bytes;
      li.attribute_bytes = sec.attr_bytes;
      li.kind = contraction ? STRATA_LEVEL_CONTRACTION : STRATA_LEVEL_REFINE;
      li.changes_topology = contraction && (pk.flags & kPacketFlagTopology) ? 1 : 0;
    }
    li.end_offset = pos;
    if (*count < capacity) levels[*count] = li;
    ++*count;
  }
  return STRATA_OK;
}

// ---- Streaming ------------------------------------------------------------------------------

struct strata_decoder {
  uint32_t magic;
  strata_status error;  // sticky
  Session S;
  Arena arena;
  void* ws;
  size_t ws_size;
  uint8_t* stage;       // one unit: the header, or a packet
  uint64_t stage_cap, stage_len, stage_need;
  int stage_sized;      // stage_need is the unit's whole length (else the bytes that tell it)
  uint64_t consumed;
  int have_header;
  int level_pending;    // a level was completed and not yet reported
  int in_packet;        // the staged packet is partly decoded (step_budget): pk is its view
  PacketView pk;
};

namespace {

constexpr uint32_t kDecoderMagic = 0x53445452u;  // "RTDS"

size_t decoder_head_bytes() { return (sizeof(strata_decoder) + 15) & ~(size_t)15; }

uint64_t stage_bytes(const Header& h) {
  uint64_t p = (uint64_t)kMaxPacketHeaderBytes + h.max_packet_bytes;
  return p > kMaxHeaderBytes ? p : kMaxHeaderBytes;
}

strata_status decoder_begin(strata_decoder* d) {
  const Header h = d->S.h;
  if (!session_start(d->S, h, d->ws, d->ws_size, d->arena)) return STRATA_E_WORKSPACE;
  d->error = STRATA_OK;
  d->stage_len = 0;
  d->stage_need = kHeaderPrefixBytes;  // the header's length is its byte 6
  d->stage_sized = 0;
  d->consumed = 0;
  d->have_header = 0;
  d->level_pending = 0;
  d->in_packet = 0;
  return STRATA_OK;
}

}  // namespace

extern "C" strata_status strata_decoder_workspace_size(const strata_header* header, size_t* bytes) {
  if (!header || !bytes) return STRATA_E_ARG;
  size_t base = 0;
  strata_status s = strata_workspace_size(header, &base);
  if (s != STRATA_OK) return s;
  Header h;
  h.max_packet_bytes = header->max_packet_bytes;
  const uint64_t total = (uint64_t)decoder_head_bytes() + ((stage_bytes(h) + 15ull) & ~15ull) + base;
  if (total > (uint64_t)(size_t)-1) return STRATA_E_LIMIT;
  *bytes = (size_t)total;
  return STRATA_OK;
}

extern "C" strata_status strata_decoder_init(void* workspace, size_t workspace_size, const strata_header* header,
                                             strata_decoder** decoder) {
  if (!workspace || !header || !decoder) return STRATA_E_ARG;
  if (((uintptr_t)workspace & (STRATA_WORKSPACE_ALIGN - 1)) != 0) return STRATA_E_WORKSPACE;
  size_t need = 0;
  strata_status s = strata_decoder_workspace_size(header, &need);
  if (s != STRATA_OK) return s;
  if (workspace_size < need) return STRATA_E_WORKSPACE;
  Header h;
  if (!from_public(header, &h)) return STRATA_E_LIMIT;
  h.version_major = (uint16_t)header->version_major;
  h.version_minor = (uint16_t)header->version_minor;
  h.flags = header->flags;
  h.packet_count = header->packet_count;
  h.header_bytes = (uint8_t)header->header_bytes;
  h.max_packet_bytes = header->max_packet_bytes;
  h.stream_bytes = header->stream_bytes;
  h.position_bits = (uint8_t)header->position_bits;
  for (int i = 0; i < 3; ++i) h.position_min[i] = header->position_min[i];
  h.position_step = header->position_step;
  h.workspace_bytes = header->workspace_bytes;
  h.refine_bits = (uint8_t)header->refine_bits;
  strata_decoder* d = (strata_decoder*)workspace;
  STRATA_MEMSET(d, 0, sizeof(*d));
  d->magic = kDecoderMagic;
  d->S.h = h;
  d->stage = (uint8_t*)workspace + decoder_head_bytes();
  d->stage_cap = stage_bytes(h);
  const size_t head = decoder_head_bytes() + (size_t)((d->stage_cap + 15u) & ~15ull);
  d->ws = (uint8_t*)workspace + head;
  d->ws_size = workspace_size - head;
  s = decoder_begin(d);
  if (s != STRATA_OK) return s;
  *decoder = d;
  return STRATA_OK;
}

extern "C" strata_status strata_decoder_feed(strata_decoder* d, const void* data, size_t size, size_t* consumed) {
  if (!d || d->magic != kDecoderMagic || !consumed || (!data && size)) return STRATA_E_ARG;
  *consumed = 0;
  if (d->error != STRATA_OK) return d->error;
  const uint8_t* src = (const uint8_t*)data;
  size_t used = 0;
  if (d->S.packets_done >= d->S.h.packet_count) return STRATA_END;  // complete: nothing more to take
  while (used < size && d->stage_len < d->stage_need) {
    size_t n = (size_t)(d->stage_need - d->stage_len);  // <= stage_cap, which the workspace holds
    if (n > size - used) n = size - used;
    STRATA_MEMCPY(d->stage + d->stage_len, src + used, n);
    d->stage_len += n;
    used += n;
    if (!d->stage_sized && d->stage_len == d->stage_need) {
      d->stage_sized = 1;
      if (d->have_header) {
        // A packet's first 6 bytes tell its length (packet_read decides the same way).
        uint32_t hb = 0, payload = 0;
        if (packet_header_parse(d->stage, d->stage_len, d->S.h.max_packet_bytes, &hb, &payload) != STRATA_OK) {
          d->error = STRATA_E_CORRUPT;
          break;
        }
        d->stage_need = (uint64_t)hb + payload;  // <= stage_cap: payload <= max_packet_bytes
      } else {
        // The header's byte 6 is its length; step refuses one out of range (header_read).
        const uint32_t hb = d->stage[6];
        if (hb >= kMinHeaderBytes && hb <= kMaxHeaderBytes) d->stage_need = hb;
      }
    }
  }
  *consumed = used;
  d->consumed += used;
  return d->error;
}

namespace {
strata_status decoder_step(strata_decoder* d, uint64_t budget) {
  if (d->error != STRATA_OK) return d->error;
  if (d->level_pending) {
    d->level_pending = 0;
    return STRATA_LEVEL_READY;
  }
  const Header& h = d->S.h;
  if (d->S.packets_done >= h.packet_count) return STRATA_END;
  if (d->stage_len < d->stage_need) return STRATA_NEED_INPUT;
  strata_status s;
  if (!d->have_header) {
    // The stream's own header must be the one the decoder was set up with.
    Header g;
    s = header_read(d->stage, d->stage_len, &g);
    if (s == STRATA_OK && (g.vertex_count != h.vertex_count || g.triangle_count != h.triangle_count ||
                           g.packet_count != h.packet_count || g.max_packet_bytes != h.max_packet_bytes ||
                           g.base_vertex_count != h.base_vertex_count || g.extra_edges != h.extra_edges ||
                           g.contour_count != h.contour_count || g.stream_bytes != h.stream_bytes ||
                           g.flags != h.flags || g.base_contour_count != h.base_contour_count ||
                           g.contraction_levels != h.contraction_levels || g.unpacked_bytes != h.unpacked_bytes ||
                           g.wedge_count != h.wedge_count || g.refine_bits != h.refine_bits ||
                           g.normal_packets != h.normal_packets || g.layering_packets != h.layering_packets ||
                           g.level_count != h.level_count || g.base_triangle_count != h.base_triangle_count ||
                           g.position_bits != h.position_bits || g.position_step != h.position_step ||
                           g.position_min[0] != h.position_min[0] || g.position_min[1] != h.position_min[1] ||
                           g.position_min[2] != h.position_min[2]))
      s = STRATA_E_ARG;
    if (s == STRATA_OK) d->have_header = 1;
  } else {
    // A packet is checked (length, CRC) once, when it is complete; a packet in progress goes on.
    s = STRATA_OK;
    if (!d->in_packet) {
      size_t used = 0;
      s = packet_read(d->stage, d->stage_len, h.max_packet_bytes, &d->pk, &used);
    }
    if (s == STRATA_OK) s = session_packet(d->S, d->pk, &budget);
    if (s == kSuspended) {
      d->in_packet = 1;
      return STRATA_IN_PROGRESS;
    }
    d->in_packet = 0;
    // The last packet ends where the header says the stream does (as for strata_decode).
    if (s == STRATA_OK && d->S.packets_done == h.packet_count && d->consumed != h.stream_bytes) s = STRATA_E_CORRUPT;
    if (s == STRATA_OK && d->S.level_reached) d->level_pending = 1;
  }
  if (s != STRATA_OK) {
    d->error = s;
    return s;
  }
  d->stage_len = 0;
  d->stage_need = kMinPacketHeaderBytes;
  d->stage_sized = 0;
  if (d->level_pending) {
    d->level_pending = 0;
    return STRATA_LEVEL_READY;
  }
  return d->S.packets_done >= h.packet_count ? STRATA_END : STRATA_NEED_INPUT;
}
}  // namespace

extern "C" strata_status strata_decoder_step(strata_decoder* d) {
  if (!d || d->magic != kDecoderMagic) return STRATA_E_ARG;
  return decoder_step(d, kUnlimited);
}

extern "C" strata_status strata_decoder_step_budget(strata_decoder* d, uint32_t max_ops) {
  if (!d || d->magic != kDecoderMagic || max_ops == 0) return STRATA_E_ARG;
  return decoder_step(d, max_ops);
}

extern "C" strata_status strata_decoder_export(strata_decoder* d, strata_mesh_view* out, uint16_t* q) {
  if (!d || d->magic != kDecoderMagic || !out) return STRATA_E_ARG;
  if (d->error != STRATA_OK) return d->error;
  if (d->S.packets_done < 2 || d->in_packet) return STRATA_E_STATE;  // no level yet, or one half-decoded
  return session_export(d->S, out, q);
}

extern "C" strata_status strata_decoder_progress(const strata_decoder* d, strata_progress* p) {
  if (!d || d->magic != kDecoderMagic || !p) return STRATA_E_ARG;
  p->level = d->S.packets_done >= 2 ? d->S.level : STRATA_ALL_LEVELS;
  p->level_count = d->S.h.level_count;
  p->bytes_consumed = d->consumed;
  p->bytes_needed = d->S.packets_done >= d->S.h.packet_count ? 0 : d->stage_need - d->stage_len;
  return d->error;
}

extern "C" strata_status strata_decoder_reset(strata_decoder* d) {
  if (!d || d->magic != kDecoderMagic) return STRATA_E_ARG;
  d->arena.release();
  return decoder_begin(d);
}

extern "C" strata_status strata_workspace_bound(const strata_limits* limits, size_t* bytes) {
  if (!limits || !bytes) return STRATA_E_ARG;
  if (limits->max_vertices < 3 || limits->max_triangles < 1 || limits->max_vertices > kMaxVertices ||
      limits->max_triangles > kMaxTriangles || limits->max_packet_bytes == 0)
    return STRATA_E_LIMIT;
  // The largest header the limits allow: every count at its maximum, a progressive stream.
  strata_header h{};
  h.vertex_count = h.base_vertex_count = h.contour_count = limits->max_vertices;
  h.triangle_count = h.base_triangle_count = limits->max_triangles;
  h.extra_edges = 3 * limits->max_triangles;
  h.level_count = 3;
  h.flags = STRATA_FLAG_CONTRACTION | STRATA_FLAG_COLORS | STRATA_FLAG_COLOR_ALPHA | STRATA_FLAG_NORMALS | STRATA_FLAG_UVS |
            STRATA_FLAG_WEDGES | STRATA_FLAG_REFINE_BITS | STRATA_FLAG_WEDGE_HISTORY | STRATA_FLAG_NORMALS_LAST |
            STRATA_FLAG_SEAM_NORMALS;  // (bit 8: the normals of the level before; with seams it needs bit 18)
  // Seams: the output vertices (every wedge) are within max_vertices too (strata_check_limits).
  h.output_vertex_count = limits->max_vertices;
  h.base_contour_count = limits->max_vertices;
  h.contraction_levels = 1;
  h.max_packet_bytes = limits->max_packet_bytes;
  return strata_decoder_workspace_size(&h, bytes);
}

extern "C" strata_status strata_check_limits(const strata_header* header, const strata_limits* limits) {
  if (!header || !limits) return STRATA_E_ARG;
  if (header->vertex_count > limits->max_vertices || header->triangle_count > limits->max_triangles ||
      header->output_vertex_count > limits->max_vertices || header->max_packet_bytes > limits->max_packet_bytes)
    return STRATA_E_LIMIT;
  if (header->flags & STRATA_FLAG_ZSTD) {
    // The zstd profile's buffer is sized by unpacked_bytes, which the limits do not name: the
    // stream fits the limits only if its workspace fits their bound.
    size_t need = 0, bound = 0;
    const strata_status s = strata_decoder_workspace_size(header, &need);
    if (s == STRATA_E_UNSUPPORTED) return s;
    if (s != STRATA_OK || strata_workspace_bound(limits, &bound) != STRATA_OK || need > bound) return STRATA_E_LIMIT;
  }
  return STRATA_OK;
}
