// One level of detail: the records of one intra-layer simplification round, coded and applied
// (the models of every level live in the decoder's workspace from the first level to the last)
// in the paper's order (layer by layer, contour by contour, along each contour from its
// start). Written once as a template over the coder: the decoder reads and refines; the
// encoder runs the very same code on its own copy of the decoder's mesh, answering from an
// oracle, so the stream is verified as it is written.
#pragma once
#include "format.h"
#include "geom.h"
#include "refine.h"

namespace strata {

// Header bit 13 (kFlagPrimedResiduals): trains a residual model as if it had coded 64 residuals
// R: the model of the position residuals, SintModel (the encoder's mirror) or the bounded
// ResidualModel (the decoder's; LevelStateT below).
template <class R>
struct LevelModelsT {
  Prob removed[2][2];      // [previous bit][first edge of the contour]
  // by the class of the other side's count / previous; counts above kMaxIntraFan = 64 are
  // refused (intra_apply), so only lengths below 7 matter (values up to 126)
  UintModelN<7> n_prev[3], n_next[3];
  // Header bit 12: by the classes of u's and w's neighbours below the layer (n_prev) and above
  // it (n_next), lv_sides
  UintModelN<7> n_prev_sides[4][4], n_next_sides[4][4];
  Prob dent[2];                    // an empty side is a dent triangle [previous side empty]
  R res[3][8][4];  // [axis][scale of the split edge][previous magnitude class]
  void init() { prob_fill(*this); }
  // Header bit 12: the count contexts' models start as if each had coded its typical count
  // 64 times (2 when w's class is 2 or 3, else 1): 24 to 86 bytes less per corpus stream
  // (tripod's, 44 triangles, 2) than starting at one half.
  void prime_counts() {
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 64; ++k) {
          train_uint(n_prev_sides[i][j], j <= 1 ? 1u : 2u);
          train_uint(n_next_sides[i][j], j <= 1 ? 1u : 2u);
        }
  }
  // Header bit 13: each residual model res[k][s][p] starts as if it had coded 64 residuals
  // spread like the corpus's in that context (prime_exponential, m = S[s] * P[p] / 4, the
  // context's typical magnitude in sixteenths of a grid step: slot 2, the axis across the
  // star's plane, has smaller residuals than the two along it, and both grow with the split
  // edge's scale s and the previous magnitude class p). 9 to 210 bytes less per corpus
  // stream, most on the small ones (mobius: 3.6%).
  void prime_residuals() {
    static const uint16_t kS[2][8] = {{16, 16, 21, 32, 48, 80, 128, 320}, {11, 13, 13, 14, 16, 18, 29, 128}};
    static const uint8_t kP[2][4] = {{4, 4, 5, 12}, {4, 5, 14, 48}};
    for (int k = 0; k < 3; k += 2)  // slot 1 primes as slot 0 does: a copy
      for (int s = 0; s < 8; ++s)
        for (int p = 0; p < 4; ++p) {
          const int c = k == 2 ? 1 : 0;
          prime_exponential(res[k][s][p], (uint32_t)kS[c][s] * kP[c][p] / 4);
        }
    STRATA_MEMCPY(&res[1], &res[0], sizeof res[0]);
  }
};
using LevelModels = LevelModelsT<SintModel>;

struct NullLevelOracle {
  int removed_after(uint32_t, uint32_t*, uint32_t*, int*) { return 0; }
  void inserted(uint32_t, uint32_t) {}
  void position(uint32_t, uint16_t*) {}
};

static inline int lv_class(uint32_t n) { return n < 2 ? 0 : n < 4 ? 1 : 2; }

// Header bit 12 (kFlagCountContexts): how many neighbours vertex x has below its layer and
// above it, in classes 0..3 of (corners + 1) / 2, where each of x's triangles counts its two
// other vertices (an edge of an inner vertex of a manifold is in two triangles). The fixed
// rule of Figure 7 gives u = vL the first half of the removed vertex's previous-layer
// neighbours and w = vR the second, so their counts tell much of n_prev and n_next: on the
// corpus these contexts take 12 to 23% off the counts' bits (bunny00: 2% of the stream).
// Each corner's triangle is summed whole: the corner's own vertex is x (a corner list holds
// its vertex's corners), of layer L, which counts neither below nor above; so the corner's
// position in its triangle is not needed.
static inline void lv_sides(DynMesh& m, uint32_t x, int* below, int* above) {
  const uint32_t L = m.layer[x];
  const uint32_t* const tri = m.tri;
  const uint32_t* const layer = m.layer;
  uint32_t b = 0, a = 0, steps = 0;
  for (uint32_t c = m.vfirst[x]; c != kNone; c = m.corner_next[c]) {
    ++steps;
    const uint32_t* tv = tri + 3 * (size_t)(c / 3);
    const uint32_t l0 = layer[tv[0]], l1 = layer[tv[1]], l2 = layer[tv[2]];
    b += (uint32_t)(l0 < L) + (uint32_t)(l1 < L) + (uint32_t)(l2 < L);
    a += (uint32_t)(l0 > L) + (uint32_t)(l1 > L) + (uint32_t)(l2 > L);
  }
  m.work += steps;
  *below = b >= 5 ? 3 : (int)((b + 1) / 2);
  *above = a >= 5 ? 3 : (int)((a + 1) / 2);
}
static inline int lv_mag(int32_t r) {
  uint32_t a = r < 0 ? (uint32_t)-r : (uint32_t)r;
  return a == 0 ? 0 : a < 4 ? 1 : a < 32 ? 2 : 3;
}

