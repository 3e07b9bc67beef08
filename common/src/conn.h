// Connectivity of the base mesh, coded from its topological layering (FORMAT.md, "Base
// connectivity"). One traversal, written once as a template over the coder: the encoder
// instantiates it with a range encoder and an oracle that knows the mesh, the decoder with a
// range decoder and no oracle, so both sides run the very same predictions and contexts.
//
// Per component: a seed vertex (layer 0), then for every layer k the contours of layer k+1
// (count, lengths, closed flags: this fixes the vertex numbering), then the triangles of
// triangle layer k in three passes:
//   A pass  every contour edge (u,v) of layer k, in contour order: how many triangles stand
//           on it with their apex in layer k+1, and each apex as a step of the march pointer
//           along layer k+1 (the strips' march);
//   B pass  every contour edge of layer k+1: triangles with their apex in layer k, predicted
//           from the chords the A pass made (the apex shared by both ends of the edge);
//   fans    everything else (non-contour transversals, triangles inside one layer), with
//           references local to the two layers.
// Every triangle carries one orientation bit against its canonical winding, so winding
// survives on any surface, orientable or not.
#pragma once
#include "bytecoder.h"
#include "format.h"
#include "rc.h"
#include "strata/common.h"

namespace strata {

constexpr uint32_t kUnset = 0xFFFFFFFFu;

enum VertexFlag : uint8_t {
  kVfStart = 1,  // first vertex of a contour
  kVfNext = 2,   // edge (v, v+1) is a contour edge
  kVfClose = 4,  // edge (v, start of contour) is a contour edge (closed contour)
  kVfNextIn = 8,   // edge (v, v+1) already has a triangle inside the layer
};

struct ConnModels {
  UintModel components, layers, contours, contour_len[2];
  Prob closed[2];
  Prob cnt_one[2][3][3][2], cnt_zero[2][3][3][2];  // [pass][edge kind][prev count class][in-layer triangle on it]
  UintModel cnt_more[2];
  SintModel apex_a[6];      // A pass: first apex of an edge, by previous-delta class / edge kind
  SintModel apex_b[5];      // B pass: by prediction source / extra edge
  UintModel apex_same[2];   // further apexes on the same edge
  Prob flip[2][3];          // [pass][previous flip, or 2 on extra edges]
  UintModel loose_count, loose_m, loose_a;
  Prob loose_in_b[2];
  SintModel loose_b;
  SintModel rank_delta, lid_delta;
  Prob ext_zero[4][3], kkk_zero[2];
  UintModel ext_more, ext_delta[2], kkk_more, kkk_same;
  SintModel kkk_apex;
  Prob kkk_flip[2];
  void init() { prob_fill(*this); }
};

// Working memory of the traversal: per-vertex arrays of `vertex_count` entries and the
// triangle array (3 * triangle_count). The caller provides it (decoder: the workspace).
struct ConnWork {
  uint32_t vertex_count, triangle_count;
  uint8_t* vflag;
  uint32_t* first_a;  // for layer k+1 vertices: first layer-k chord partner seen
  uint32_t* last_a;   // ... and the last one
  uint32_t* tris;
  uint32_t tri_written;
  // Non-contour transversal edges (x, y), x < y, in CSR form over the vertices.
  uint32_t* ext_off;   // vertex_count + 1 entries
  uint32_t* ext_list;  // ext_cap entries
  uint32_t ext_cap, ext_count;
  // statistics (encoder reports)
  uint32_t n_components, n_layers, n_contours, n_strip_tris, n_fan_tris;
  const ConnModels* models;  // set by conn_code (for the encoder's cost trace)
  // Per vertex: the layer id of its contour in the input's layering (refinements compare them).
  uint32_t* layer_out;
  // Per contour rank (the input's traversal order): its first vertex, kUnset if absent. The
  // caller fills [0, n_ranks) with kUnset.
  uint32_t* starts;
  uint32_t n_ranks;
};

// Encoder / decoder adapters: the same call either writes `v` or reads it into `v`.
struct ConnEncCoder {
  static constexpr bool kEnc = true;
  RangeEncoder rc;
  // Optional cost trace (encoder statistics): called with the model and the range before.
  void (*trace)(void* ctx, const void* model, double bits) = nullptr;
  void* trace_ctx = nullptr;
  double cost = 0;
  // Optional recorder (the zstd profile): every symbol coded is also written in its byte form
  // (bytecoder.h), so that form holds exactly the symbols of the range-coded section.
  ByteEncoder* bytes = nullptr;
  template <class M>
  bool u(M& m, uint32_t& v) {
    double c0 = cost; put_uint(rc, m, v); if (trace) trace(trace_ctx, &m, cost - c0);
    if (bytes) bytes->u(v);
    return true;
  }
  template <class M>
  bool s(M& m, int32_t& v) {
    double c0 = cost; put_sint(rc, m, v); if (trace) trace(trace_ctx, &m, cost - c0);
    if (bytes) bytes->s(v);
    return true;
  }
  void b(Prob& p, int& bit) {
    double c0 = cost; rc.bit(p, bit); if (trace) trace(trace_ctx, &p, cost - c0);
    if (bytes) bytes->b(bit);
  }
  void direct(uint32_t v, int nbits) { rc.direct(v, nbits); if (bytes) bytes->direct(v, nbits); }
  bool exhausted() const { return false; }
};
struct ConnDecCoder {
  static constexpr bool kEnc = false;
  RangeDecoder rc;
  void init(const uint8_t* data, size_t n) { rc.init(data, n); }
  bool failed() const { return rc.overran(); }  // the section was malformed
  template <class M>
  bool u(M& m, uint32_t& v) { return get_uint(rc, m, &v); }
  template <class M>
  bool s(M& m, int32_t& v) { return get_sint(rc, m, &v); }
  void b(Prob& p, int& bit) { bit = rc.bit(p); }
  uint32_t direct(int nbits) { return rc.direct(nbits); }
  bool exhausted() const { return rc.overran(); }  // read well past the end of its section
};

// The decoder's oracle: knows nothing; the traversal never calls it when decoding.
struct NullOracle {
  uint32_t n_components() { return 0; }
  uint32_t n_layers(uint32_t) { return 0; }
  uint32_t n_contours(uint32_t, uint32_t) { return 0; }
  void contour(uint32_t, uint32_t, uint32_t, uint32_t*, int*) {}
  void contour_ids(uint32_t, uint32_t, uint32_t, uint32_t*, uint32_t*) {}
  uint32_t count(int, uint32_t, uint32_t) { return 0; }
  void item(int, uint32_t, uint32_t, uint32_t, uint32_t*, int*) {}
  uint32_t extra_count(uint32_t) { return 0; }
  uint32_t extra_item(uint32_t, uint32_t) { return 0; }
  uint32_t kkk_count(uint32_t, uint32_t) { return 0; }
  void kkk_item(uint32_t, uint32_t, uint32_t, uint32_t*, int*) {}
  uint32_t loose_count(uint32_t) { return 0; }
  void loose_item(uint32_t, uint32_t, uint32_t*, uint32_t*, uint32_t*) {}
};

namespace conn_detail {
static inline int delta_class(int32_t d) { return d < 0 ? 0 : d == 0 ? 1 : d == 1 ? 2 : 3; }
static inline int count_class(uint32_t c) { return c > 2 ? 2 : (int)c; }
}  // namespace conn_detail

// Codes one edge's triangles (pass 0: A edge, apex in layer k+1; pass 1: B edge, apex in
// layer k). [lo, hi) is the apex layer. Returns an error status or STRATA_OK.
template <class Coder, class Oracle>
strata_status conn_code_edge(Coder& c, Oracle& o, ConnModels& m, ConnWork& w, int pass, uint32_t u,
                             uint32_t v, int kind, uint32_t lo, uint32_t hi, uint32_t* prev_count,
                             int32_t* prev_delta, uint32_t* pointer, int* prev_flip, int has_in) {
  using namespace conn_detail;
  uint32_t n = Coder::kEnc ? o.count(pass, u, v) : 0;
  {
    int cc = count_class(*prev_count);
    int one = n == 1;
    c.b(m.cnt_one[pass][kind][cc][has_in], one);
    if (one) n = 1;
    else {
      int zero = n == 0;
      c.b(m.cnt_zero[pass][kind][cc][has_in], zero);
      if (zero) n = 0;
      else {
        uint32_t more = n - 2;
        if (!c.u(m.cnt_more[pass], more)) return STRATA_E_CORRUPT;
        if (!Coder::kEnc) {
          if (more > w.triangle_count - w.tri_written) return STRATA_E_CORRUPT;
          n = more + 2;
        }
      }
    }
  }
  if (kind != 2) *prev_count = n;
  if (n > w.triangle_count - w.tri_written) return STRATA_E_CORRUPT;
  uint32_t prev_apex = 0;
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t apex = 0;
    int flip = 0;
    if (Coder::kEnc) o.item(pass, u, v, i, &apex, &flip);
    if (i == 0) {
      uint32_t pred;
      SintModel* sm;
      if (pass == 0) {
        pred = *pointer;
        sm = &m.apex_a[kind ? 3 + kind : delta_class(*prev_delta)];
      } else {
        uint32_t la = w.last_a[u], fa = w.first_a[v];
        int src;
        if (la != kUnset) { pred = la; src = (fa == la) ? 0 : 1; }
        else if (fa != kUnset) { pred = fa; src = 2; }
        else { pred = *pointer; src = 3; }
        sm = &m.apex_b[kind == 2 ? 4 : src];
      }
      int32_t d = (int32_t)(apex - pred);
      if (!c.s(*sm, d)) return STRATA_E_CORRUPT;
      if (!Coder::kEnc) apex = pred + (uint32_t)d;
      if (kind != 2) *prev_delta = d;
    } else {
      uint32_t d = apex - prev_apex;
      if (!c.u(m.apex_same[pass], d)) return STRATA_E_CORRUPT;
      if (!Coder::kEnc) apex = prev_apex + d;
    }
    if (apex < lo || apex >= hi) return STRATA_E_CORRUPT;  // also catches wrap-around
    c.b(m.flip[pass][kind == 2 ? 2 : *prev_flip], flip);
    if (kind != 2) *prev_flip = flip;
    prev_apex = apex;
    uint32_t* t = w.tris + 3 * (size_t)w.tri_written++;
    // Canonical windings: A edge (u, v, apex); B edge (v, u, apex). See FORMAT.md.
    int rev = (pass == 0) ? flip : !flip;
    t[0] = rev ? v : u;
    t[1] = rev ? u : v;
    t[2] = apex;
    if (pass == 0) {
      if (w.first_a[apex] == kUnset) w.first_a[apex] = u;
      w.last_a[apex] = v;
    }
  }
  if (n && kind != 2) *pointer = prev_apex;
  if (pass == 1 && n) {
    // A fan of B-edge triangles around one layer-k vertex: the next edge predicts the same apex.
    if (w.last_a[v] == kUnset) w.last_a[v] = prev_apex;
    if (w.first_a[v] == kUnset) w.first_a[v] = prev_apex;
  }
  return STRATA_OK;
}


