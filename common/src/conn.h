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

// Runs `fn(u, v, kind, has_in)` over the contour edges of the layer [lo, hi), in order; kind is 1 for
// the first edge of a contour, 2 for an extra (non-contour) edge, else 0.
template <class Fn>
strata_status conn_for_edges(const ConnWork& w, uint32_t lo, uint32_t hi, Fn fn) {
  uint32_t start = lo;
  for (uint32_t x = lo; x < hi; ++x) {
    uint8_t f = w.vflag[x];
    if (f & kVfStart) start = x;
    if (f & kVfNext) {
      strata_status s = fn(x, x + 1, x == start, (f & kVfNextIn) ? 1 : 0);
      if (s != STRATA_OK) return s;
    }
    if (f & kVfClose) {
      strata_status s = fn(x, start, 0, 0);
      if (s != STRATA_OK) return s;
    }
    for (uint32_t e = w.ext_off[x]; e < w.ext_off[x + 1]; ++e) {
      strata_status s = fn(x, w.ext_list[e], 2, 0);
      if (s != STRATA_OK) return s;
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

// The non-contour transversal edges of the layer [lo, hi) and the triangles inside the layer
// that stand on them (apex in the same layer; canonical winding (x, y, apex)).
template <class Coder, class Oracle>
strata_status conn_code_extras(Coder& c, Oracle& o, ConnModels& m, ConnWork& w, uint32_t lo, uint32_t hi) {
  uint32_t prev_n = 0;
  int prev_flip = 0;
  for (uint32_t x = lo; x < hi; ++x) {
    w.ext_off[x] = w.ext_count;
    uint32_t n = Coder::kEnc ? o.extra_count(x) : 0;
    int zero = n == 0;
    int shape = ((w.vflag[x] & kVfStart) ? 1 : 0) | ((w.vflag[x] & kVfNext) ? 2 : 0);
    c.b(m.ext_zero[shape][prev_n > 2 ? 2 : prev_n], zero);
    if (zero) n = 0;
    else {
      uint32_t nm1 = n - 1;
      if (!c.u(m.ext_more, nm1)) return STRATA_E_CORRUPT;
      if (nm1 >= w.ext_cap - w.ext_count) return STRATA_E_CORRUPT;
      n = nm1 + 1;
    }
    if (n > w.ext_cap - w.ext_count) return STRATA_E_CORRUPT;
    prev_n = n;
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
        c.b(m.kkk_flip[prev_flip], flip);
        prev_flip = flip;
        uint32_t* t = w.tris + 3 * (size_t)w.tri_written++;
        t[0] = flip ? y : x;
        t[1] = flip ? x : y;
        t[2] = z;
        w.n_fan_tris++;
        conn_mark_in_layer(w, x, z);
        conn_mark_in_layer(w, y, z);
      }
    }
  }
  w.ext_off[hi] = w.ext_count;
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

// m: the models' storage, the caller's (the decoder's workspace: 17 KB that a small part's
// stack need not hold); conn_code sets it up.
template <class Coder, class Oracle>
strata_status conn_code(Coder& c, Oracle& o, ConnWork& w, ConnModels& m) {
  m.init();
  w.models = &m;
  const uint32_t V = w.vertex_count;
  w.tri_written = 0;
  w.ext_count = 0;
  w.n_components = w.n_layers = w.n_contours = w.n_strip_tris = w.n_fan_tris = 0;
  uint32_t ncomp = Coder::kEnc ? o.n_components() - 1 : 0;
  if (!c.u(m.components, ncomp)) return STRATA_E_CORRUPT;
  if (ncomp >= V / 3 + 1) return STRATA_E_CORRUPT;  // every component has >= 3 vertices
  ncomp += 1;
  w.n_components = ncomp;
  uint32_t next_vertex = 0, prev_rank = kUnset, max_lid = 0;
  for (uint32_t comp = 0; comp < ncomp; ++comp) {
    if (next_vertex >= V) return STRATA_E_CORRUPT;
    uint32_t a_lo = next_vertex, a_hi = next_vertex + 1;  // layer 0: the seed
    w.vflag[a_lo] = kVfStart;
    w.first_a[a_lo] = w.last_a[a_lo] = kUnset;
    w.ext_off[a_lo] = w.ext_off[a_hi] = w.ext_count;
    uint32_t lid_a = 0;  // layer id of the first contour of the current layer
    {
      strata_status s = conn_code_ids(c, o, m, w, comp, 0, 0, a_lo, 1, &prev_rank, comp ? max_lid + 2 : 0, &lid_a);
      if (s != STRATA_OK) return s;
      if (lid_a > max_lid) max_lid = lid_a;
    }
    next_vertex = a_hi;
    w.n_contours++;
    uint32_t nl = Coder::kEnc ? o.n_layers(comp) - 1 : 0;
    if (!c.u(m.layers, nl)) return STRATA_E_CORRUPT;
    if (nl > V - next_vertex) return STRATA_E_CORRUPT;
    nl += 1;
    w.n_layers += nl;
    for (uint32_t k = 0; k < nl; ++k) {
      // Contours of layer k+1.
      uint32_t b_lo = next_vertex, b_hi = next_vertex, lid_b = 0;
      if (k + 1 < nl) {
        uint32_t nc = Coder::kEnc ? o.n_contours(comp, k + 1) - 1 : 0;
        if (!c.u(m.contours, nc)) return STRATA_E_CORRUPT;
        if (nc >= V - next_vertex) return STRATA_E_CORRUPT;
        nc += 1;
        w.n_contours += nc;
        uint32_t lid_prev = 0;
        for (uint32_t i = 0; i < nc; ++i) {
          uint32_t len = 0;
          int closed = 0;
          if (Coder::kEnc) o.contour(comp, k + 1, i, &len, &closed);
          uint32_t lm1 = len - 1;
          if (!c.u(m.contour_len[i == 0], lm1)) return STRATA_E_CORRUPT;
          if (lm1 >= V - b_hi) return STRATA_E_CORRUPT;
          len = lm1 + 1;
          if (len >= 3) c.b(m.closed[0], closed);
          else closed = 0;
          for (uint32_t j = 0; j < len; ++j) {
            uint32_t x = b_hi + j;
            w.vflag[x] = (uint8_t)((j == 0 ? kVfStart : 0) | (j + 1 < len ? kVfNext : 0) |
                                   (closed && j + 1 == len ? kVfClose : 0));
            w.first_a[x] = w.last_a[x] = kUnset;
          }
          uint32_t lid = 0;
          strata_status s = conn_code_ids(c, o, m, w, comp, k + 1, i, b_hi, len, &prev_rank,
                                          i == 0 ? lid_a + 1 : lid_prev, &lid);
          if (s != STRATA_OK) return s;
          if (i == 0) lid_b = lid;
          lid_prev = lid;
          if (lid > max_lid) max_lid = lid;
          b_hi += len;
        }
        next_vertex = b_hi;
        strata_status s = conn_code_extras(c, o, m, w, b_lo, b_hi);
        if (s != STRATA_OK) return s;
      }
      uint32_t before = w.tri_written;
      // A pass: triangles on the contour edges of layer k with apex in layer k+1.
      if (b_hi > b_lo) {
        uint32_t prev_count = 1, pointer = b_lo;
        int32_t prev_delta = 1;
        int prev_flip = 0;
        strata_status s = conn_for_edges(w, a_lo, a_hi, [&](uint32_t u, uint32_t v, int first, int in) {
          return conn_code_edge(c, o, m, w, 0, u, v, first, b_lo, b_hi, &prev_count, &prev_delta,
                                &pointer, &prev_flip, in);
        });
        if (s != STRATA_OK) return s;
        // B pass: triangles on the contour edges of layer k+1 with apex in layer k.
        prev_count = 1;
        pointer = a_lo;
        prev_delta = 1;
        prev_flip = 0;
        s = conn_for_edges(w, b_lo, b_hi, [&](uint32_t u, uint32_t v, int first, int in) {
          return conn_code_edge(c, o, m, w, 1, u, v, first, a_lo, a_hi, &prev_count, &prev_delta,
                                &pointer, &prev_flip, in);
        });
        if (s != STRATA_OK) return s;
      }
      w.n_strip_tris += w.tri_written - before;
      // Fans: the remaining triangles of triangle layer k, as (m, x, y) with m the smallest
      // index (always in layer k) and the winding kept by the cyclic order.
      uint32_t nloose = Coder::kEnc ? o.loose_count(a_lo) : 0;
      if (!c.u(m.loose_count, nloose)) return STRATA_E_CORRUPT;
      if (nloose > w.triangle_count - w.tri_written) return STRATA_E_CORRUPT;
      uint32_t prev_m = a_lo;
      uint32_t prev_b = b_lo;
      for (uint32_t i = 0; i < nloose; ++i) {
        uint32_t tv[3] = {0, 0, 0};
        if (Coder::kEnc) o.loose_item(a_lo, i, &tv[0], &tv[1], &tv[2]);
        uint32_t dm = tv[0] - prev_m;
        if (!c.u(m.loose_m, dm)) return STRATA_E_CORRUPT;
        if (!Coder::kEnc) tv[0] = prev_m + dm;
        if (tv[0] < prev_m || tv[0] >= a_hi) return STRATA_E_CORRUPT;
        prev_m = tv[0];
        for (int j = 1; j < 3; ++j) {
          int in_b = tv[j] >= b_lo;
          c.b(m.loose_in_b[j - 1], in_b);
          if (in_b) {
            if (b_hi == b_lo) return STRATA_E_CORRUPT;
            int32_t d = (int32_t)(tv[j] - prev_b);
            if (!c.s(m.loose_b, d)) return STRATA_E_CORRUPT;
            if (!Coder::kEnc) tv[j] = prev_b + (uint32_t)d;
            if (tv[j] < b_lo || tv[j] >= b_hi) return STRATA_E_CORRUPT;
            prev_b = tv[j];
          } else {
            uint32_t d = tv[j] - tv[0] - 1;
            if (!c.u(m.loose_a, d)) return STRATA_E_CORRUPT;
            if (!Coder::kEnc) tv[j] = tv[0] + 1 + d;
            if (tv[j] <= tv[0] || tv[j] >= a_hi) return STRATA_E_CORRUPT;
          }
        }
        if (tv[1] == tv[2]) return STRATA_E_CORRUPT;
        uint32_t* t = w.tris + 3 * (size_t)w.tri_written++;
        t[0] = tv[0]; t[1] = tv[1]; t[2] = tv[2];
      }
      w.n_fan_tris += nloose;
      a_lo = b_lo;
      a_hi = b_hi;
      lid_a = lid_b;
    }
  }
  if (next_vertex != V || w.tri_written != w.triangle_count || w.ext_count != w.ext_cap) return STRATA_E_CORRUPT;
  return STRATA_OK;
}

}  // namespace strata
