// Geometry of the base mesh: quantized positions in vertex order, each predicted from
// already-decoded neighbours (the mean of every available parallelogram over the triangles
// the connectivity pass produced, else the mean of decoded neighbours, else the previous
// vertex) and the residual coded with context-adaptive Exp-Golomb binarization. Written once
// as a template over the coder, like conn.h.
#pragma once
#include "conn.h"

namespace strata {

// Vertex -> triangle incidence in CSR form, built from a triangle array.
// off has vertex_count + 1 entries, list has 3 * triangle_count.
static inline void build_incidence(const uint32_t* tris, uint32_t tri_count, uint32_t vertex_count,
                                   uint32_t* off, uint32_t* list) {
  for (uint32_t i = 0; i <= vertex_count; ++i) off[i] = 0;
  for (size_t i = 0; i < 3 * (size_t)tri_count; ++i) off[tris[i] + 1]++;
  for (uint32_t i = 0; i < vertex_count; ++i) off[i + 1] += off[i];
  // Fill using off[v] as a cursor, then shift back.
  for (uint32_t t = 0; t < tri_count; ++t)
    for (int j = 0; j < 3; ++j) list[off[tris[3 * t + j]]++] = t;
  for (uint32_t i = vertex_count; i > 0; --i) off[i] = off[i - 1];
  off[0] = 0;
}

struct GeomModels {
  ResidualModel res[3][3][4];  // [axis][predictor kind][magnitude class of the previous residual]
  void init() { prob_fill(*this); }
};

static inline int32_t floor_div(int64_t a, int64_t b) {
  int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return (int32_t)q;
}

// Predicts vertex v from vertices < v. Returns the predictor kind (0: none, 1: neighbour
// mean, 2: parallelograms).
static inline int geom_predict(uint32_t v, const uint32_t* tris, const uint32_t* off, const uint32_t* list,
                               const uint16_t* q, int32_t maxq, int32_t out[3]) {
  int64_t ps[3] = {0, 0, 0}, ns[3] = {0, 0, 0};
  int64_t np = 0, nn = 0;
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

// Codes the quantized positions q (3 per vertex). off/list: incidence of tris.
template <class Coder>
strata_status geom_code(Coder& c, uint32_t vertex_count, const uint32_t* tris, const uint32_t* off,
                        const uint32_t* list, int bits, uint16_t* q) {
  GeomModels m;
  m.init();
  const int32_t maxq = (int32_t)((1u << bits) - 1);
  int prev_class[3] = {0, 0, 0};
  for (uint32_t v = 0; v < vertex_count; ++v) {
    int32_t pred[3];
    int kind = geom_predict(v, tris, off, list, q, maxq, pred);
    for (int k = 0; k < 3; ++k) {
      int32_t r = Coder::kEnc ? (int32_t)q[3 * v + k] - pred[k] : 0;
      if (!c.s(m.res[k][kind][prev_class[k]], r)) return STRATA_E_CORRUPT;
      if (!Coder::kEnc) {
        int64_t x = (int64_t)pred[k] + r;
        if (x < 0 || x > maxq) return STRATA_E_CORRUPT;
        q[3 * v + k] = (uint16_t)x;
      }
      prev_class[k] = mag_class(r);
    }
  }
  return STRATA_OK;
}

}  // namespace strata