// Where the traversal is: conn_code_k pauses when its work budget runs out and the next call,
// with the same coder, work arrays and cursor, goes on from there.
struct ConnCursor {
  uint32_t stage;  // kConn*
  uint32_t ncomp, comp, next_vertex, prev_rank, max_lid;
  uint32_t a_lo, a_hi, lid_a, nl, k;  // the component's layer k: [a_lo, a_hi)
  uint32_t b_lo, b_hi, lid_b;         // layer k+1, as its contours come
  uint32_t nc, i, lid_prev;           // the contours of layer k+1, then the fans (nc: their count)
  uint32_t x, sub, start, before;     // the extra edges' and the passes' vertex, its edge, its contour's start
  uint32_t prev_count, pointer, prev_n, prev_m, prev_b;  // the passes', extras' and fans' contexts
  int32_t prev_delta;
  int prev_flip;
  void init() { stage = 0; }
};

enum : uint32_t {
  kConnStart = 0,      // before the component count
  kConnComponent = 1,  // before component comp (its seed and layer count)
  kConnLayer = 2,      // before layer k (its contour count)
  kConnContours = 3,   // contour i of layer k+1
  kConnExtras = 4,     // the extra edges of vertex x of layer k+1
  kConnPassA = 5,      // the A pass at vertex x's edge sub
  kConnPassB = 6,      // the B pass at vertex x's edge sub
  kConnFans = 7,       // before the fan count
  kConnFan = 8,        // fan triangle i
};