// Prediction of a vertex inserted between a and b on a contour: the 4-point rule
// (-p + 9a + 9b - n) / 16 when both outer neighbours exist, else the midpoint.
static inline int level_predict(const DynMesh& m, uint32_t p, uint32_t a, uint32_t b, uint32_t n, int32_t maxq,
                                int32_t out[3]) {
  const int four = p != kNone && n != kNone;
  for (int k = 0; k < 3; ++k) {
    int64_t x;
    if (four)
      x = floor_shift(-(int64_t)m.q[3 * (size_t)p + k] + 9 * (int64_t)m.q[3 * (size_t)a + k] +
                          9 * (int64_t)m.q[3 * (size_t)b + k] - m.q[3 * (size_t)n + k] + 8,
                      4);  // floor of / 16
    else
      x = ((int64_t)m.q[3 * (size_t)a + k] + m.q[3 * (size_t)b + k] + 1) >> 1;  // >= 0: floor of / 2
    out[k] = (int32_t)(x < 0 ? 0 : x > maxq ? maxq : x);
  }
  return four;
}

// Sets the contour links of the base mesh's vertices [0, vb) from the flags the connectivity
// traversal left (conn.h).
static inline void level_setup(DynMesh& m, const uint8_t* vflag, uint32_t vb) {
  uint32_t cur = 0;
  for (uint32_t x = 0; x < vb; ++x) {
    const uint8_t f = vflag[x];
    if (f & kVfStart) cur = x;
    m.cnext[x] = (f & kVfNext) ? x + 1 : (f & kVfClose) ? cur : kNone;
  }
}

// c codes the connectivity records, g the positions (two sections, so their sizes are known).
// contour_starts: per contour rank, its first vertex, kNone for contours not in the mesh yet.
// The intra-layer position predictors; each level packet names the one its rounds use.
enum LevelPredictor : uint32_t {
  kPredMean3 = 0,     // mean of the 4-point rule, the parallelograms and the neighbours
  kPredPara = 1,      // the parallelograms
  kPredParaFour = 2,  // mean of the parallelograms and the 4-point rule
  kPredParaUmb = 3,   // mean of the parallelograms and the neighbours
  kPredCount = 4,
  // Or'ed in (header bit 9, the packet's plane bit): positions coded against the star's plane
  // (level_plane_code).
  kPredPlane = 4
};

// Multi-parallelogram prediction of a vertex v whose star is complete (every other vertex of
// the star is decoded): the mean of a + b - c over the triangles (v, a, b) of the star and the
// triangles (a, b, c) across their outer edges. Returns how many parallelograms were found.
// Also sums the star's corners' next vertices into usum (*nu of them: the neighbour mean), and
// for the star's plane (level_plane_code) a x b into sx and a - b into sd, in the same walk.
STRATA_SIZE_NOINLINE static inline uint32_t level_parallelogram(DynMesh& m, uint32_t v, int64_t sum[3], int64_t usum[3], uint32_t* nu,
                                           int64_t sx[3], int64_t sd[3]) {
  uint32_t n = 0, cnt = 0;
  int64_t s0 = 0, s1 = 0, s2 = 0, u0 = 0, u1 = 0, u2 = 0;
  int64_t px[3] = {0, 0, 0}, pd[3] = {0, 0, 0};
  uint64_t steps = 0;
  const uint32_t* const tri = m.tri;
  const uint32_t* const next = m.corner_next;
  for (uint32_t c = m.vfirst[v]; c != kNone; c = next[c]) {
    ++steps;
    const uint32_t t = c / 3, j = c - 3 * t;
    const uint32_t a = tri[j == 2 ? c - 2 : c + 1], b = tri[j == 0 ? c + 2 : c - 1];  // corners (j + 1) % 3, (j + 2) % 3
    const uint16_t* qa = m.q + 3 * (size_t)a;
    const uint16_t* qb = m.q + 3 * (size_t)b;
    u0 += qa[0];
    u1 += qa[1];
    u2 += qa[2];
    ++cnt;
    plane_add(qa, qb, px, pd);
    // The first triangle other than t on (a, b) in a's corner list (dm_edge_others' first
    // one; the count is not needed).
    uint32_t s = kNone;
    for (uint32_t cc = m.vfirst[a]; cc != kNone; cc = next[cc]) {
      ++steps;
      const uint32_t st = cc / 3;
      const uint32_t* tv = tri + 3 * (size_t)st;
      if (tv[0] != b && tv[1] != b && tv[2] != b) continue;
      if (st != t) {
        s = st;
        break;
      }
    }
    if (s == kNone) continue;
    const uint32_t z = tri_third(m.tri + 3 * (size_t)s, a, b);
    if (z == kNone || z == v) continue;
    const uint16_t* qz = m.q + 3 * (size_t)z;
    s0 += (int64_t)qa[0] + qb[0] - qz[0];
    s1 += (int64_t)qa[1] + qb[1] - qz[1];
    s2 += (int64_t)qa[2] + qb[2] - qz[2];
    ++n;
  }
  m.work += steps;
  sum[0] = s0;
  sum[1] = s1;
  sum[2] = s2;
  usum[0] = u0;
  usum[1] = u1;
  usum[2] = u2;
  *nu = cnt;
  for (int k = 0; k < 3; ++k) {
    sx[k] = px[k];
    sd[k] = pd[k];
  }
  return n;
}

