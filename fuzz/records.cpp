// fuzz_records: the entropy decoder (common/src/rc.h) and the shared refinement code
// (common/src/levels.h: level_code, inter_level_code, level_packet_code; common/src/contract.h:
// contract_level_code, with the null oracles) on arbitrary bytes, below the packet framing.
// The headers are included read-only.
//
// Input:
//   byte 0      mode: bits 0-1 pick the record kind of every segment when < 3 (0 intra-layer
//               level_code, 1 inter_level_code, 2 level_packet_code), 3 = per segment (the kind
//               byte % 4, 3: a contraction level, contract_level_code, with the kind byte's
//               bit 3 the vertex placement, bit 5 compact records, bit 4 star records); bit 2
//               keeps geomorph parents; bit 3 closes the mesh with an apex; bits 4-7 the
//               position bits (8 + x % 9)
//   byte 1      rings 1..6 (x % 6 + 1), spare vertices (x >> 3) * 4
//   bytes 2-7   ring sizes, 3 + x % 14; bit 7 of byte 7 also runs every segment a second time,
//               on a copy of the mesh and models, through the resumable functions (level_code_k,
//               inter_level_code_k, level_packet_code_k) with budgets of 1 to 64 units a call:
//               the same status, and after OK the same mesh, models and insertions
//   then segments until the input ends: [kind/predictor byte: bit 6 the plane residuals, bit 7
//   the refine shift][c length byte][c bytes][g length
//   byte][g bytes]; each section is copied into an exact-size buffer (a read past it trips ASan).
//
// The mesh: a disk of concentric closed rings around a centre vertex (optionally capped), the
// layering the decoder's base traversal would give it (layer ids 0, 2, 4, ... so inter-layer
// contours fit between; contour ranks 2i present, 2i+1 absent), consistently wound. The same
// DynMesh and models persist over the segments, as they do over a stream's levels.
//
// Invariants checked (abort on violation):
// - rc.h: values the encoder writes (bits, Exp-Golomb unsigned and signed values, direct bits,
//   drawn from the input) decode back exactly, with no overrun; arbitrary bytes decode to values
//   in range (get_uint fails only on a 32-bit prefix, get_sint magnitudes <= 2^31-1);
// - every segment returns OK, E_CORRUPT or E_LIMIT, with the work counter bounded;
// - after OK: counts within capacity, grown by the reported insertions; every triangle has three
//   distinct vertices < vcount; the corner lists hold exactly the corners of the live triangles;
//   contour links stay < vcount; quantized positions on the grid; new parents are older
//   vertices.
//
// - attr.h: after every segment that returns OK, its g bytes also go to attr_code as the
//   attribute section of the vertices the segment added (colors RGBA, normals, uvs, bits from
//   the segment's kind byte), decoded twice: over the level mesh's corner lists (dyn_star) and
//   over incidence lists built from its triangles (csr_star). Both must give the same status
//   and the same values (the predictors may not depend on list order: the encoder predicts
//   over incidence lists, the decoder over corner lists); after OK every value is on its grid.
//   The kind byte also picks the normal channel's mode (STRATA_FLAG_NORMALS_LAST): coded for
//   the new vertices, preview (the predictor only, then attr_normal_previews over [0, last)) or
//   all (values for [0, last)); both adjacencies must agree on every vertex's values.
//   The same bytes once more as a section with seams (attr_code_wedges, the same normal mode,
//   then with a preview every wedge's: format 2.10), over both adjacencies:
//   wedge counts, corner wedges and every wedge's record must agree (with wedge repeats, header
//   bit 17, when the kind byte's bit 1 is set).
//
// - contraction levels: after OK every triangle has distinct vertices, the corner lists are
//   whole, a new vertex's parents are older vertices or kNone (a survivor that was isolated).
//
// Fixed bug (fuzz/README.md): intra_apply validates both sides before it applies either, and
// a hostile record's fans could share triangles, leaving degenerate triangles (v, v, x);
// regressions/fuzz_records/intra_fans_overlap_degenerate replays it, now refused.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fuzz_check.h"
#include "attr.h"
#include "contract.h"
#include "levels.h"

using namespace strata;