// A budget unit, at a pause point: kSuspended (the caller comes back to this point) or
// STRATA_OK.
static inline strata_status conn_unit(uint64_t* budget) {
  if (*budget == 0) return kSuspended;
  --*budget;
  return STRATA_OK;
}
// Work done between two pause points (triangles, contour vertices): charged, without pausing.
static inline void conn_charge(uint64_t* budget, uint64_t n) { *budget = *budget > n ? *budget - n : 0; }

// The start of a pass over the layer from vertex x: its contexts, and the triangles so far.
static inline void conn_pass_begin(ConnCursor& K, const ConnWork& w, uint32_t x, uint32_t pointer) {
  K.x = K.start = x;
  K.sub = 0;
  K.prev_count = 1;
  K.pointer = pointer;
  K.prev_delta = 1;
  K.prev_flip = 0;
  K.before = w.tri_written;
}

// One pass over the contour edges of the layer [lo, hi), in order, from the cursor's vertex x
// and edge sub (0: (x, x+1), 1: the closing edge (x, start), 2 + j: x's extra edge j): each
// edge's triangles with their apex in [alo, ahi) (conn_code_edge; kind 1 for the first edge of
// a contour, 2 for an extra edge, else 0). A unit per edge, and one per triangle.
template <class Coder, class Oracle>
strata_status conn_code_pass(Coder& c, Oracle& o, ConnModels& m, ConnWork& w, ConnCursor& K, int pass, uint32_t hi,
                             uint32_t alo, uint32_t ahi, uint64_t* budget) {
  for (; K.x < hi; ++K.x, K.sub = 0) {
    const uint32_t x = K.x;
    const uint8_t f = w.vflag[x];
    if (K.sub == 0 && (f & kVfStart)) K.start = x;
    const uint32_t e0 = w.ext_off[x], ne = w.ext_off[x + 1] - e0;
    for (; K.sub < 2 + ne; ++K.sub) {
      uint32_t v;
      int kind = 0, in = 0;
      if (K.sub == 0) {
        if (!(f & kVfNext)) continue;
        v = x + 1;
        kind = x == K.start;
        in = (f & kVfNextIn) ? 1 : 0;
      } else if (K.sub == 1) {
        if (!(f & kVfClose)) continue;
        v = K.start;
      } else {
        v = w.ext_list[e0 + K.sub - 2];
        kind = 2;
      }
      strata_status s = conn_unit(budget);
      if (s != STRATA_OK) return s;
      const uint32_t t0 = w.tri_written;
      s = conn_code_edge(c, o, m, w, pass, x, v, kind, alo, ahi, &K.prev_count, &K.prev_delta, &K.pointer, &K.prev_flip, in);
      if (s != STRATA_OK) return s;
      conn_charge(budget, w.tri_written - t0);
    }
  }
  return STRATA_OK;
}