// One coordinate of a layering level's new vertex: the residual from the prediction, coded in
// steps of 2^shift grid units (m.refine_shift). The encoder rounds (want: the exact grid
// position); with a shift the result is clamped to the grid, without one a position off the
// grid is corrupt. *x: the position both sides keep; the coded residual returns for contexts.
// off: a prediction of the residual itself (level_plane_code); what is coded is r - off, and
// *coded returns that.
template <class Coder, class M>
static inline bool level_residual(Coder& g, M& md, int32_t pred, uint16_t want, uint32_t shift, int32_t maxq,
                                  uint16_t* x, int32_t* coded, int32_t off = 0) {
  int32_t c = 0;  // what is coded: r - off
  if (Coder::kEnc) {
    const int32_t d = (int32_t)want - pred;
    c = (shift ? (int32_t)floor_div(2 * (int64_t)d + ((int64_t)1 << shift), (int64_t)2 << shift) : d) - off;
  }
  if (!g.s(md, c)) return false;
  // In 64 bits: with full models (the encoder's mirror) c may reach 2^31 - 1, and |off| <= maxq.
  const int64_t r = (int64_t)c + off;
  int64_t y = (int64_t)pred + r * ((int64_t)1 << shift);
  if (shift) y = y < 0 ? 0 : y > maxq ? maxq : y;
  else if (y < 0 || y > maxq) return false;
  *x = (uint16_t)y;
  *coded = c;
  return true;
}

// A new vertex's three residuals in the frame of its star's plane (header bit 9, a level
// packet's plane bit; PlaneFrame, geom.h). slot[k]: the models of slot k by the previous
// magnitude class (prev_mag[k]). n: the star's area vector about the prediction; its
// components stay below 2^42 (coordinates below 2^16, at most 2 * kMaxIntraFan + 2 triangles
// in the star of an intra-layer round's vertex). (Tried for inter-layer contours' vertices
// too, over their decoded triangles: no gain, 0.1% either way.)
template <class Coder, class R>
static inline bool level_plane_code(Coder& g, DynMesh& m, R* const slot[3], int* prev_mag, uint32_t v,
                                    const int32_t pred[3], const uint16_t qv[3], int32_t maxq, const int64_t n[3]) {
  const PlaneFrame f = plane_frame(n);
  uint16_t* const x = m.q + 3 * (size_t)v;
  int32_t r[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    const int a = f.axis[k];
    const int32_t off = k == 2 ? plane_offset(f, r[0], r[1], maxq) : 0;
    if (!level_residual(g, slot[k][prev_mag[k]], pred[a], qv[a], m.refine_shift, maxq, &x[a], &r[k], off)) return false;
    prev_mag[k] = lv_mag(r[k]);
  }
  return true;
}

// Resumable decoding (kSuspended, format.h): the record loops below keep their state in a
// cursor and pause when the work budget runs out (one unit per contour vertex visited, one per
// vertex an inter-layer record adds).

// Where an intra-layer round is: the contour, the vertex on it, and the contexts so far.
struct IntraCursor {
  uint32_t ci, u, before, start, inserted, last_np;
  int prev_bit, first, in_contour;
  int prev_mag[3];
  uint64_t steps;
  void init() {
    ci = u = before = start = inserted = 0;
    last_np = 1;
    prev_bit = first = in_contour = 0;
    prev_mag[0] = prev_mag[1] = prev_mag[2] = 0;
    steps = 0;
  }
};