namespace {

struct Bytes {  // exact-size heap copy
  uint8_t* p;
  size_t n;
  Bytes(const uint8_t* d, size_t len) : p((uint8_t*)std::malloc(len ? len : 1)), n(len) {
    if (p && len) std::memcpy(p, d, len);
  }
  ~Bytes() { std::free(p); }
  Bytes(const Bytes&) = delete;
  Bytes& operator=(const Bytes&) = delete;
};

// The attribute section of vertices [first, last) from bytes (p, n), over both adjacencies.
void fuzz_attributes(const DynMesh& m, uint8_t kb, const uint8_t* p, size_t n, uint32_t first, uint32_t last,
                     AttrModels& md_dyn, AttrModels& md_csr, std::vector<uint16_t>& val_dyn, std::vector<uint16_t>& val_csr) {
  AttrLayout L;
  attr_layout_from_flags(kFlagAttributes, &L);
  L.ch[0].bits = 1 + kb % 16;
  L.ch[1].bits = 2 + (kb >> 4) % 15;
  L.ch[2].bits = 1 + (kb >> 2) % 16;
  for (int k = 0; k < 2; ++k) L.ch[2].min[k] = 0.0f, L.ch[2].step[k] = 1.0f;
  std::vector<uint32_t> off((size_t)m.vcount + 1), list(3 * (size_t)m.tcount);
  build_incidence(m.tri, m.tcount, m.vcount, off.data(), list.data());
  const AttrStar csr = csr_star(m.tri, off.data(), list.data());
  const AttrStar dyn = dyn_star(m.tri, &m);
  Bytes a(p, n), b(p, n);
  ConnDecCoder ca, cb;
  ca.rc.init(a.p, a.n);
  cb.rc.init(b.p, b.n);
  uint32_t pa[kAttrKinds], pb[kAttrKinds];
  uint64_t wa = 0, wb = 0;
  const uint64_t limit = attr_work_limit(m.vcap, m.tcap);
  const uint32_t nmode = (uint32_t)(kb >> 6) % 3;  // kNormalsCoded, kNormalsPreview, kNormalsAll
  const strata_status sa = attr_code(ca, dyn, m.q, L, md_dyn, val_dyn.data(), first, last, pa, &wa, limit, nmode);
  const strata_status sb = attr_code(cb, csr, m.q, L, md_csr, val_csr.data(), first, last, pb, &wb, limit, nmode);
  FUZZ_CHECK(sa == sb && wa == wb);
  FUZZ_CHECK(sa == STRATA_OK || sa == STRATA_E_CORRUPT || sa == STRATA_E_LIMIT);
  FUZZ_CHECK(wa <= limit + 64ull * (m.vcap + m.tcap) + 4096);
  if (sa != STRATA_OK) return;
  if (nmode == kNormalsPreview) {
    FUZZ_CHECK(pa[1] == pb[1] && attr_pred_geometric(pa[1]));
    uint64_t pwa = 0, pwb = 0;
    attr_normal_previews(dyn, m.q, L, val_dyn.data(), last, pa[1], &pwa);
    attr_normal_previews(csr, m.q, L, val_csr.data(), last, pb[1], &pwb);
    FUZZ_CHECK(pwa == pwb && pwa <= 3ull * m.tcount + 64);  // one visit per corner (parallelograms off)
  }
  // The records of [first, last); the normal channel (index 1) of [0, first) too, unless coded
  // (the other channels there hold earlier segments' values, on their grids).
  const uint32_t from = nmode == kNormalsCoded ? first : 0;
  FUZZ_CHECK(std::memcmp(val_dyn.data() + (size_t)first * L.comps, val_csr.data() + (size_t)first * L.comps,
                         (size_t)(last - first) * L.comps * sizeof(uint16_t)) == 0);
  for (uint32_t v = from; v < last; ++v)
    for (uint32_t c = 0; c < L.count; ++c) {
      if (v < first && c != 1) continue;
      for (uint32_t k = 0; k < L.ch[c].comps; ++k) {
        const size_t i = (size_t)v * L.comps + L.ch[c].offset + k;
        FUZZ_CHECK(val_dyn[i] == val_csr[i]);
        FUZZ_CHECK(val_dyn[i] < (1u << L.ch[c].bits));
      }
    }
  // The same bytes as a section with seams (attr_code_wedges): the vertices before first have
  // one wedge each, the new ones what the bytes say; both adjacencies again, and their wedge
  // counts, corner wedges and records must agree.
  const uint64_t xcap = 3ull * m.tcap;
  std::vector<uint32_t> xo_d((size_t)m.vcap + 1, 0), xo_c((size_t)m.vcap + 1, 0);
  std::vector<uint16_t> xv_d((size_t)xcap * L.comps + 1, 0), xv_c((size_t)xcap * L.comps + 1, 0);
  std::vector<uint8_t> cw_d(3 * (size_t)m.tcap + 1, 0), cw_c(3 * (size_t)m.tcap + 1, 0);
  std::vector<uint16_t> v_d = val_dyn, v_c = val_csr;
  WedgeModels wmd, wmc;
  wmd.init();
  wmc.init();
  // Header bit 17 (wedge repeats): the kind byte's bit 1. Header bit 21 (wedge history): its
  // bit 0, with a history made of the input's bytes (where a byte's top bit is set the slot's
  // vertex byte is the corner's own vertex's, so that candidates occur), kept in cw as the
  // decoder keeps it.
  const bool reps = (kb & 2) != 0, hist = (kb & 1) != 0;
  std::vector<uint8_t> tag_d(3 * (size_t)m.tcap + 1, 0);
  if (hist)
    for (size_t c = 0; c < 3 * (size_t)m.tcount; ++c) {
      const uint8_t b = n ? p[c % n] : 0;
      cw_d[c] = (uint8_t)(b % 5 == 4 ? kWedgeUncoded : b % 5);
      tag_d[c] = (b & 0x80) ? (uint8_t)m.tri[c] : (uint8_t)(b >> 3);
    }
  cw_c = cw_d;
  std::vector<uint8_t> tag_c = tag_d;
  WedgeView Wd{v_d.data(), xv_d.data(), xo_d.data(), cw_d.data(), L.comps, reps ? &wmd.rep : nullptr};
  WedgeView Wc{v_c.data(), xv_c.data(), xo_c.data(), cw_c.data(), L.comps, reps ? &wmc.rep : nullptr};
  if (hist) {
    Wd.hcw = cw_d.data();
    Wd.htag = tag_d.data();
    Wc.hcw = cw_c.data();
    Wc.htag = tag_c.data();
  }
  AttrModels m2d = md_dyn, m2c = md_csr;
  Bytes a2(p, n), b2(p, n);
  ConnDecCoder c2a, c2b;
  c2a.rc.init(a2.p, a2.n);
  c2b.rc.init(b2.p, b2.n);
  uint64_t w2a = 0, w2b = 0;
  // (the normal channel's mode as above: header bit 18 allows all three with seams)
  const strata_status s2a =
      attr_code_wedges(c2a, dyn, m.tcount, m.q, L, m2d, wmd, Wd, xcap, first, last, pa, &w2a, limit, nmode);
  const strata_status s2b =
      attr_code_wedges(c2b, csr, m.tcount, m.q, L, m2c, wmc, Wc, xcap, first, last, pb, &w2b, limit, nmode);
  FUZZ_CHECK(s2a == s2b && w2a == w2b);
  FUZZ_CHECK(s2a == STRATA_OK || s2a == STRATA_E_CORRUPT || s2a == STRATA_E_LIMIT);
  if (s2a != STRATA_OK) return;
  if (nmode == kNormalsPreview) {  // every wedge of a vertex gets its preview
    FUZZ_CHECK(pa[1] == pb[1] && attr_pred_geometric(pa[1]));
    uint64_t pwa = 0, pwb = 0;
    attr_normal_previews(dyn, m.q, L, v_d.data(), last, pa[1], &pwa, xo_d.data(), xv_d.data());
    attr_normal_previews(csr, m.q, L, v_c.data(), last, pb[1], &pwb, xo_c.data(), xv_c.data());
    FUZZ_CHECK(pwa == pwb);
    for (uint32_t v = 0; v < last; ++v)
      for (uint32_t x = xo_d[v]; x < xo_d[v + 1]; ++x)
        for (uint32_t k = 0; k < 2; ++k)
          FUZZ_CHECK(xv_d[(size_t)x * L.comps + L.ch[1].offset + k] == v_d[(size_t)v * L.comps + L.ch[1].offset + k]);
  }
  FUZZ_CHECK(xo_d == xo_c);
  FUZZ_CHECK(tag_d == tag_c);
  FUZZ_CHECK(xo_d[last] <= xcap);
  for (uint32_t t = 0; t < m.tcount; ++t)
    for (uint32_t j = 0; j < 3; ++j) {
      const uint32_t v = m.tri[3 * (size_t)t + j];
      if (xo_d[v + 1] == xo_d[v]) continue;
      FUZZ_CHECK(cw_d[3 * (size_t)t + j] == cw_c[3 * (size_t)t + j]);
      FUZZ_CHECK(cw_d[3 * (size_t)t + j] <= xo_d[v + 1] - xo_d[v]);
    }
  FUZZ_CHECK(v_d == v_c);
  FUZZ_CHECK(std::memcmp(xv_d.data(), xv_c.data(), (size_t)xo_d[last] * L.comps * sizeof(uint16_t)) == 0);
  for (uint32_t x = 0; x < xo_d[last]; ++x)
    for (uint32_t c = 0; c < L.count; ++c)
      for (uint32_t k = 0; k < L.ch[c].comps; ++k)
        FUZZ_CHECK(xv_d[(size_t)x * L.comps + L.ch[c].offset + k] < (1u << L.ch[c].bits));
}

// rc.h on its own: a sequence of symbols drawn from the input, encoded then decoded.
void fuzz_rc(const uint8_t* d, size_t n) {
  struct Sym {
    int kind;  // 0 bit, 1 uint, 2 sint, 3 direct
    uint32_t v;
    int nbits, model;
  };
  std::vector<Sym> syms;
  for (size_t i = 0; i + 4 < n && syms.size() < 256; i += 5) {
    Sym s{d[i] & 3, (uint32_t)d[i + 1] | (uint32_t)d[i + 2] << 8 | (uint32_t)d[i + 3] << 16 | (uint32_t)d[i + 4] << 24,
          0, (d[i] >> 2) & 3};
    if (s.kind == 0) s.v &= 1;
    if (s.kind == 1) s.v = (d[i] & 0x80) ? s.v : s.v >> (s.v & 31);  // both huge and small values
    if (s.kind == 1 && s.v == 0xFFFFFFFFu) s.v--;                     // the binarization's maximum is 2^32-2
    if (s.kind == 2) { int32_t x = (int32_t)s.v; if (x == INT32_MIN) x = INT32_MAX; s.v = (uint32_t)((d[i] & 0x80) ? x : x >> (s.v & 31)); }
    if (s.kind == 3) { s.nbits = 1 + (int)(s.v % 24); s.v &= (1u << s.nbits) - 1; }
    syms.push_back(s);
  }
  Prob bits_e[4], bits_d[4];
  UintModel um_e[4], um_d[4];
  SintModel sm_e[4], sm_d[4];
  prob_init(bits_e, 4);
  prob_init(bits_d, 4);
  for (int k = 0; k < 4; ++k) { um_e[k].init(); um_d[k].init(); sm_e[k].init(); sm_d[k].init(); }
  std::vector<uint8_t> out(64 + 12 * syms.size());
  RangeEncoder enc;
  enc.init(out.data(), out.size());
  for (const Sym& s : syms) {
    if (s.kind == 0) enc.bit(bits_e[s.model], (int)s.v);
    else if (s.kind == 1) put_uint(enc, um_e[s.model], s.v);
    else if (s.kind == 2) put_sint(enc, sm_e[s.model], (int32_t)s.v);
    else enc.direct(s.v, s.nbits);
  }
  const size_t len = enc.finish();
  FUZZ_CHECK(!enc.overflow && len <= out.size());
  Bytes coded(out.data(), len);
  RangeDecoder dec;
  dec.init(coded.p, coded.n);
  for (const Sym& s : syms) {
    if (s.kind == 0) FUZZ_CHECK((uint32_t)dec.bit(bits_d[s.model]) == s.v);
    else if (s.kind == 1) { uint32_t v; FUZZ_CHECK(get_uint(dec, um_d[s.model], &v) && v == s.v); }
    else if (s.kind == 2) { int32_t v; FUZZ_CHECK(get_sint(dec, sm_d[s.model], &v) && v == (int32_t)s.v); }
    else FUZZ_CHECK(dec.direct(s.nbits) == s.v);
  }
  FUZZ_CHECK(!dec.overran());

  // The same models on the raw bytes.
  Bytes raw(d, n);
  RangeDecoder r;
  r.init(raw.p, raw.n);
  UintModel um;
  SintModel sm;
  um.init();
  sm.init();
  for (size_t i = 0; i < 2 * n + 8 && r.overrun < 64; ++i) {
    uint32_t v;
    int32_t x;
    switch (i % 3) {
      case 0: if (!get_uint(r, um, &v)) FUZZ_CHECK(v == 0); break;
      case 1: if (get_sint(r, sm, &x)) FUZZ_CHECK(x != INT32_MIN); else FUZZ_CHECK(x == 0); break;
      default: FUZZ_CHECK(r.direct(13) < (1u << 13)); break;
    }
    FUZZ_CHECK(r.pos <= r.size);
  }
}

struct Mesh {
  std::vector<uint32_t> tri, corner_next, vfirst, layer, cnext, parent, starts, runs;
  std::vector<uint16_t> q;
  DynMesh m;
  uint32_t n_ranks = 0;
};

// A copy whose DynMesh points into its own arrays.
void clone(const Mesh& a, Mesh& b) {
  b = a;
  b.m.tri = b.tri.data();
  b.m.corner_next = b.corner_next.data();
  b.m.vfirst = b.vfirst.data();
  b.m.layer = b.layer.data();
  b.m.cnext = b.cnext.data();
  b.m.q = b.q.data();
  b.m.parent = a.m.parent ? b.parent.data() : nullptr;
}

bool same_mesh(const Mesh& a, const Mesh& b) {
  return a.m.vcount == b.m.vcount && a.m.tcount == b.m.tcount && a.m.work == b.m.work && a.tri == b.tri &&
         a.corner_next == b.corner_next && a.vfirst == b.vfirst && a.layer == b.layer && a.cnext == b.cnext &&
         a.parent == b.parent && a.starts == b.starts && a.q == b.q;
}

// A disk of rings (sizes[0..rings)) around vertex 0, optionally capped by an apex.
void build(Mesh& M, const uint32_t* sizes, uint32_t rings, bool cap, uint32_t spare, int bits) {
  std::vector<uint32_t> first(rings + 1);
  uint32_t nv = 1;
  for (uint32_t r = 0; r < rings; ++r) first[r] = nv, nv += sizes[r];
  const uint32_t apex = cap ? nv++ : kNone;
  std::vector<uint32_t> t;
  auto tri = [&](uint32_t a, uint32_t b, uint32_t c) { t.push_back(a); t.push_back(b); t.push_back(c); };
  auto ring = [&](uint32_t r, uint32_t i) { return first[r] + i % sizes[r]; };
  for (uint32_t i = 0; i < sizes[0]; ++i) tri(0, ring(0, i), ring(0, i + 1));  // counter-clockwise fan
  for (uint32_t r = 0; r + 1 < rings; ++r) {  // band between ring r (inner) and r + 1
    const uint32_t a = sizes[r], b = sizes[r + 1];
    uint32_t i = 0, j = 0;
    while (i < a || j < b) {
      if (j >= b || (i < a && (uint64_t)(i + 1) * b < (uint64_t)(j + 1) * a)) {
        tri(ring(r, i + 1), ring(r, i), ring(r + 1, j));
        ++i;
      } else {
        tri(ring(r + 1, j), ring(r + 1, j + 1), ring(r, i));
        ++j;
      }
    }
  }
  if (cap)
    for (uint32_t i = 0; i < sizes[rings - 1]; ++i) tri(apex, ring(rings - 1, i + 1), ring(rings - 1, i));
  const uint32_t nt = (uint32_t)(t.size() / 3);
  const uint32_t vcap = nv + spare, tcap = nt + 2 * spare + 2;
  M.tri.assign(3 * (size_t)tcap, kNone);
  std::copy(t.begin(), t.end(), M.tri.begin());
  M.corner_next.assign(3 * (size_t)tcap, kNone);
  M.vfirst.assign(vcap, kNone);
  M.layer.assign(vcap, 0);
  M.cnext.assign(vcap, kNone);
  M.parent.assign(2 * (size_t)vcap, kNone);
  M.runs.assign(vcap, 0);
  M.q.assign(3 * (size_t)vcap, 0);
  const uint32_t maxq = (1u << bits) - 1, mid = maxq / 2;
  // Layers 0, 2, 4, ...; contour ranks 2i (present) and 2i + 1 (absent: room for an
  // inter-layer contour).
  M.n_ranks = 2 * (rings + 1) + 1;
  M.starts.assign(M.n_ranks, kNone);
  M.starts[0] = 0;
  for (int k = 0; k < 3; ++k) M.q[k] = (uint16_t)mid;
  for (uint32_t r = 0; r < rings; ++r) {
    for (uint32_t i = 0; i < sizes[r]; ++i) {
      const uint32_t v = first[r] + i;
      M.layer[v] = 2 * (r + 1);
      M.cnext[v] = ring(r, i + 1);
      // A rough circle of radius r + 1 on the grid (q = mid + radius * cos / sin), z = layer.
      const int32_t rad = (int32_t)((r + 1) * (maxq / 16));
      const uint32_t phase = (uint32_t)(((uint64_t)i << 16) / sizes[r]);  // of a turn, in 2^-16
      const int32_t cx = (int32_t)(phase < 32768 ? 32768 - 2 * (int32_t)phase % 65536 : 2 * (int32_t)phase - 98304);
      const int32_t sy = (int32_t)((phase + 16384) % 65536 < 32768 ? 32768 - 2 * (int32_t)((phase + 16384) % 65536) : 2 * (int32_t)((phase + 16384) % 65536) - 98304);
      M.q[3 * (size_t)v] = (uint16_t)(mid + (int64_t)rad * cx / 32768);
      M.q[3 * (size_t)v + 1] = (uint16_t)(mid + (int64_t)rad * sy / 32768);
      M.q[3 * (size_t)v + 2] = (uint16_t)(r * 3 % (maxq + 1));
    }
    M.starts[2 * (r + 1)] = first[r];
  }
  if (cap) {
    M.layer[apex] = 2 * (rings + 1);
    M.starts[2 * (rings + 1)] = apex;
    for (int k = 0; k < 3; ++k) M.q[3 * (size_t)apex + k] = (uint16_t)mid;
  }
  DynMesh& m = M.m;
  m.vcap = vcap;
  m.tcap = tcap;
  m.vcount = nv;
  m.tcount = nt;
  m.tri = M.tri.data();
  m.corner_next = M.corner_next.data();
  m.vfirst = M.vfirst.data();
  m.q = M.q.data();
  m.layer = M.layer.data();
  m.cnext = M.cnext.data();
  m.parent = nullptr;
  m.work = 0;
  m.work_limit = 4096ull * ((uint64_t)vcap + tcap) + (1u << 20);  // the decoder's budget
  m.refine_shift = 0;
  dm_relink_all(m);
}

void check_mesh(const Mesh& M, uint32_t vcount_before, int bits, bool contraction = false) {
  const DynMesh& m = M.m;
  FUZZ_CHECK(m.vcount <= m.vcap && m.tcount <= m.tcap && m.vcount >= vcount_before);
  std::vector<uint32_t> corners(3 * (size_t)m.tcount, 0);
  for (uint32_t t = 0; t < m.tcount; ++t) {
    const uint32_t* v = m.tri + 3 * (size_t)t;
    FUZZ_CHECK(v[0] < m.vcount && v[1] < m.vcount && v[2] < m.vcount);
    FUZZ_CHECK(v[0] != v[1] && v[1] != v[2] && v[0] != v[2]);
  }
  size_t seen = 0;
  for (uint32_t v = 0; v < m.vcount; ++v) {
    for (uint32_t c = m.vfirst[v], guard = 0; c != kNone; c = m.corner_next[c]) {
      FUZZ_CHECK(++guard <= 3 * m.tcount && c < 3 * m.tcount && m.tri[c] == v && corners[c]++ == 0);
      ++seen;
    }
    FUZZ_CHECK(m.cnext[v] == kNone || m.cnext[v] < m.vcount);
    for (int k = 0; k < 3; ++k) FUZZ_CHECK(m.q[3 * (size_t)v + k] <= (1u << bits) - 1);
  }
  FUZZ_CHECK(seen == 3 * (size_t)m.tcount);  // every live corner is listed once
  if (m.parent)
    for (uint32_t v = vcount_before; v < m.vcount; ++v)
      for (int j = 0; j < 2; ++j) {
        const uint32_t p = m.parent[2 * (size_t)v + j];
        FUZZ_CHECK(p < m.vcount || (contraction && p == kNone));
      }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz_rc(data, size);
  if (size < 8) return 0;
  const uint8_t mode = data[0];
  const int bits = 8 + (mode >> 4) % 9;
  const uint32_t rings = data[1] % 6 + 1, spare = (uint32_t)(data[1] >> 3) * 4;
  uint32_t sizes[6];
  for (uint32_t r = 0; r < 6; ++r) sizes[r] = 3 + data[2 + r] % 14;
  Mesh M;
  build(M, sizes, rings, (mode & 8) != 0, spare, bits);
  if (mode & 4) M.m.parent = M.parent.data();
  // Header bit 11 (compact inter-layer records) for the whole input: data[6]'s top bit; bit 12
  // (count contexts): data[5]'s.
  M.m.compact_inter = (data[6] & 0x80) ? 1u : 0u;
  M.m.count_contexts = (data[5] & 0x80) ? 1u : 0u;
  check_mesh(M, M.m.vcount, bits);  // the generator itself

  LevelState st;
  // Bit 13 (primed residuals): data[4]'s top bit.
  st.init((M.m.compact_inter ? kFlagCompactInter : 0u) | (M.m.count_contexts ? kFlagCountContexts : 0u) |
          ((data[4] & 0x80) ? kFlagPrimedResiduals : 0u));
  ContractModels cmd;  // the contraction levels' models, like LevelState's over the segments
  cmd.init();
  AttrModels amd, amc;
  amd.init();
  amc.init();
  std::vector<uint16_t> vd(8 * (size_t)M.m.vcap, 0), vc(8 * (size_t)M.m.vcap, 0);
  size_t pos = 8;
  for (int seg = 0; seg < 32 && pos + 2 <= size; ++seg) {
    const uint8_t kb = data[pos++];
    const uint32_t clen = data[pos++];
    const size_t cl = clen < size - pos ? clen : size - pos;
    Bytes c(data + pos, cl);
    pos += cl;
    size_t gl = 0;
    if (pos < size) {
      const uint32_t glen = data[pos++];
      gl = glen < size - pos ? glen : size - pos;
    }
    Bytes g(data + pos, gl);
    pos += gl;
    ConnDecCoder cd, gd;
    cd.rc.init(c.p, c.n);
    gd.rc.init(g.p, g.n);
    const int kind = (mode & 3) == 3 ? kb % 4 : (mode & 3);
    if (kind == 3) {  // header bits 10, 14 and 15
      M.m.vertex_placement = (kb & 8) ? 1u : 0u;
      M.m.compact_contraction = (kb & 32) ? 1u : 0u;
      M.m.star_records = (kb & 48) == 48 ? 1u : 0u;
      M.m.level = (uint32_t)seg;
    }
    const uint32_t before = M.m.vcount, tbefore = M.m.tcount;
    const uint64_t work_before = M.m.work;
    // The top bit: the layering residuals in steps of 2^1..2^3 (the separate bit budgets).
    M.m.refine_shift = (kb & 0x80) ? (uint32_t)(1 + (kb >> 4) % 3) : 0u;
    if ((int)M.m.refine_shift > bits - 8) M.m.refine_shift = (uint32_t)(bits - 8);
    // Bit 6: residuals against the star's plane (header bit 9): level_code's predictor has
    // kPredPlane, and a packet codes its plane bit.
    M.m.plane_residuals = (kb & 0x40) ? 1u : 0u;
    const uint32_t intra_pred = (uint32_t)(kb >> 2) % kPredCount | ((kb & 0x40) ? (uint32_t)kPredPlane : 0u);
    uint32_t inserted = 0;
    strata_status s;
    // Resumable decoding (format.h): the same segment on a copy, through the cursor functions
    // with budgets of 1 to 64 units a call, must end in the same status, mesh and models.
    const bool resume = (data[7] & 0x80) != 0;
    Mesh R;
    LevelState rst;
    ContractModels rcmd = cmd;
    if (resume) {
      clone(M, R);
      rst = st;
    }
    if (kind == 0) {
      NullLevelOracle o;
      s = level_code(cd, gd, o, M.m, st.intra, M.starts.data(), M.n_ranks, bits, intra_pred, &inserted);
    } else if (kind == 1) {
      NullInterOracle o;
      s = inter_level_code(cd, gd, o, M.m, st.inter, M.starts.data(), M.n_ranks, bits, M.runs.data(),
                           (uint32_t)M.runs.size(), &inserted);
    } else if (kind == 2) {
      NullPacketOracle o;
      s = level_packet_code(cd, gd, o, M.m, st, M.starts.data(), M.n_ranks, bits, M.runs.data(),
                            (uint32_t)M.runs.size(), &inserted);
    } else {
      NullContractOracle o;
      uint32_t first_changed = kNone;
      s = contract_level_code(cd, gd, o, M.m, cmd, bits, &first_changed);
      inserted = M.m.vcount - before;
      FUZZ_CHECK(first_changed == kNone || first_changed < M.m.vcount);
    }
    FUZZ_CHECK(s == STRATA_OK || s == STRATA_E_CORRUPT || s == STRATA_E_LIMIT);
    if (resume) {
      ConnDecCoder rc, rg;
      rc.rc.init(c.p, c.n);
      rg.rc.init(g.p, g.n);
      uint32_t lcg = 0x9E3779B9u ^ kb ^ (uint32_t)seg << 8;
      IntraCursor ik;
      InterCursor jk;
      PacketCursor pk;
      ContractCursor ck;
      ik.init();
      jk.init();
      pk.init();
      ck.init();
      strata_status rs;
      uint64_t calls = 0;
      do {
        lcg = lcg * 1664525u + 1013904223u;
        uint64_t budget = 1 + (lcg >> 26);
        FUZZ_CHECK(++calls <= 8ull * (R.m.vcap + R.m.tcap) * 256 + 1024);  // progress every call
        if (kind == 0) {
          NullLevelOracle o;
          rs = level_code_k(rc, rg, o, R.m, rst.intra, R.starts.data(), R.n_ranks, bits, intra_pred, ik,
                            &budget);
        } else if (kind == 1) {
          NullInterOracle o;
          rs = inter_level_code_k(rc, rg, o, R.m, rst.inter, R.starts.data(), R.n_ranks, bits, R.runs.data(),
                                  (uint32_t)R.runs.size(), jk, &budget);
        } else if (kind == 2) {
          NullPacketOracle o;
          rs = level_packet_code_k(rc, rg, o, R.m, rst, R.starts.data(), R.n_ranks, bits, R.runs.data(),
                                   (uint32_t)R.runs.size(), pk, &budget);
        } else {
          NullContractOracle o;
          uint32_t first_changed = kNone;
          rs = contract_level_code_k(rc, rg, o, R.m, rcmd, bits, &first_changed, ck, &budget);
        }
      } while (rs == kSuspended);
      FUZZ_CHECK(rs == s);
      if (s == STRATA_OK) {
        FUZZ_CHECK(same_mesh(M, R));
        FUZZ_CHECK(std::memcmp(&st, &rst, sizeof st) == 0);
        FUZZ_CHECK(std::memcmp(&cmd, &rcmd, sizeof cmd) == 0);
        if (kind < 3) FUZZ_CHECK((kind == 0 ? ik.inserted : kind == 1 ? jk.inserted : pk.inserted) == inserted);
      }
    }
    // The walks are bounded: the budget, plus what one refinement may spend past the last check.
    FUZZ_CHECK(M.m.work - work_before <= M.m.work_limit + 64ull * (M.m.vcap + M.m.tcap) + 4096);
    if (s != STRATA_OK) break;  // the decoder stops at the first error
    FUZZ_CHECK(M.m.vcount == before + inserted);
    FUZZ_CHECK(M.m.tcount >= tbefore);
    for (uint32_t r = 0; r < M.n_ranks; ++r) FUZZ_CHECK(M.starts[r] == kNone || M.starts[r] < M.m.vcount);
    check_mesh(M, before, bits, kind == 3);
    if (inserted) fuzz_attributes(M.m, kb, g.p, g.n, before, M.m.vcount, amd, amc, vd, vc);
  }
  return 0;
}