// Marks the contour edge {p, q}, if it is an edge (v, v+1), as carrying a triangle inside the
// layer: context for the passes, computed identically on both sides in O(1). (Closing edges
// are not marked: finding their contour's start would cost a walk.)
static inline void conn_mark_in_layer(ConnWork& w, uint32_t p, uint32_t q) {
  uint32_t a = p < q ? p : q, b = p < q ? q : p;
  if (b == a + 1 && (w.vflag[a] & kVfNext)) w.vflag[a] |= kVfNextIn;
}


// The non-contour transversal edges of vertex x of the layer [lo, hi) and the triangles inside
// the layer that stand on them (apex in the same layer; canonical winding (x, y, apex)).
template <class Coder, class Oracle>
strata_status conn_code_extras(Coder& c, Oracle& o, ConnModels& m, ConnWork& w, ConnCursor& K, uint32_t x, uint32_t lo,
                               uint32_t hi) {
  w.ext_off[x] = w.ext_count;
  uint32_t n = Coder::kEnc ? o.extra_count(x) : 0;
  int zero = n == 0;
  int shape = ((w.vflag[x] & kVfStart) ? 1 : 0) | ((w.vflag[x] & kVfNext) ? 2 : 0);
  c.b(m.ext_zero[shape][K.prev_n > 2 ? 2 : K.prev_n], zero);
  if (zero) n = 0;
  else {
    uint32_t nm1 = n - 1;
    if (!c.u(m.ext_more, nm1)) return STRATA_E_CORRUPT;
    if (nm1 >= w.ext_cap - w.ext_count) return STRATA_E_CORRUPT;
    n = nm1 + 1;
  }
  if (n > w.ext_cap - w.ext_count) return STRATA_E_CORRUPT;
  K.prev_n = n;
  uint32_t prev_y = x;
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t y = Coder::kEnc ? o.extra_item(x, i) : 0;
    uint32_t d = y - prev_y - 1;
    if (!c.u(m.ext_delta[i == 0], d)) return STRATA_E_CORRUPT;
    if (!Coder::kEnc) y = prev_y + 1 + d;
    if (y <= prev_y || y >= hi) return STRATA_E_CORRUPT;
    prev_y = y;
    w.ext_list[w.ext_count++] = y;
    // Triangles (x, y, z) with z in the same layer.
    uint32_t k = Coder::kEnc ? o.kkk_count(x, y) : 0;
    int kz = k == 0;
    c.b(m.kkk_zero[y == x + 2], kz);
    if (kz) k = 0;
    else {
      uint32_t km1 = k - 1;
      if (!c.u(m.kkk_more, km1)) return STRATA_E_CORRUPT;
      if (km1 >= w.triangle_count - w.tri_written) return STRATA_E_CORRUPT;
      k = km1 + 1;
    }
    if (k > w.triangle_count - w.tri_written) return STRATA_E_CORRUPT;
    uint32_t prev_z = 0;
    for (uint32_t j = 0; j < k; ++j) {
      uint32_t z = 0;
      int flip = 0;
      if (Coder::kEnc) o.kkk_item(x, y, j, &z, &flip);
      if (j == 0) {
        int32_t dz = (int32_t)(z - (x + 1));
        if (!c.s(m.kkk_apex, dz)) return STRATA_E_CORRUPT;
        if (!Coder::kEnc) z = x + 1 + (uint32_t)dz;
      } else {
        uint32_t dz = z - prev_z;
        if (!c.u(m.kkk_same, dz)) return STRATA_E_CORRUPT;
        if (!Coder::kEnc) z = prev_z + dz;
      }
      if (z < lo || z >= hi || z == x || z == y) return STRATA_E_CORRUPT;
      prev_z = z;
      c.b(m.kkk_flip[K.prev_flip], flip);
      K.prev_flip = flip;
      uint32_t* t = w.tris + 3 * (size_t)w.tri_written++;
      t[0] = flip ? y : x;
      t[1] = flip ? x : y;
      t[2] = z;
      w.n_fan_tris++;
      conn_mark_in_layer(w, x, z);
      conn_mark_in_layer(w, y, z);
    }
  }
  return STRATA_OK;
}