template <class Coder, class Oracle, class Models>
strata_status level_code_k(Coder& c, Coder& g, Oracle& o, DynMesh& m, Models& md, const uint32_t* contour_starts,
                           uint32_t n_contours, int bits, uint32_t predictor, IntraCursor& k, uint64_t* budget) {
  const int32_t maxq = (int32_t)((1u << bits) - 1);
  int* const prev_mag = k.prev_mag;
  const uint64_t max_steps = 2ull * m.vcap + n_contours;
  const bool plane = (predictor & kPredPlane) != 0;
  predictor &= ~kPredPlane;
  for (; k.ci < n_contours; ++k.ci) {
    if (!k.in_contour) {
      const uint32_t start = contour_starts[k.ci];
      if (start == kNone) continue;
      if (start >= m.vcount) return STRATA_E_CORRUPT;
      k.start = k.u = start;
      k.before = kNone;
      k.prev_bit = 0;
      k.first = 1;
      k.in_contour = 1;
    }
    const uint32_t start = k.start;
    uint32_t u = k.u, before = k.before;
    int prev_bit = k.prev_bit, first = k.first;
    while (true) {
      if (*budget == 0) {  // pause before this vertex: nothing of it is coded yet
        k.u = u;
        k.before = before;
        k.prev_bit = prev_bit;
        k.first = first;
        return kSuspended;
      }
      --*budget;
      if (++k.steps > max_steps) return STRATA_E_CORRUPT;
      const uint32_t w = m.cnext[u];
      if (w == kNone) break;
      if (w >= m.vcount) return STRATA_E_CORRUPT;
      uint32_t np = 0, nn = 0;
      int dent = 0;
      int bit = Coder::kEnc ? o.removed_after(u, &np, &nn, &dent) : 0;
      c.b(md.removed[prev_bit][first], bit);
      prev_bit = bit;
      first = 0;
      if (bit) {
        if (m.count_contexts) {
          int bu, au, bw, aw;
          lv_sides(m, u, &bu, &au);
          lv_sides(m, w, &bw, &aw);
          if (!c.u(md.n_prev_sides[bu][bw], np)) return STRATA_E_CORRUPT;
          if (!c.u(md.n_next_sides[au][aw], nn)) return STRATA_E_CORRUPT;
        } else {
          if (!c.u(md.n_prev[lv_class(k.last_np)], np)) return STRATA_E_CORRUPT;
          if (!c.u(md.n_next[lv_class(np)], nn)) return STRATA_E_CORRUPT;
        }
        k.last_np = np;
        if (np == 0 || nn == 0) c.b(md.dent[np == 0], dent);
        else dent = 0;
        uint32_t v;
        strata_status s = intra_refine(m, u, np, nn, dent, &v);
        if (s != STRATA_OK) return s;
        if (Coder::kEnc) o.inserted(u, v);
        ++k.inserted;
        // Geometry: predicted along the contour (w's successor is still the coarse one).
        int32_t pred[3];
        const uint32_t after = w == start ? kNone : m.cnext[w];
        level_predict(m, before, u, w, after, maxq, pred);
        int64_t sx[3], sd[3];  // for the plane (level_plane_code)
        {
          int64_t ps[3], us[3];
          uint32_t nu = 0;
          const uint32_t np2 = level_parallelogram(m, v, ps, us, &nu, sx, sd);
          if (np2) {
            for (int k = 0; k < 3; ++k) {
              int64_t para = floor_div(2 * ps[k] + np2, 2 * (int64_t)np2);
              const int64_t umb = (2 * us[k] + nu) / (2 * (int64_t)nu);  // >= 0: the floor
              int64_t x;
              switch (predictor) {
                case kPredPara: x = para; break;
                case kPredParaFour: x = floor_shift(para + pred[k] + 1, 1); break;
                case kPredParaUmb: x = floor_shift(para + umb + 1, 1); break;
                default: x = floor_div(para + umb + pred[k] + 1, 3); break;
              }
              pred[k] = (int32_t)(x < 0 ? 0 : x > maxq ? maxq : x);
            }
          }
        }
        // Residuals grow with the length of the edge the vertex splits: its scale is a context
        // (the models live on from level to level).
        uint32_t span = 0;
        for (int k = 0; k < 3; ++k) {
          int32_t dd = (int32_t)m.q[3 * (size_t)u + k] - (int32_t)m.q[3 * (size_t)w + k];
          span |= (uint32_t)(dd < 0 ? -dd : dd);
        }
        int scale = span < 2 ? 0 : 31 - __builtin_clz(span);
        scale = scale > 7 ? 7 : scale;
        uint16_t qv[3] = {0, 0, 0};
        if (Coder::kEnc) o.position(v, qv);
        if (plane) {
          int64_t n[3];
          plane_normal(pred, sx, sd, n);
          decltype(&md.res[0][0][0]) const slot[3] = {md.res[0][scale], md.res[1][scale], md.res[2][scale]};
          if (!level_plane_code(g, m, slot, prev_mag, v, pred, qv, maxq, n)) return STRATA_E_CORRUPT;
        } else {
          for (int k = 0; k < 3; ++k) {
            int32_t r;
            if (!level_residual(g, md.res[k][scale][prev_mag[k]], pred[k], qv[k], m.refine_shift, maxq,
                                &m.q[3 * (size_t)v + k], &r))
              return STRATA_E_CORRUPT;
            prev_mag[k] = lv_mag(r);
          }
        }
        before = v;
      } else {
        before = u;
      }
      u = w;
      if (u == start) break;
    }
    k.in_contour = 0;
  }
  return STRATA_OK;
}

// One intra-layer round in one call.
template <class Coder, class Oracle, class Models>
strata_status level_code(Coder& c, Coder& g, Oracle& o, DynMesh& m, Models& md, const uint32_t* contour_starts,
                         uint32_t n_contours, int bits, uint32_t predictor, uint32_t* inserted_out) {
  IntraCursor k;
  k.init();
  uint64_t budget = kUnlimited;
  const strata_status s = level_code_k(c, g, o, m, md, contour_starts, n_contours, bits, predictor, k, &budget);
  *inserted_out = k.inserted;
  return s;
}

}  // namespace strata

