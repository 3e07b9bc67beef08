// Geometry of the base mesh: quantized positions in vertex order, each predicted from
// already-decoded neighbours (the mean of every available parallelogram over the triangles
// the connectivity pass produced, else the mean of decoded neighbours, else the previous
// vertex) and the residual coded with context-adaptive Exp-Golomb binarization. Written once
// as a template over the coder, like conn.h.
#pragma once
#include "conn.h"

namespace strata {

// Where build_incidence_k is: its pass (kIncidence*) and the element the pass is at.
struct IncidenceCursor {
  uint32_t pass, at;
  void init() { pass = at = 0; }
};
enum : uint32_t {
  kIncidenceClear = 0, kIncidenceCount = 1, kIncidenceSum = 2, kIncidenceFill = 3, kIncidenceShift = 4,
  kIncidenceDone = 5,
};
constexpr uint32_t kIncidencePerUnit = 1024;  // elements of a pass per budget unit

// Vertex -> triangle incidence in CSR form, built from a triangle array (its vertices below
// vertex_count). off has vertex_count + 1 entries, list has 3 * triangle_count. Resumable
// (kSuspended, format.h): a unit of *budget per kIncidencePerUnit elements of a pass; the next
// call, with the same arrays and cursor (K.init() before the first), goes on from there.
static inline strata_status build_incidence_k(const uint32_t* tris, uint32_t tri_count, uint32_t vertex_count,
                                              uint32_t* off, uint32_t* list, IncidenceCursor& K, uint64_t* budget) {
  for (; K.pass < kIncidenceDone; ++K.pass, K.at = 0) {
    // clear off, count the corners of each vertex, prefix sums, fill (off[v] as a cursor), shift back
    const uint32_t n = K.pass == kIncidenceClear ? vertex_count + 1
                       : K.pass == kIncidenceCount ? 3 * tri_count
                       : K.pass == kIncidenceFill  ? tri_count
                                                   : vertex_count;
    while (K.at < n) {
      if (*budget == 0) return kSuspended;
      --*budget;
      const uint32_t from = K.at, to = n - from > kIncidencePerUnit ? from + kIncidencePerUnit : n;
      switch (K.pass) {
        case kIncidenceClear: for (uint32_t i = from; i < to; ++i) off[i] = 0; break;
        case kIncidenceCount: for (uint32_t i = from; i < to; ++i) off[tris[i] + 1]++; break;
        case kIncidenceSum: for (uint32_t i = from; i < to; ++i) off[i + 1] += off[i]; break;
        case kIncidenceFill:
          for (uint32_t t = from; t < to; ++t)
            for (int j = 0; j < 3; ++j) list[off[tris[3 * (size_t)t + j]]++] = t;
          break;
        default: for (uint32_t i = from; i < to; ++i) off[vertex_count - i] = off[vertex_count - i - 1]; break;
      }
      K.at = to;
    }
  }
  off[0] = 0;
  return STRATA_OK;
}
static inline void build_incidence(const uint32_t* tris, uint32_t tri_count, uint32_t vertex_count, uint32_t* off,
                                   uint32_t* list) {
  IncidenceCursor K;
  K.init();
  uint64_t budget = kUnlimited;
  build_incidence_k(tris, tri_count, vertex_count, off, list, K, &budget);
}

static inline int64_t floor_div64(int64_t a, int64_t b) {
  int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}
static inline int32_t floor_div(int64_t a, int64_t b) { return (int32_t)floor_div64(a, b); }

static inline int bit_length64(uint64_t x) { return x ? 64 - __builtin_clzll(x) : 0; }
static inline uint64_t abs64(int64_t x) { return x < 0 ? 0 - (uint64_t)x : (uint64_t)x; }
// floor(x / 2^s) without shifting a negative number (implementation-defined before C++20).
static inline int64_t floor_shift(int64_t x, int s) { return x >= 0 ? x >> s : ~((~x) >> s); }

// Plane residuals (header bit 9): a prediction misses mostly within the surface; across it,
// the error is several times smaller. So a vertex's residual is coded in the frame of its
// star's plane: n, the star's area vector about the prediction p (the sum of (a - p) x (b - p)
// over its triangles (v, a, b) as wound, which is sx + p x sd with sx = sum a x b and sd =
// sum (a - b): plane_add, plane_normal). The two axes n leans on least are coded first (slots
// 0 and 1), and the residual along the third, n's largest component d, is predicted from them
// by the plane through p: r_d = -(n_i r_i + n_j r_j) / n_d, rounded and clamped to the grid's
// range (plane_offset); the difference is coded (slot 2). Integer arithmetic throughout: the
// decoder inverts it exactly. A zero n codes the three axes in order.
static inline void plane_add(const uint16_t* qa, const uint16_t* qb, int64_t sx[3], int64_t sd[3]) {
  const int64_t a0 = qa[0], a1 = qa[1], a2 = qa[2], b0 = qb[0], b1 = qb[1], b2 = qb[2];
  sx[0] += a1 * b2 - a2 * b1;
  sx[1] += a2 * b0 - a0 * b2;
  sx[2] += a0 * b1 - a1 * b0;
  sd[0] += a0 - b0;
  sd[1] += a1 - b1;
  sd[2] += a2 - b2;
}
static inline void plane_normal(const int32_t p[3], const int64_t sx[3], const int64_t sd[3], int64_t n[3]) {
  const int64_t p0 = p[0], p1 = p[1], p2 = p[2];
  n[0] = sx[0] + p1 * sd[2] - p2 * sd[1];
  n[1] = sx[1] + p2 * sd[0] - p0 * sd[2];
  n[2] = sx[2] + p0 * sd[1] - p1 * sd[0];
}
// axis[0], axis[1], axis[2]: the coding order of the axes (i, j, d, or 0, 1, 2 when n = 0);
// n: scaled to at most 24 significant bits, so n_i r_i stays far inside 64 bits (|n| < 2^62
// in, residuals below 2^17).
struct PlaneFrame {
  int axis[3];
  int64_t n[3];
  bool flat;  // n = 0: no plane, no offset
};
static inline PlaneFrame plane_frame(const int64_t n_in[3]) {
  PlaneFrame f;
  const uint64_t mx = abs64(n_in[0]) | abs64(n_in[1]) | abs64(n_in[2]);
  f.flat = mx == 0;
  const int sh = bit_length64(mx) > 24 ? bit_length64(mx) - 24 : 0;
  for (int k = 0; k < 3; ++k) f.n[k] = floor_shift(n_in[k], sh);
  const uint64_t n0 = abs64(f.n[0]), n1 = abs64(f.n[1]), n2 = abs64(f.n[2]);
  const int d = f.flat ? 2 : n0 >= n1 ? (n0 >= n2 ? 0 : 2) : (n1 >= n2 ? 1 : 2);
  f.axis[0] = d == 0 ? 1 : 0;
  f.axis[1] = d == 2 ? 1 : 2;
  f.axis[2] = d;
  return f;
}
// The prediction of the residual along axis[2] from the two coded first.
static inline int32_t plane_offset(const PlaneFrame& f, int32_t ri, int32_t rj, int32_t maxq) {
  if (f.flat) return 0;
  int64_t num = -(f.n[f.axis[0]] * ri + f.n[f.axis[1]] * rj), den = f.n[f.axis[2]];  // den != 0: the largest
  if (den < 0) {
    num = -num;
    den = -den;
  }
  // The quotient rounded, in 64 bits: a hostile stream's residuals (up to 2^31 with the full
  // models) make it exceed 32 bits before the clamp.
  const int64_t a = 2 * num + den, b = 2 * den;
  int64_t off = a / b;
  if (a % b != 0 && a < 0) --off;  // b > 0: floor
  return (int32_t)(off < -maxq ? -maxq : off > maxq ? maxq : off);
}

struct GeomModels {
  ResidualModel res[3][3][4];  // [axis or plane slot][predictor kind][magnitude class of the previous residual]
  Prob plane;                  // header bit 9: plane residuals
  void init() { prob_fill(*this); }
  // Header bit 16: every residual model starts as if it had coded the quantiles of an
  // exponential law of mean 2^(prime - 1) grid steps (prime_exponential; 1 <= prime <= 15).
  void prime_residuals(uint32_t prime) {
    prime_exponential(res[0][0][0], 16u << (prime - 1));
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        for (int p = 0; p < 4; ++p) res[k][j][p] = res[0][0][0];
  }
};
constexpr int kBasePrimeBits = 4;  // header bit 16: the base geometry's prime field


// At most this many of a base vertex's decoded triangles go into its plane (the sums stay
// below 2^50 for any stream).
constexpr uint32_t kMaxPlaneTriangles = 1u << 16;

// Predicts vertex v from vertices < v. Returns the predictor kind (0: none, 1: neighbour
// mean, 2: parallelograms). With sx and sd (plane residuals), also sums the first
// kMaxPlaneTriangles triangles (v, a, b) with a, b < v into them (plane_add).
// (Inlined in speed builds: its one call sits in the loop over every base vertex.)
static STRATA_RC_INLINE int geom_predict(uint32_t v, const uint32_t* tris, const uint32_t* off, const uint32_t* list,
                               const uint16_t* q, int32_t maxq, int32_t out[3], int64_t* sx = nullptr,
                               int64_t* sd = nullptr) {
  int64_t ps[3] = {0, 0, 0}, ns[3] = {0, 0, 0};
  int64_t np = 0, nn = 0;
  uint32_t in_plane = 0;
  for (uint32_t i = off[v]; i < off[v + 1]; ++i) {
    uint32_t t = list[i];
    const uint32_t* tv = tris + 3 * (size_t)t;
    uint32_t a, b;
    if (tv[0] == v) { a = tv[1]; b = tv[2]; }
    else if (tv[1] == v) { a = tv[2]; b = tv[0]; }
    else { a = tv[0]; b = tv[1]; }
    if (a < v) { for (int k = 0; k < 3; ++k) ns[k] += q[3 * a + k]; ++nn; }
    if (b < v) { for (int k = 0; k < 3; ++k) ns[k] += q[3 * b + k]; ++nn; }
    if (a >= v || b >= v) continue;
    if (sx && in_plane < kMaxPlaneTriangles) {
      plane_add(q + 3 * (size_t)a, q + 3 * (size_t)b, sx, sd);
      ++in_plane;
    }
    // The triangle across edge (a, b) with its third vertex decoded.
    for (uint32_t j = off[a]; j < off[a + 1]; ++j) {
      uint32_t t2 = list[j];
      if (t2 == t) continue;
      const uint32_t* sv = tris + 3 * (size_t)t2;
      uint32_t c;
      if (sv[0] == b) c = sv[1] == a ? sv[2] : sv[1];
      else if (sv[1] == b) c = sv[0] == a ? sv[2] : sv[0];
      else if (sv[2] == b) c = sv[0] == a ? sv[1] : sv[0];
      else continue;
      if (c >= v) continue;
      for (int k = 0; k < 3; ++k) ps[k] += (int64_t)q[3 * a + k] + q[3 * b + k] - q[3 * c + k];
      ++np;
      break;
    }
  }
  int kind;
  if (np) {
    for (int k = 0; k < 3; ++k) out[k] = floor_div(2 * ps[k] + np, 2 * np);
    kind = 2;
  } else if (nn) {
    for (int k = 0; k < 3; ++k) out[k] = floor_div(2 * ns[k] + nn, 2 * nn);
    kind = 1;
  } else if (v > 0) {
    for (int k = 0; k < 3; ++k) out[k] = q[3 * (v - 1) + k];
    kind = 0;
  } else {
    for (int k = 0; k < 3; ++k) out[k] = (maxq + 1) / 2;
    kind = 0;
  }
  for (int k = 0; k < 3; ++k) out[k] = out[k] < 0 ? 0 : out[k] > maxq ? maxq : out[k];
  return kind;
}

static inline int mag_class(int32_t r) {
  uint32_t a = r < 0 ? (uint32_t)-r : (uint32_t)r;
  return a == 0 ? 0 : a < 4 ? 1 : a < 32 ? 2 : 3;
}

// Where geom_code_k is: the next vertex, the contexts, and the section's leading fields.
struct GeomCursor {
  uint32_t v;
  int started, plane;
  int prev_class[3];
  void init() { started = 0; }
};

// Codes the quantized positions q (3 per vertex). off/list: incidence of tris. plane_bit
// (header bit 9): the section starts with one bit, plane residuals for every vertex (the
// encoder's plane_want), over the plane of its decoded triangles; the contexts' axis index is
// then the slot (PlaneFrame). prime_field (header bit 16): then kBasePrimeBits equiprobable
// bits, the scale the residual models start primed with (0: not primed; the encoder's
// prime_want), GeomModels::prime_residuals. m: the models' storage, the caller's (as
// conn_code's); the first call sets it up. Resumable (kSuspended, format.h): a vertex costs a
// unit of *budget, it pauses before any vertex, and the next call, with the same coder, models
// and cursor (K.init() before the first), goes on from there.
template <class Coder>
strata_status geom_code_k(Coder& c, GeomModels& m, uint32_t vertex_count, const uint32_t* tris, const uint32_t* off,
                          const uint32_t* list, int bits, uint16_t* q, bool plane_bit, int plane_want, bool prime_field,
                          uint32_t prime_want, GeomCursor& K, uint64_t* budget) {
  const int32_t maxq = (int32_t)((1u << bits) - 1);
  if (!K.started) {
    m.init();
    K.plane = 0;
    if (plane_bit) {
      K.plane = Coder::kEnc ? plane_want : 0;
      c.b(m.plane, K.plane);
    }
    if (prime_field) {
      uint32_t prime = prime_want;
      if constexpr (Coder::kEnc) c.direct(prime, kBasePrimeBits);
      else prime = c.direct(kBasePrimeBits);
      if (prime) m.prime_residuals(prime);
    }
    K.prev_class[0] = K.prev_class[1] = K.prev_class[2] = 0;
    K.v = 0;
    K.started = 1;
  }
  const int plane = K.plane;
  int prev_class[3] = {K.prev_class[0], K.prev_class[1], K.prev_class[2]};
  // The budget's vertices, then the cursor's (in registers in the loop).
  const uint32_t end = *budget < vertex_count - K.v ? K.v + (uint32_t)*budget : vertex_count;
  *budget -= end - K.v;
  uint32_t v = K.v;
  for (; v < end; ++v) {
    int32_t pred[3];
    int64_t sx[3] = {0, 0, 0}, sd[3] = {0, 0, 0}, n[3] = {0, 0, 0};
    int kind = geom_predict(v, tris, off, list, q, maxq, pred, plane ? sx : nullptr, plane ? sd : nullptr);
    if (plane) plane_normal(pred, sx, sd, n);
    const PlaneFrame f = plane_frame(n);  // n = 0 without planes: the axes in order
    int32_t r[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      const int a = f.axis[k];
      const int32_t o = k == 2 ? plane_offset(f, r[0], r[1], maxq) : 0;
      int32_t coded = Coder::kEnc ? (int32_t)q[3 * v + a] - pred[a] - o : 0;
      if (!c.s(m.res[k][kind][prev_class[k]], coded)) return STRATA_E_CORRUPT;
      r[k] = coded;
      if (!Coder::kEnc) {
        int64_t x = (int64_t)pred[a] + coded + o;
        if (x < 0 || x > maxq) return STRATA_E_CORRUPT;
        q[3 * v + a] = (uint16_t)x;
      }
      prev_class[k] = mag_class(coded);
    }
  }
  K.v = v;
  for (int k = 0; k < 3; ++k) K.prev_class[k] = prev_class[k];
  return v < vertex_count ? kSuspended : STRATA_OK;
}

// The same in one call (the encoder's).
template <class Coder>
strata_status geom_code(Coder& c, GeomModels& m, uint32_t vertex_count, const uint32_t* tris, const uint32_t* off,
                        const uint32_t* list, int bits, uint16_t* q, bool plane_bit = false, int plane_want = 0,
                        bool prime_field = false, uint32_t prime_want = 0) {
  GeomCursor K;
  K.init();
  uint64_t budget = kUnlimited;
  return geom_code_k(c, m, vertex_count, tris, off, list, bits, q, plane_bit, plane_want, prime_field, prime_want, K,
                     &budget);
}

}  // namespace strata