// A contour's rank and layer id, predicted: the next rank, and the layer id of the previous
// contour of the same layer (or of the first contour of the layer below, plus one).
template <class Coder, class Oracle>
strata_status conn_code_ids(Coder& c, Oracle& o, ConnModels& m, ConnWork& w, uint32_t comp, uint32_t k, uint32_t i,
                            uint32_t first, uint32_t len, uint32_t* prev_rank, uint32_t expect_lid, uint32_t* lid) {
  uint32_t rank = 0;
  if (Coder::kEnc) o.contour_ids(comp, k, i, &rank, lid);
  int32_t dr = (int32_t)(rank - (*prev_rank + 1));
  if (!c.s(m.rank_delta, dr)) return STRATA_E_CORRUPT;
  rank = *prev_rank + 1 + (uint32_t)dr;
  int32_t dl = (int32_t)(*lid - expect_lid);
  if (!c.s(m.lid_delta, dl)) return STRATA_E_CORRUPT;
  *lid = expect_lid + (uint32_t)dl;
  if (rank >= w.n_ranks || w.starts[rank] != kUnset) return STRATA_E_CORRUPT;
  w.starts[rank] = first;
  *prev_rank = rank;
  if (w.layer_out)
    for (uint32_t j = 0; j < len; ++j) w.layer_out[first + j] = *lid;
  return STRATA_OK;
}