#include "refine_inter.h"

namespace strata {

// One inter-layer level: contours that come back between two closed contours (refine_inter.h).
template <class R>
struct InterModelsT {
  UintModel count, c_rank, a_rank, n, first, run, start_gap, layer;
  Prob reversed;
  // Header bit 11 (compact records): n against A's and B's vertex counts, the start, the layer
  // by the gap between A's and B's layers, the runs against the mean run left
  // (inter_level_code_k). They start primed (prime_compact).
  SintModel n_rel, sg_rel, run_rel;
  UintModel layer_by_gap[2];
  R res[3][4];  // [axis][previous magnitude class]
  void init() { prob_fill(*this); }
  // The compact records' models start as if they had coded a few typical records: most of a
  // stream's inter-layer records are in its first levels, few enough that models starting at
  // one half would pay much of their cost learning (FORMAT.md lists the values).
  void prime_compact() {
    for (int i = 0; i < 6; ++i) {
      train_sint(n_rel, 0);
      train_sint(sg_rel, 0);
    }
    static const uint8_t first_seq[6] = {0, 1, 1, 0, 1, 2};
    for (uint8_t v : first_seq) train_uint(first, v);
    for (int i = 0; i < 8; ++i) prob_update(reversed, 0);
    static const int8_t run_seq[8] = {0, 0, 0, 1, 0, -1, 0, 0};
    for (int8_t v : run_seq) train_sint(run_rel, v);
    static const uint8_t loc_seq[4] = {0, 0, 1, 0}, gap3_seq[4] = {0, 0, 1, 0}, gap4_seq[4] = {1, 0, 2, 1};
    for (int i = 0; i < 4; ++i) {
      train_uint(c_rank, loc_seq[i]);
      train_uint(a_rank, loc_seq[i]);
      train_uint(layer_by_gap[0], gap3_seq[i]);
      train_uint(layer_by_gap[1], gap4_seq[i]);
    }
  }
};
using InterModels = InterModelsT<SintModel>;

// The band around a closed contour A at its start (an inter-layer record's A, before c comes
// back): A's vertex count, the band's triangles (one on each edge of A and of a closed B; a cap
// B, one vertex, adds none), and the layer gap from A to B, B being the contour of the apex
// above A's first edge. The walks along A and B are bounded by vcount and counted as work.
struct InterBand {
  uint32_t a_len;
  uint64_t triangles;
  uint32_t gap;
};
// The vertex count of the closed contour through s (false: it is not closed within vcount
// steps, or leaves the mesh); each step counts as work.
static inline bool inter_ring_length(DynMesh& m, uint32_t s, uint32_t* len) {
  uint32_t n = 0;
  for (uint32_t x = s;;) {
    if (++n > m.vcount || ++m.work > m.work_limit) return false;
    x = m.cnext[x];
    if (x >= m.vcount) return false;
    if (x == s) break;
  }
  *len = n;
  return true;
}
static inline strata_status inter_band(DynMesh& m, uint32_t a_start, InterBand* b) {
  uint32_t a_len;
  if (!inter_ring_length(m, a_start, &a_len)) return STRATA_E_CORRUPT;  // A is closed
  const uint32_t a2 = m.cnext[a_start], la = m.layer[a_start];
  uint32_t b0 = kNone;
  for (uint32_t cc = m.vfirst[a_start]; cc != kNone && b0 == kNone; cc = m.corner_next[cc]) {
    if (++m.work > m.work_limit) return STRATA_E_LIMIT;
    const uint32_t* tv = m.tri + 3 * (size_t)(cc / 3);
    const uint32_t z = tri_has(tv, a2) ? tri_third(tv, a_start, a2) : kNone;
    if (z != kNone && m.layer[z] > la) b0 = z;
  }
  if (b0 == kNone) return STRATA_E_CORRUPT;
  uint32_t b_len = 0;
  if (m.cnext[b0] != kNone && !inter_ring_length(m, b0, &b_len)) return STRATA_E_CORRUPT;  // B is closed
  b->a_len = a_len;
  b->triangles = (uint64_t)a_len + b_len;
  b->gap = m.layer[b0] - la;
  return STRATA_OK;
}

struct InterRecord {
  uint32_t c_rank, a_rank, n, first, start_gap, layer_delta;
  int reversed;
  const uint32_t* run;  // n - 1 entries
};

struct NullInterOracle {
  uint32_t count() { return 0; }
  void record(uint32_t, InterRecord*) {}
  void inserted(uint32_t, uint32_t) {}
  void position(uint32_t, uint16_t*) {}
};

// Where an inter-layer round is: its record count, the next record, the contexts so far, and
// within a record whose contour is applied, the next vertex whose position comes.
struct InterCursor {
  uint32_t nops, i, prev_rank, inserted;
  uint32_t base, n, j, crank;  // the record in progress (in_record)
  int started, in_record;
  int prev_mag[3];
  void init() {
    nops = i = prev_rank = inserted = 0;
    base = n = j = crank = 0;
    started = in_record = 0;
    prev_mag[0] = prev_mag[1] = prev_mag[2] = 0;
  }
};

// run_buf: scratch of run_cap entries (the decoder's workspace); a contour of n vertices needs n - 1.
// A record's fields and contour cost the budget 1 + n / 4 units, each of its positions one; the
// round pauses between records and between positions.
template <class Coder, class Oracle, class Models>
strata_status inter_level_code_k(Coder& c, Coder& g, Oracle& o, DynMesh& m, Models& md, uint32_t* starts,
                                 uint32_t n_ranks, int bits, uint32_t* run_buf, uint32_t run_cap, InterCursor& k,
                                 uint64_t* budget) {
  const int32_t maxq = (int32_t)((1u << bits) - 1);
  if (!k.started) {
    uint32_t nops = Coder::kEnc ? o.count() : 0;
    if (!c.u(md.count, nops) || nops > n_ranks) return STRATA_E_CORRUPT;
    k.nops = nops;
    k.started = 1;
  }
  const uint32_t nops = k.nops;
  int* const prev_mag = k.prev_mag;
  for (; k.i < nops; ++k.i) {
    if (*budget == 0) return kSuspended;
    if (!k.in_record) {
      const uint32_t i = k.i, prev_rank = k.prev_rank;
      InterRecord r{};
      if (Coder::kEnc) o.record(i, &r);
      // c: how many absent contours it skips after the previous record's; A: how many present
      // contours lie between it and c. Both are counted on the decoder's own contour table.
      uint32_t dc = 0, da = 0;
      if (Coder::kEnc) {
        for (uint32_t x = prev_rank; x < r.c_rank; ++x) dc += starts[x] == kNone;
        for (uint32_t x = r.a_rank + 1; x < r.c_rank; ++x) da += starts[x] != kNone;
      }
      if (!c.u(md.c_rank, dc) || !c.u(md.a_rank, da)) return STRATA_E_CORRUPT;
      uint64_t crank = prev_rank;
      for (uint32_t skipped = 0;; ++crank) {  // the (dc+1)-th absent contour from prev_rank on
        if (crank >= n_ranks || ++m.work > m.work_limit) return STRATA_E_CORRUPT;
        if (starts[crank] == kNone && skipped++ == dc) break;
      }
      uint64_t arank = crank;
      for (uint32_t seen = 0;;) {  // the (da+1)-th present contour below c
        if (arank == 0 || ++m.work > m.work_limit) return STRATA_E_CORRUPT;
        --arank;
        if (starts[arank] != kNone && seen++ == da) break;
      }
      const uint32_t a_start = starts[arank];
      if (a_start == kNone || a_start >= m.vcount) return STRATA_E_CORRUPT;
      // The rest of the record: 2.4's fields, or (bit 11) compact ones, which use the band
      // around A (inter_band).
      uint64_t n;
      uint32_t start_gap = r.start_gap, layer_delta = r.layer_delta;
      if (m.compact_inter) {
        InterBand band;
        const strata_status bs = inter_band(m, a_start, &band);
        if (bs != STRATA_OK) return bs;
        // n against the mean of A's and B's vertex counts (B's taken at most 2|A|; A's alone
        // for a cap): c lies between them.
        const uint64_t b_len = band.triangles - band.a_len;
        const int64_t n_pred = b_len ? (int64_t)((band.a_len + (b_len < 2ull * band.a_len ? b_len : 2ull * band.a_len)) / 2)
                                     : (int64_t)band.a_len;
        int32_t d = Coder::kEnc ? (int32_t)((int64_t)r.n - n_pred) : 0;
        if (!c.s(md.n_rel, d)) return STRATA_E_CORRUPT;
        const int64_t nn = n_pred + d;
        if (nn < 3 || (uint64_t)nn - 1 > run_cap || (uint64_t)nn > (uint64_t)m.vcap - m.vcount) return STRATA_E_CORRUPT;
        n = (uint64_t)nn;
        if (!c.u(md.first, r.first)) return STRATA_E_CORRUPT;
        // c's start is most often the last of its vertices in band order (five times in six on
        // the corpus): g = start + 1 (mod n), as a sint in (-n/2, n/2].
        const uint32_t n32 = (uint32_t)n;
        int32_t w = 0;
        if (Coder::kEnc) {
          const uint32_t g = (start_gap + 1) % n32;
          w = g <= n32 / 2 ? (int32_t)g : (int32_t)g - (int32_t)n32;
        }
        if (!c.s(md.sg_rel, w)) return STRATA_E_CORRUPT;
        const int64_t g = w < 0 ? (int64_t)w + n32 : (int64_t)w;
        if (g < 0 || g >= (int64_t)n32) return STRATA_E_CORRUPT;
        start_gap = (uint32_t)((g + n32 - 1) % n32);
        // c's layer lies strictly between A's and B's: nothing to code when they are two apart
        // (half the records), else a uint below gap - 1 (contexts: gap 3, larger).
        if (band.gap < 2) return STRATA_E_CORRUPT;
        if (band.gap > 2) {
          if (!c.u(md.layer_by_gap[band.gap > 3], layer_delta) || layer_delta > band.gap - 2) return STRATA_E_CORRUPT;
        } else {
          layer_delta = 0;
        }
        c.b(md.reversed, r.reversed);
        // The runs against the mean run left: the n runs (the last one implied) sum to the
        // band's triangles.
        uint64_t used = 0;
        for (uint32_t j = 0; j + 1 < n; ++j) {
          const uint64_t left = band.triangles > used ? band.triangles - used : 0, k = n - j;
          const uint64_t mean = (2 * left + k) / (2 * k);  // rounded
          const int64_t e = mean > 1 ? (int64_t)mean : 1;
          int32_t dr = Coder::kEnc ? (int32_t)((int64_t)r.run[j] - e) : 0;
          if (!c.s(md.run_rel, dr)) return STRATA_E_CORRUPT;
          const int64_t run = e + dr;
          if (run < 1 || run > (int64_t)m.tcap) return STRATA_E_CORRUPT;
          run_buf[j] = (uint32_t)run;
          used += (uint64_t)run;
        }
      } else {
        uint32_t n3 = r.n - 3;
        if (!c.u(md.n, n3)) return STRATA_E_CORRUPT;
        n = (uint64_t)n3 + 3;
        if (n - 1 > run_cap || n > (uint64_t)m.vcap - m.vcount) return STRATA_E_CORRUPT;
        if (!c.u(md.first, r.first) || !c.u(md.start_gap, start_gap) || start_gap >= n ||
            !c.u(md.layer, layer_delta))
          return STRATA_E_CORRUPT;
        c.b(md.reversed, r.reversed);
        for (uint32_t j = 0; j + 1 < n; ++j) {
          uint32_t run = Coder::kEnc ? r.run[j] - 1 : 0;
          if (!c.u(md.run, run) || run >= m.tcap) return STRATA_E_CORRUPT;
          run_buf[j] = run + 1;
        }
      }
      const uint32_t base = m.vcount;
      for (uint32_t j = 0; j < n; ++j) m.vfirst[base + j] = kNone;
      InterDetail d{a_start, (uint32_t)n, r.first, run_buf, m.layer[a_start] + 1 + layer_delta, r.reversed};
      if (d.layer <= m.layer[a_start]) return STRATA_E_CORRUPT;
      strata_status s = inter_apply(m, d, nullptr, base);
      if (s != STRATA_OK) return s;
      m.vcount += (uint32_t)n;
      starts[crank] = base + start_gap;
      if (Coder::kEnc) o.inserted(i, base);
      k.in_record = 1;
      k.base = base;
      k.n = (uint32_t)n;
      k.j = 0;
      k.crank = (uint32_t)crank;
      const uint64_t cost = 1 + n / 4;
      *budget -= *budget < cost ? *budget : cost;
    }
    // Positions, in band order: the mean of the neighbours already known.
    for (; k.j < k.n; ++k.j) {
      if (*budget == 0) return kSuspended;
      --*budget;
      const uint32_t v = k.base + k.j;
      int64_t sum[3] = {0, 0, 0};
      uint32_t cnt = 0;
      for (uint32_t cc = m.vfirst[v]; cc != kNone; cc = m.corner_next[cc]) {
        ++m.work;
        const uint32_t t = cc / 3;
        for (int e = 0; e < 3; ++e) {
          const uint32_t x = m.tri[3 * t + e];
          if (x == v || x >= v) continue;
          for (int a = 0; a < 3; ++a) sum[a] += m.q[3 * (size_t)x + a];
          ++cnt;
        }
      }
      uint16_t qv[3] = {0, 0, 0};
      if (Coder::kEnc) o.position(v, qv);
      for (int a = 0; a < 3; ++a) {
        int64_t p = cnt ? floor_div(2 * sum[a] + cnt, 2 * (int64_t)cnt) : (maxq + 1) / 2;
        p = p < 0 ? 0 : p > maxq ? maxq : p;
        int32_t res;
        if (!level_residual(g, md.res[a][prev_mag[a]], (int32_t)p, qv[a], m.refine_shift, maxq, &m.q[3 * (size_t)v + a], &res))
          return STRATA_E_CORRUPT;
        prev_mag[a] = lv_mag(res);
      }
    }
    k.in_record = 0;
    k.inserted += k.n;
    k.prev_rank = k.crank + 1;
    if (m.work > m.work_limit) return STRATA_E_LIMIT;
  }
  return STRATA_OK;
}

// One inter-layer round in one call.
template <class Coder, class Oracle, class Models>
strata_status inter_level_code(Coder& c, Coder& g, Oracle& o, DynMesh& m, Models& md, uint32_t* starts,
                               uint32_t n_ranks, int bits, uint32_t* run_buf, uint32_t run_cap, uint32_t* inserted_out) {
  InterCursor k;
  k.init();
  uint64_t budget = kUnlimited;
  const strata_status s = inter_level_code_k(c, g, o, m, md, starts, n_ranks, bits, run_buf, run_cap, k, &budget);
  *inserted_out = k.inserted;
  return s;
}

}  // namespace strata