// A fan triangle of triangle layer k (a_lo..a_hi, b_lo..b_hi): (m, x, y) with m the smallest
// index (always in layer k) and the winding kept by the cyclic order.
template <class Coder, class Oracle>
strata_status conn_code_fan(Coder& c, Oracle& o, ConnModels& m, ConnWork& w, ConnCursor& K, uint32_t i) {
  uint32_t tv[3] = {0, 0, 0};
  if (Coder::kEnc) o.loose_item(K.a_lo, i, &tv[0], &tv[1], &tv[2]);
  uint32_t dm = tv[0] - K.prev_m;
  if (!c.u(m.loose_m, dm)) return STRATA_E_CORRUPT;
  if (!Coder::kEnc) tv[0] = K.prev_m + dm;
  if (tv[0] < K.prev_m || tv[0] >= K.a_hi) return STRATA_E_CORRUPT;
  K.prev_m = tv[0];
  for (int j = 1; j < 3; ++j) {
    int in_b = tv[j] >= K.b_lo;
    c.b(m.loose_in_b[j - 1], in_b);
    if (in_b) {
      if (K.b_hi == K.b_lo) return STRATA_E_CORRUPT;
      int32_t d = (int32_t)(tv[j] - K.prev_b);
      if (!c.s(m.loose_b, d)) return STRATA_E_CORRUPT;
      if (!Coder::kEnc) tv[j] = K.prev_b + (uint32_t)d;
      if (tv[j] < K.b_lo || tv[j] >= K.b_hi) return STRATA_E_CORRUPT;
      K.prev_b = tv[j];
    } else {
      uint32_t d = tv[j] - tv[0] - 1;
      if (!c.u(m.loose_a, d)) return STRATA_E_CORRUPT;
      if (!Coder::kEnc) tv[j] = tv[0] + 1 + d;
      if (tv[j] <= tv[0] || tv[j] >= K.a_hi) return STRATA_E_CORRUPT;
    }
  }
  if (tv[1] == tv[2]) return STRATA_E_CORRUPT;
  uint32_t* t = w.tris + 3 * (size_t)w.tri_written++;
  t[0] = tv[0]; t[1] = tv[1]; t[2] = tv[2];
  return STRATA_OK;
}

// The whole traversal, resumable (kSuspended, format.h): it pauses before a component, a
// layer, a contour, a vertex's extra edges, a pass's edge and a fan triangle, each a unit of
// *budget (and charges a unit per triangle and per 256 contour vertices), and the next call,
// with the same coder, work arrays, models and cursor (K.init() before the first), goes on
// from there. m: the models' storage, the caller's (the decoder's workspace: 17 KB that a
// small part's stack need not hold); the first call sets it up.
template <class Coder, class Oracle>
strata_status conn_code_at(Coder& c, Oracle& o, ConnWork& w, ConnModels& m, ConnCursor& K, uint64_t* budget) {
  const uint32_t V = w.vertex_count;
  strata_status s = STRATA_OK;
  if (K.stage == kConnStart) {
    m.init();
    w.models = &m;
    w.tri_written = 0;
    w.ext_count = 0;
    w.n_components = w.n_layers = w.n_contours = w.n_strip_tris = w.n_fan_tris = 0;
    uint32_t ncomp = Coder::kEnc ? o.n_components() - 1 : 0;
    if (!c.u(m.components, ncomp)) return STRATA_E_CORRUPT;
    if (ncomp >= V / 3 + 1) return STRATA_E_CORRUPT;  // every component has >= 3 vertices
    K.ncomp = w.n_components = ncomp + 1;
    K.comp = K.next_vertex = K.max_lid = 0;
    K.prev_rank = kUnset;
    K.stage = kConnComponent;
  }
  for (; K.comp < K.ncomp; ++K.comp, K.stage = kConnComponent) {
    const uint32_t comp = K.comp;
    if (K.stage == kConnComponent) {
      if ((s = conn_unit(budget)) != STRATA_OK) return s;
      if (K.next_vertex >= V) return STRATA_E_CORRUPT;
      K.a_lo = K.next_vertex;  // layer 0: the seed
      K.a_hi = K.a_lo + 1;
      w.vflag[K.a_lo] = kVfStart;
      w.first_a[K.a_lo] = w.last_a[K.a_lo] = kUnset;
      w.ext_off[K.a_lo] = w.ext_off[K.a_hi] = w.ext_count;
      K.lid_a = 0;  // layer id of the first contour of the current layer
      s = conn_code_ids(c, o, m, w, comp, 0, 0, K.a_lo, 1, &K.prev_rank, comp ? K.max_lid + 2 : 0, &K.lid_a);
      if (s != STRATA_OK) return s;
      if (K.lid_a > K.max_lid) K.max_lid = K.lid_a;
      K.next_vertex = K.a_hi;
      w.n_contours++;
      uint32_t nl = Coder::kEnc ? o.n_layers(comp) - 1 : 0;
      if (!c.u(m.layers, nl)) return STRATA_E_CORRUPT;
      if (nl > V - K.next_vertex) return STRATA_E_CORRUPT;
      K.nl = nl + 1;
      w.n_layers += K.nl;
      K.k = 0;
      K.stage = kConnLayer;
    }
    for (; K.k < K.nl; ++K.k, K.stage = kConnLayer) {
      const uint32_t k = K.k;
      if (K.stage == kConnLayer) {
        if ((s = conn_unit(budget)) != STRATA_OK) return s;
        if (c.exhausted()) return STRATA_E_CORRUPT;  // a section read past its end, before it costs more
        K.b_lo = K.b_hi = K.next_vertex;
        K.lid_b = 0;
        K.stage = kConnPassA;
        if (k + 1 < K.nl) {  // the contours of layer k+1
          uint32_t nc = Coder::kEnc ? o.n_contours(comp, k + 1) - 1 : 0;
          if (!c.u(m.contours, nc)) return STRATA_E_CORRUPT;
          if (nc >= V - K.next_vertex) return STRATA_E_CORRUPT;
          K.nc = nc + 1;
          w.n_contours += K.nc;
          K.i = K.lid_prev = 0;
          K.stage = kConnContours;
        }
        K.prev_n = 0;
        K.prev_flip = 0;
        if (K.stage == kConnPassA) conn_pass_begin(K, w, K.a_lo, K.b_lo);
      }
      if (K.stage == kConnContours) {
        for (; K.i < K.nc; ++K.i) {
          const uint32_t i = K.i;
          if ((s = conn_unit(budget)) != STRATA_OK) return s;
          uint32_t len = 0;
          int closed = 0;
          if (Coder::kEnc) o.contour(comp, k + 1, i, &len, &closed);
          uint32_t lm1 = len - 1;
          if (!c.u(m.contour_len[i == 0], lm1)) return STRATA_E_CORRUPT;
          if (lm1 >= V - K.b_hi) return STRATA_E_CORRUPT;
          len = lm1 + 1;
          if (len >= 3) c.b(m.closed[0], closed);
          else closed = 0;
          const uint32_t b_hi = K.b_hi;
          for (uint32_t j = 0; j < len; ++j) {
            uint32_t x = b_hi + j;
            w.vflag[x] = (uint8_t)((j == 0 ? kVfStart : 0) | (j + 1 < len ? kVfNext : 0) |
                                   (closed && j + 1 == len ? kVfClose : 0));
            w.first_a[x] = w.last_a[x] = kUnset;
          }
          uint32_t lid = 0;
          s = conn_code_ids(c, o, m, w, comp, k + 1, i, b_hi, len, &K.prev_rank, i == 0 ? K.lid_a + 1 : K.lid_prev, &lid);
          if (s != STRATA_OK) return s;
          if (i == 0) K.lid_b = lid;
          K.lid_prev = lid;
          if (lid > K.max_lid) K.max_lid = lid;
          K.b_hi = b_hi + len;
          conn_charge(budget, len >> 8);
        }
        K.next_vertex = K.b_hi;
        K.x = K.b_lo;
        K.stage = kConnExtras;
      }
      if (K.stage == kConnExtras) {
        for (; K.x < K.b_hi; ++K.x) {
          if ((s = conn_unit(budget)) != STRATA_OK) return s;
          const uint32_t t0 = w.tri_written;
          s = conn_code_extras(c, o, m, w, K, K.x, K.b_lo, K.b_hi);
          if (s != STRATA_OK) return s;
          conn_charge(budget, w.tri_written - t0);
        }
        w.ext_off[K.b_hi] = w.ext_count;
        conn_pass_begin(K, w, K.a_lo, K.b_lo);
        K.stage = kConnPassA;
      }
      if (K.stage == kConnPassA) {
        // A pass: triangles on the contour edges of layer k with apex in layer k+1. (Without a
        // layer k+1, the last layer, none: the fans.)
        if (K.b_hi > K.b_lo && (s = conn_code_pass(c, o, m, w, K, 0, K.a_hi, K.b_lo, K.b_hi, budget)) != STRATA_OK)
          return s;
        const uint32_t before = K.before;
        conn_pass_begin(K, w, K.b_lo, K.a_lo);
        K.before = before;
        K.stage = kConnPassB;
      }
      if (K.stage == kConnPassB) {
        // B pass: triangles on the contour edges of layer k+1 with apex in layer k.
        if (K.b_hi > K.b_lo && (s = conn_code_pass(c, o, m, w, K, 1, K.b_hi, K.a_lo, K.a_hi, budget)) != STRATA_OK)
          return s;
        w.n_strip_tris += w.tri_written - K.before;
        K.stage = kConnFans;
      }
      if (K.stage == kConnFans) {
        // Fans: the remaining triangles of triangle layer k.
        uint32_t nloose = Coder::kEnc ? o.loose_count(K.a_lo) : 0;
        if (!c.u(m.loose_count, nloose)) return STRATA_E_CORRUPT;
        if (nloose > w.triangle_count - w.tri_written) return STRATA_E_CORRUPT;
        K.nc = nloose;
        K.i = 0;
        K.prev_m = K.a_lo;
        K.prev_b = K.b_lo;
        w.n_fan_tris += nloose;
        K.stage = kConnFan;
      }
      for (; K.i < K.nc; ++K.i) {
        if ((s = conn_unit(budget)) != STRATA_OK) return s;
        if ((s = conn_code_fan(c, o, m, w, K, K.i)) != STRATA_OK) return s;
      }
      K.a_lo = K.b_lo;
      K.a_hi = K.b_hi;
      K.lid_a = K.lid_b;
    }
  }
  if (K.next_vertex != V || w.tri_written != w.triangle_count || w.ext_count != w.ext_cap) return STRATA_E_CORRUPT;
  return STRATA_OK;
}

template <class Coder, class Oracle>
strata_status conn_code_k(Coder& c, Oracle& o, ConnWork& w, ConnModels& m, ConnCursor& K, uint64_t* budget) {
  ConnCursor k = K;  // (a local: its fields can stay in registers)
  const strata_status s = conn_code_at(c, o, w, m, k, budget);
  K = k;
  return s;
}

// The whole traversal in one call (the encoder's).
template <class Coder, class Oracle>
strata_status conn_code(Coder& c, Oracle& o, ConnWork& w, ConnModels& m) {
  ConnCursor K;
  K.init();
  uint64_t budget = kUnlimited;
  return conn_code_k(c, o, w, m, K, &budget);
}

}  // namespace strata