namespace strata {

// A level packet holds one or more simplification rounds, coarsest first: a round count, then
// for each round a bit (inter-layer or intra-layer) and its records. Grouping rounds keeps the
// levels about twice as large as each other while each round still has its own traversal.
constexpr uint32_t kMaxRoundsPerLevel = 255;

template <class R>
struct LevelStateT {
  LevelModelsT<R> intra;
  InterModelsT<R> inter;
  UintModelN<8> rounds;     // below kMaxRoundsPerLevel = 255 (values up to 254 fit)
  UintModelN<3> predictor;  // below kPredCount = 4 (values up to 6 fit)
  Prob kind;
  Prob plane;  // header bit 9: the packet's intra-layer rounds code against the star's plane
  // flags: the stream's header flags (bits 11, 12 and 13 prime models).
  void init(uint32_t flags) {
    prob_fill(*this);
    if (flags & kFlagCompactInter) inter.prime_compact();
    if (flags & kFlagCountContexts) intra.prime_counts();
    if (flags & kFlagPrimedResiduals) intra.prime_residuals();
  }
};
// Full models (the encoder's mirror keeps this one).
using LevelState = LevelStateT<SintModel>;
// Half the bytes: bounded residual models (ResidualModel), which refuse a magnitude of 2^17 - 1
// or more at its prefix. The decoder's, for every stream: a coded residual is the position's
// distance from its prediction (below 2^16 grid units, in steps of 2^refine_shift with separate
// bit budgets) less the plane's offset (below 2^16), so no encoder writes one that large. The
// coded bits are the same with either model. (Before 2.12 a stream with separate bit budgets,
// header bit 7, sized the full ones and clamped such a residual's position.)
using LevelStateCompact = LevelStateT<ResidualModel>;

struct NullPacketOracle {
  NullLevelOracle intra_o;
  NullInterOracle inter_o;
  uint32_t rounds() { return 0; }
  uint32_t predictor() { return 0; }
  int select(uint32_t) { return 0; }  // returns 1 for an inter-layer round
  NullLevelOracle& intra() { return intra_o; }
  NullInterOracle& inter() { return inter_o; }
};

// Where a level packet's rounds are.
struct PacketCursor {
  uint32_t nr, pred, i, inserted;
  int started, round_open, inter;
  IntraCursor intra;
  InterCursor inter_k;
  void init() {
    nr = pred = i = inserted = 0;
    started = round_open = inter = 0;
  }
};

template <class Coder, class Oracle, class State>
strata_status level_packet_code_k(Coder& c, Coder& g, Oracle& o, DynMesh& m, State& st, uint32_t* starts,
                                  uint32_t n_ranks, int bits, uint32_t* run_buf, uint32_t run_cap, PacketCursor& k,
                                  uint64_t* budget) {
  if (!k.started) {
    uint32_t nr = Coder::kEnc ? o.rounds() - 1 : 0;
    if (!c.u(st.rounds, nr) || nr >= kMaxRoundsPerLevel) return STRATA_E_CORRUPT;
    // The intra-layer position predictor of this packet (two equiprobable bits).
    const uint32_t want = Coder::kEnc ? o.predictor() : 0;
    uint32_t pred = want & ~kPredPlane;
    if (!c.u(st.predictor, pred) || pred >= kPredCount) return STRATA_E_CORRUPT;
    if (m.plane_residuals) {
      int plane = (want & kPredPlane) != 0;
      c.b(st.plane, plane);
      if (plane) pred |= kPredPlane;
    }
    k.nr = nr;
    k.pred = pred;
    k.started = 1;
  }
  for (; k.i <= k.nr; ++k.i) {
    if (!k.round_open) {
      int inter = Coder::kEnc ? o.select(k.i) : 0;
      c.b(st.kind, inter);
      k.inter = inter;
      k.intra.init();
      k.inter_k.init();
      k.round_open = 1;
    }
    strata_status s =
        k.inter ? inter_level_code_k(c, g, o.inter(), m, st.inter, starts, n_ranks, bits, run_buf, run_cap, k.inter_k, budget)
                : level_code_k(c, g, o.intra(), m, st.intra, starts, n_ranks, bits, k.pred, k.intra, budget);
    if (s != STRATA_OK) return s;  // kSuspended too: the round stays open
    k.inserted += k.inter ? k.inter_k.inserted : k.intra.inserted;
    k.round_open = 0;
  }
  return STRATA_OK;
}

template <class Coder, class Oracle, class State>
strata_status level_packet_code(Coder& c, Coder& g, Oracle& o, DynMesh& m, State& st, uint32_t* starts,
                                uint32_t n_ranks, int bits, uint32_t* run_buf, uint32_t run_cap, uint32_t* inserted) {
  PacketCursor k;
  k.init();
  uint64_t budget = kUnlimited;
  const strata_status s = level_packet_code_k(c, g, o, m, st, starts, n_ranks, bits, run_buf, run_cap, k, &budget);
  *inserted = k.inserted;
  return s;
}

}  // namespace strata
