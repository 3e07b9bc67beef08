// Vertex attributes: colors, normals (octahedral) and texture coordinates, quantized to
// integer grids and coded per level for the vertices that level adds, each predicted from
// the level's mesh (vertices with a smaller index are known, positions of the whole level
// are known). Written once as a template over the coder, over one adjacency type (AttrStar):
// the decoder walks the base mesh's incidence lists (geom.h) or the level mesh's corner lists
// (dynmesh.h); the encoder builds incidence lists from each exported level. The predictors
// depend on the sets of triangles only, never on the order of a list, so the two agree.
#pragma once
#include "dynmesh.h"
#include "format.h"
#include "geom.h"

namespace strata {

enum AttrKind : uint32_t { kAttrColor = 0, kAttrNormal = 1, kAttrUV = 2, kAttrKinds = 3 };
constexpr int kMaxAttrComponents = 8;  // color (3 or 4) + normal (2, octahedral) + uv (2)
constexpr int kMinAttrBits = 1, kMaxAttrBits = 16;

// Attribute predictors; each section names the one each channel uses.
enum AttrPredictor : uint32_t {
  kAttrPredMean = 0,       // mean of the known neighbours
  kAttrPredPara = 1,       // mean of the parallelograms over the known triangles across the star
  kAttrPredNormal = 2,     // normals: the octahedral code of the star's geometric normal
  kAttrPredNormalNeg = 3,  // normals: the same, reversed (the winding is opposite to the normals)
  kAttrPredDistance = 4,   // the known neighbours weighted by 1 / squared distance (format 2.2)
  kAttrPredAffine = 5,     // the affine map of the known triangles across the star, at v's position (format 2.9)
  // Normals, with seams (format 2.10): predictors 2 and 3 over the vertex's whole star rather
  // than the triangles whose corner uses the wedge (where a uv seam crosses a smooth normal).
  kAttrPredNormalStar = 6,
  kAttrPredNormalStarNeg = 7,
  // Texture coordinates (format 2.10): from each star triangle (v, a, b) with a, b known, v's
  // position against the edge (a, b) carried into uv space by the similarity that maps the edge
  // to its uvs; a coded bit per wedge says on which side of the edge (attr_texture).
  kAttrPredTexture = 8,
  // Texture coordinates (format 2.10): the least-squares affine map of the known neighbours'
  // uvs over their positions seen along the star normal's largest axis, at v (AttrFit).
  kAttrPredFit = 9,
  kAttrPredCount = 10
};
// The predictors from the geometry (normals only): 2, 3, 6, 7.
static inline bool attr_pred_geometric(uint32_t p) { return (p & 3) >= 2 && p < kAttrPredCount; }

struct AttrChannel {
  uint32_t kind;        // AttrKind
  uint32_t comps;       // quantized components per vertex (color 3/4, normal 2, uv 2)
  uint32_t bits;        // grid bits per component
  uint32_t offset;      // first component in a vertex's record
  float min[2], step[2];  // uv: value = min + q * step
};

struct AttrLayout {
  uint32_t count;       // channels, in kind order
  uint32_t comps;       // components per vertex, all channels
  AttrChannel ch[kAttrKinds];
};

// Channel set from the header flags (format.h; STRATA_FLAG_COLORS, _COLOR_ALPHA, _NORMALS,
// _UVS in strata/decoder.h). Bits and ranges come from the descriptor (attr_descriptor_*).

static inline uint32_t attr_components(uint32_t flags) {
  return ((flags & kFlagColors) ? ((flags & kFlagColorAlpha) ? 4u : 3u) : 0u) + ((flags & kFlagNormals) ? 2u : 0u) +
         ((flags & kFlagUVs) ? 2u : 0u);
}

static inline void attr_layout_from_flags(uint32_t flags, AttrLayout* L) {
  L->count = 0;
  L->comps = 0;
  const uint32_t kinds[3] = {kFlagColors, kFlagNormals, kFlagUVs};
  for (uint32_t k = 0; k < kAttrKinds; ++k) {
    if (!(flags & kinds[k])) continue;
    AttrChannel& c = L->ch[L->count++];
    c.kind = k;
    c.comps = k == kAttrColor ? ((flags & kFlagColorAlpha) ? 4u : 3u) : 2u;
    c.bits = 8;
    c.offset = L->comps;
    c.min[0] = c.min[1] = 0.0f;
    c.step[0] = c.step[1] = 0.0f;
    L->comps += c.comps;
  }
}

// The descriptor at the start of the base geometry packet's attribute part: per channel one
// byte of bits, and for uvs min[2] and step[2] as little-endian float32.
static inline uint32_t attr_descriptor_bytes(const AttrLayout& L) {
  uint32_t n = 0;
  for (uint32_t i = 0; i < L.count; ++i) n += 1 + (L.ch[i].kind == kAttrUV ? 16 : 0);
  return n;
}

static inline bool attr_finite(float f) { return f - f == 0.0f; }

// Reads the descriptor; false when a field is out of range (bits, a uv grid that is not
// finite or has a step that is not positive).
static inline bool attr_descriptor_read(const uint8_t* p, uint32_t size, AttrLayout* L) {
  if (size < attr_descriptor_bytes(*L)) return false;
  for (uint32_t i = 0; i < L->count; ++i) {
    AttrChannel& c = L->ch[i];
    c.bits = *p++;
    if (c.bits < (uint32_t)kMinAttrBits || c.bits > (uint32_t)kMaxAttrBits) return false;
    if (c.kind == kAttrNormal && c.bits < 2) return false;
    if (c.kind == kAttrUV) {
      for (int k = 0; k < 2; ++k) {
        c.min[k] = load_lef32(p + 4 * k);
        c.step[k] = load_lef32(p + 8 + 4 * k);
        const float top = c.min[k] + (float)((1u << c.bits) - 1) * c.step[k];
        if (!attr_finite(c.min[k]) || !attr_finite(c.step[k]) || !(c.step[k] > 0.0f) || !attr_finite(top)) return false;
      }
      p += 16;
    }
  }
  return true;
}

// Exact octahedral code of an integer direction (x, y, z), not all zero, on a grid of
// 2^bits values per component: integer arithmetic only, so every build agrees.
static inline void attr_oct_quantize_int(int64_t x, int64_t y, int64_t z, uint32_t bits, int32_t out[2]) {
  const int64_t lim = (int64_t)1 << 30;
  while (x >= lim || x <= -lim || y >= lim || y <= -lim || z >= lim || z <= -lim) {
    x /= 2;
    y /= 2;
    z /= 2;
  }
  const int64_t ax = x < 0 ? -x : x, ay = y < 0 ? -y : y, az = z < 0 ? -z : z;
  const int64_t l1 = ax + ay + az;
  const int64_t M = ((int64_t)1 << bits) - 1;
  if (l1 == 0) {
    out[0] = out[1] = (int32_t)((M + 1) / 2);
    return;
  }
  int64_t u = x, v = y;  // the point u / l1, v / l1 of the octahedron's upper half
  if (z < 0) {
    u = (l1 - ay) * (x < 0 ? -1 : 1);
    v = (l1 - ax) * (y < 0 ? -1 : 1);
  }
  // round((u / l1 + 1) / 2 * M) = floor(((u + l1) * M * 2 + 2 * l1) / (4 * l1))
  out[0] = (int32_t)floor_div(2 * (u + l1) * M + 2 * l1, 4 * l1);
  out[1] = (int32_t)floor_div(2 * (v + l1) * M + 2 * l1, 4 * l1);
}

// Scales x to unit length in place (Newton's square root: no libm); a zero vector becomes
// fallback.
static inline void attr_normalize3(float* x, const float* fallback) {
  const float len2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
  if (!(len2 > 1e-12f)) {
    for (int k = 0; k < 3; ++k) x[k] = fallback[k];
    return;
  }
  float r = len2 < 1.0f ? 1.0f : len2;
  for (int i = 0; i < 30; ++i) {
    const float nr = 0.5f * (r + len2 / r);
    if (nr >= r) break;  // converged (Newton decreases monotonically from above)
    r = nr;
  }
  for (int k = 0; k < 3; ++k) x[k] /= r;
}

// The unit vector of an octahedral code (float; export only).
static inline void attr_oct_dequantize(const uint16_t* q, uint32_t bits, float out[3]) {
  const float M = (float)((1u << bits) - 1);
  float u = (float)q[0] / M * 2.0f - 1.0f, v = (float)q[1] / M * 2.0f - 1.0f;
  const float au = u < 0 ? -u : u, av = v < 0 ? -v : v;
  const float z = 1.0f - au - av;
  if (z < 0) {
    const float nu = (1.0f - av) * (u < 0 ? -1.0f : 1.0f), nv = (1.0f - au) * (v < 0 ? -1.0f : 1.0f);
    u = nu;
    v = nv;
  }
  out[0] = u;
  out[1] = v;
  out[2] = z;
  static const float up[3] = {0.0f, 0.0f, 1.0f};
  attr_normalize3(out, up);  // the L1 norm is 1: never the zero vector
}

// The adjacency the attribute code walks: incidence lists (off, list: the base mesh, and the
// encoder's exported levels; csr_star) or a level mesh's corner lists (m; dyn_star). One type
// for both, so that each attribute function is compiled once (the two give the triangles
// around a vertex in different orders; the predictors depend on the sets only).
struct AttrStar {
  const uint32_t* tri;
  const uint32_t* off;
  const uint32_t* list;
  const DynMesh* m;  // not null: its corner lists
  template <class F>
  void each(uint32_t v, F f) const {
    if (m) {
      for (uint32_t c = m->vfirst[v]; c != kNone; c = m->corner_next[c]) f(c / 3);
    } else {
      for (uint32_t i = off[v]; i < off[v + 1]; ++i) f(list[i]);
    }
  }
};
static inline AttrStar csr_star(const uint32_t* tri, const uint32_t* off, const uint32_t* list) {
  return AttrStar{tri, off, list, nullptr};
}
static inline AttrStar dyn_star(const uint32_t* tri, const DynMesh* m) { return AttrStar{tri, nullptr, nullptr, m}; }

// The weight of neighbour a in the distance predictor: 2^36 / (1 + its squared grid distance
// to v), in integers (every build agrees).
static inline uint64_t attr_distance_weight(const uint16_t* q, uint32_t v, uint32_t a) {
  uint64_t d2 = 1;
  for (int k = 0; k < 3; ++k) {
    const int64_t d = (int64_t)q[3 * (size_t)a + k] - q[3 * (size_t)v + k];
    d2 += (uint64_t)(d * d);
  }
  return ((uint64_t)1 << 36) / d2;
}

// kAttrPredAffine: the value at v of the affine map that takes the positions of a, b and z to
// their values (ua, ub, uz): with e1 = b - a, e2 = z - a, d = v - a (positions, all three
// shifted right by the bits their largest component has beyond 14), d's projection on the
// plane of e1 and e2 is alpha e1 + beta e2 (the normal equations, det = |e1|^2 |e2|^2 -
// (e1.e2)^2), and the value is ua + alpha (ub - ua) + beta (uz - ua). alpha and beta in 16
// fraction bits (the three terms shifted alike to at most 30 bits first), each clamped to
// +-16. Integer arithmetic throughout (no product passes 2^61). Adds the n components of
// the value, times 2^16 and clamped to the grid [0, maxv], into acc (so that no star makes the
// sums pass 2^62); false for a degenerate triangle (det <= 0).
static inline bool attr_affine(const uint16_t* q, uint32_t v, uint32_t a, uint32_t b, uint32_t z,
                               const uint16_t* ua, const uint16_t* ub, const uint16_t* uz, uint32_t n,
                               int32_t maxv, int64_t* acc) {
  int32_t e1[3], e2[3], d[3];  // (differences of 16-bit coordinates)
  uint64_t mx = 0;
  for (int k = 0; k < 3; ++k) {
    const int32_t pa = q[3 * (size_t)a + k];
    e1[k] = (int32_t)q[3 * (size_t)b + k] - pa;
    e2[k] = (int32_t)q[3 * (size_t)z + k] - pa;
    d[k] = (int32_t)q[3 * (size_t)v + k] - pa;
    mx |= abs64(e1[k]) | abs64(e2[k]) | abs64(d[k]);
  }
  const int sh = bit_length64(mx) > 14 ? bit_length64(mx) - 14 : 0;
  // Below 2^14 after the shift, so each sum of three products is below 3 * 2^28 (32 bits), and
  // each product of two of them fits 64 bits.
  int32_t g11 = 0, g22 = 0, g12 = 0, r1 = 0, r2 = 0;
  for (int k = 0; k < 3; ++k) {
    const int32_t x1 = (int32_t)floor_shift(e1[k], sh), x2 = (int32_t)floor_shift(e2[k], sh),
                  y = (int32_t)floor_shift(d[k], sh);
    g11 += x1 * x1;
    g22 += x2 * x2;
    g12 += x1 * x2;
    r1 += x1 * y;
    r2 += x2 * y;
  }
  int64_t det = (int64_t)g11 * g22 - (int64_t)g12 * g12, na = (int64_t)r1 * g22 - (int64_t)r2 * g12,
          nb = (int64_t)r2 * g11 - (int64_t)r1 * g12;
  const int s2 = bit_length64(abs64(na) | abs64(nb) | abs64(det));
  if (s2 > 30) {
    det = floor_shift(det, s2 - 30);
    na = floor_shift(na, s2 - 30);
    nb = floor_shift(nb, s2 - 30);
  }
  if (det <= 0) return false;
  constexpr int64_t kLim = (int64_t)1 << 20;
  int64_t al64 = floor_div64(na * 65536, det), be64 = floor_div64(nb * 65536, det);
  const int32_t al = (int32_t)(al64 < -kLim ? -kLim : al64 > kLim ? kLim : al64);
  const int32_t be = (int32_t)(be64 < -kLim ? -kLim : be64 > kLim ? kLim : be64);
  const int64_t hi = (int64_t)maxv * 65536;
  for (uint32_t k = 0; k < n; ++k) {
    const int64_t y = (int64_t)ua[k] * 65536 + (int64_t)al * ((int32_t)ub[k] - ua[k]) + (int64_t)be * ((int32_t)uz[k] - ua[k]);
    acc[k] += y < 0 ? 0 : y > hi ? hi : y;
  }
  return true;
}

// floor(sqrt(x)), bit by bit.
static inline uint64_t isqrt64(uint64_t x) {
  uint64_t r = 0, bit = (uint64_t)1 << 62;
  while (bit > x) bit >>= 2;
  for (; bit; bit >>= 2) {
    if (x >= r + bit) {
      x -= r + bit;
      r = (r >> 1) + bit;
    } else {
      r >>= 1;
    }
  }
  return r;
}

// kAttrPredTexture's ratio of a uv channel's two steps, step[1] / step[0], in 12 fraction bits,
// within [2^8, 2^16] (4096 when a step is not positive): the quarter turn of a uv difference
// is taken in uv units, where the grid's two steps may differ.
static inline int64_t attr_uv_ratio(const AttrChannel& ch) {
  if (!(ch.step[0] > 0.0f) || !(ch.step[1] > 0.0f)) return 4096;
  const float r = ch.step[1] / ch.step[0] * 4096.0f + 0.5f;  // (IEEE single: the same everywhere)
  return !(r >= 256.0f) ? 256 : r > 65536.0f ? 65536 : (int64_t)(int32_t)r;
}

// kAttrPredTexture: the uv of v from the triangle (v, a, b), a and b known (ua, ub), in the
// manner of Draco's portable texture coordinate predictor. With e = b - a and d = v - a
// (positions, both shifted right by the bits their largest component has beyond 12), v's foot
// on the edge is a + (d.e / e.e) e, at distance |d x e| / |e| from it; in uv space the foot is
// ua + (d.e / e.e)(ub - ua), and v lies |d x e| / |e|^2 times (ub - ua), turned a quarter in
// uv units (rho: attr_uv_ratio), from it, on one side or the other: side 0 turns (du, dv) into
// (dv rho, -du / rho), side 1 into the opposite. Integer arithmetic (no product passes 2^61;
// |d x e| is isqrt64 of its square norm); each side's value rounded and clamped to [0, maxv],
// added into acc[2 * side + k]. False for a degenerate edge (e = 0 after the shift).
static inline bool attr_texture(const uint16_t* q, uint32_t v, uint32_t a, uint32_t b, const uint16_t* ua,
                                const uint16_t* ub, int32_t maxv, int64_t rho, int64_t acc[4]) {
  int32_t e[3], d[3];  // (differences of 16-bit coordinates)
  uint64_t mx = 0;
  for (int k = 0; k < 3; ++k) {
    const int32_t pa = q[3 * (size_t)a + k];
    e[k] = (int32_t)q[3 * (size_t)b + k] - pa;
    d[k] = (int32_t)q[3 * (size_t)v + k] - pa;
    mx |= abs64(e[k]) | abs64(d[k]);
  }
  const int sh = bit_length64(mx) > 12 ? bit_length64(mx) - 12 : 0;
  int32_t es[3], ds[3];  // (below 2^12 after the shift: every sum of products fits 32 bits)
  int32_t e2 = 0, dot = 0;
  for (int k = 0; k < 3; ++k) {
    es[k] = (int32_t)floor_shift(e[k], sh);
    ds[k] = (int32_t)floor_shift(d[k], sh);
    e2 += es[k] * es[k];
    dot += ds[k] * es[k];
  }
  if (e2 == 0) return false;
  uint64_t c2 = 0;
  for (int k = 0; k < 3; ++k) {
    const int k1 = k == 2 ? 0 : k + 1, k2 = k == 0 ? 2 : k - 1;
    const int32_t c = ds[k1] * es[k2] - ds[k2] * es[k1];
    c2 += (uint64_t)((int64_t)c * c);
  }
  const int64_t len = (int64_t)isqrt64(c2);
  // Per side (i >> 1) and component (i & 1): (ua ((e.e) - (d.e)) + ub (d.e)) / (e.e) plus the
  // turned difference, in a common denominator (e.e) * scale[k].
  const int64_t du = (int64_t)ub[0] - ua[0], dv = (int64_t)ub[1] - ua[1];
  const int64_t scale[2] = {4096, rho}, turned[2] = {dv * rho, -du * 4096}, diff[2] = {du, dv};
  for (int i = 0; i < 4; ++i) {
    const int k = i & 1;
    const int64_t den = (int64_t)e2 * scale[k];
    const int64_t num = ((int64_t)ua[k] * e2 + (int64_t)dot * diff[k]) * scale[k] + ((i >> 1) ? -turned[k] : turned[k]) * len;
    const int64_t y = floor_div64(2 * num + den, 2 * den);
    acc[i] += y < 0 ? 0 : y > maxv ? maxv : y;
  }
  return true;
}

// Header bit 17 (kFlagWedgeRepeats): whether a channel of an extra wedge repeats the value of
// one of its vertex's earlier wedges, by channel kind, and which (when there are two or more).
struct WedgeRepeatModels {
  Prob rep[kAttrKinds];
  UintModelN<9> which;  // below 255 (kMaxWedgesPerVertex)
};

// The values of a stream with seams (attr_code_wedges): wedge 0 of every vertex in val, the
// others in xval. repeats: header bit 17's models, else null. Without seams (vertex_values:
// xoff null) one record per vertex, which every corner uses: the attribute code is compiled
// once for both.
struct WedgeView {
  uint16_t* val;   // wedge 0 of every vertex (stride S)
  uint16_t* xval;  // the extra wedges
  uint32_t* xoff;  // V + 1
  uint8_t* cw;     // 3T
  uint32_t S;      // components per record
  WedgeRepeatModels* repeats;
  // Header bit 21 (wedge history), else null: per corner slot (3T), the wedge it had and the
  // low 8 bits of its vertex when it was last coded, kWedgeUncoded and 0 until then
  // (wedge_history_store).
  // The decoder's hcw is cw itself (a corner reads its slot's history before it codes over it);
  // the encoder keeps a copy, which it stores into once a level's section is final.
  uint8_t* hcw = nullptr;
  uint8_t* htag = nullptr;
  uint16_t* rec(uint32_t v, uint32_t x) const {
    return x == 0 ? val + (size_t)v * S : xval + (size_t)(xoff[v] + x - 1) * S;
  }
  uint32_t wedges(uint32_t v) const { return xoff ? xoff[v + 1] - xoff[v] + 1 : 1u; }
  // The wedge corner j of triangle t uses.
  uint32_t at(const uint32_t* tri, uint32_t t, uint32_t j) const {
    if (!xoff) return 0;
    const uint32_t v = tri[3 * (size_t)t + j];
    return xoff[v + 1] != xoff[v] ? cw[3 * (size_t)t + j] : 0u;
  }
};
static inline WedgeView vertex_values(uint16_t* val, uint32_t S) { return WedgeView{val, nullptr, nullptr, nullptr, S, nullptr}; }

static inline uint32_t tri_corner(const uint32_t* tv, uint32_t v) { return tv[0] == v ? 0 : tv[1] == v ? 1 : 2; }

// floor(num * 2^e / den) for den > 0, clamped to +-2^34: num and den first floor-shifted to at
// most 30 bits (e adjusted); above e = 32 the sign of num decides.
static inline int64_t attr_ratio_pow2(int64_t num, int64_t den, int e) {
  constexpr int64_t kLim = (int64_t)1 << 34;
  const int sn = bit_length64(abs64(num)) - 30, sd = bit_length64((uint64_t)den) - 30;
  if (sn > 0) num = floor_shift(num, sn), e += sn;
  if (sd > 0) den >>= sd, e -= sd;
  int64_t y;
  if (e > 32) y = num > 0 ? kLim : num < 0 ? -kLim : 0;
  else if (e >= 0) y = floor_div64(num * ((int64_t)1 << e), den);
  else y = floor_shift(floor_div64(num, den), -e > 63 ? 63 : -e);
  return y < -kLim ? -kLim : y > kLim ? kLim : y;
}

// kAttrPredFit: sums over the known neighbours n of v (each time a star triangle names one: a
// neighbour in two triangles counts twice) of d = q_n - q_v and of the uv values u, then
// (solve) with (x, y) the two components of d other than the largest axis of the star normal
// N (the first such), the affine map u ~ c + alpha x + beta y by least squares, whose c is the
// prediction. With centred sums (n-scaled: Cxx = n Sxx - Sx^2, Cxu = n Sxu - Sx Su, ...),
// Cxx, Cyy, Cxy floor-shifted together to 30 bits (s1), Cxu, Cyu together (s2), D = Cxx Cyy -
// Cxy^2: alpha = (Cxu Cyy - Cyu Cxy) / D and beta = (Cyu Cxx - Cxu Cxy) / D, each in 16
// fraction bits (attr_ratio_pow2 with e = 16 + s2 - s1), and c = floor((2^16 Su - alpha Sx -
// beta Sy + 2^15 n) / (2^16 n)), clamped to the grid. At most 256 neighbours (|d| < 2^16, so
// no sum passes 2^49 and no product 2^61); fewer than 3, more than 256 or D <= 0: false (the
// mean's rule then applies).
struct AttrFit {
  int32_t n, s[3], su[2];  // (|s| and su below 2^24)
  int64_t ss[3][3], sd[3][2];
  void init() { STRATA_MEMSET(this, 0, sizeof *this); }
  void add(const uint16_t* q, uint32_t v, uint32_t nb, const uint16_t* u) {
    if (n > 256 || ++n > 256) return;  // (n stops at 257: solve refuses it)
    int32_t d[3];
    for (int k = 0; k < 3; ++k) d[k] = (int32_t)q[3 * (size_t)nb + k] - q[3 * (size_t)v + k];
    for (int k = 0; k < 3; ++k) {
      s[k] += d[k];
      for (int l = 0; l < 3; ++l) ss[k][l] += (int64_t)d[k] * d[l];
      for (int c = 0; c < 2; ++c) sd[k][c] += (int64_t)d[k] * u[c];
    }
    for (int c = 0; c < 2; ++c) su[c] += u[c];
  }
  bool solve(uint64_t nx, uint64_t ny, uint64_t nz, int32_t maxv, int32_t* out) const {
    if (n < 3 || n > 256) return false;
    const uint64_t an[3] = {abs64((int64_t)nx), abs64((int64_t)ny), abs64((int64_t)nz)};
    const int A = an[1] > an[0] ? (an[2] > an[1] ? 2 : 1) : an[2] > an[0] ? 2 : 0;
    const int i = A == 0 ? 1 : 0, j = A == 2 ? 1 : 2;
    const int64_t gx = n * ss[i][i] - (int64_t)s[i] * s[i], gy = n * ss[j][j] - (int64_t)s[j] * s[j],
                  gxy = n * ss[i][j] - (int64_t)s[i] * s[j];
    const int b1 = bit_length64(abs64(gx) | abs64(gy) | abs64(gxy)), s1 = b1 > 30 ? b1 - 30 : 0;
    const int32_t cxx = (int32_t)floor_shift(gx, s1), cyy = (int32_t)floor_shift(gy, s1), cxy = (int32_t)floor_shift(gxy, s1);
    const int64_t D = (int64_t)cxx * cyy - (int64_t)cxy * cxy;
    if (D <= 0) return false;
    for (int c = 0; c < 2; ++c) {
      const int64_t vx = n * sd[i][c] - (int64_t)s[i] * su[c], vy = n * sd[j][c] - (int64_t)s[j] * su[c];
      const int b2 = bit_length64(abs64(vx) | abs64(vy)), s2 = b2 > 30 ? b2 - 30 : 0;
      const int32_t cxu = (int32_t)floor_shift(vx, s2), cyu = (int32_t)floor_shift(vy, s2);
      const int64_t al = attr_ratio_pow2((int64_t)cxu * cyy - (int64_t)cyu * cxy, D, 16 + s2 - s1);
      const int64_t be = attr_ratio_pow2((int64_t)cyu * cxx - (int64_t)cxu * cxy, D, 16 + s2 - s1);
      const int64_t y = floor_div64((int64_t)su[c] * 65536 - al * s[i] - be * s[j] + (int64_t)n * 32768, (int64_t)n * 65536);
      out[c] = (int32_t)(y < 0 ? 0 : y > maxv ? maxv : y);
    }
    return true;
  }
};

// Predicts channel ch of wedge x of vertex v from vertices < v, over the star triangles whose
// corner at v uses x (every triangle without seams), each neighbour's value the wedge its corner
// in that triangle uses. A parallelogram across edge (a, b) counts only when a and b use the
// same wedges in both triangles (one chart). Without neighbours: wedge 0's value for an extra
// wedge, else the previous vertex's (the grid centre for vertex 0). q: the level's positions.
// Vals: WedgeView (with or without seams). *work counts the triangles visited.
// kAttrPredTexture: out gets side 0's value and alt side 1's (true), unless no star triangle
// gives one (false: out is the fallback below, and no side is coded).
template <class Star, class Vals>
static inline bool attr_predict(const Star& s, const uint16_t* q, const Vals& W, const AttrChannel& ch, uint32_t pred,
                                uint32_t v, uint32_t x, int32_t* out, uint64_t* work, int32_t* alt = nullptr) {
  const uint32_t* tri = s.tri;
  const int32_t maxv = (int32_t)((1u << ch.bits) - 1);
  const uint32_t n = ch.comps, o = ch.offset;
  // (psum: with kAttrPredAffine, the affine values times 2^16; with kAttrPredTexture, side 0's
  // values in [0, 2), side 1's in [2, 4))
  int64_t sum[4] = {0, 0, 0, 0}, psum[4] = {0, 0, 0, 0};
  uint64_t nx = 0, ny = 0, nz = 0;
  uint64_t wsum[4] = {0, 0, 0, 0}, wtot = 0;
  uint32_t cnt = 0, np = 0, star = 0;
  uint64_t w = 0;
  const bool geometric = attr_pred_geometric(pred) || pred == kAttrPredFit, whole = pred == kAttrPredNormalStar || pred == kAttrPredNormalStarNeg;
  AttrFit fit;
  fit.init();
  const int64_t rho = pred == kAttrPredTexture ? attr_uv_ratio(ch) : 0;
  s.each(v, [&](uint32_t t) {
    ++w;
    const uint32_t* tv = tri + 3 * (size_t)t;
    const uint32_t j = tri_corner(tv, v);
    const bool mine = W.at(tri, t, j) == x;
    if (!mine && !whole) return;
    const uint32_t ja = (j + 1) % 3, jb = (j + 2) % 3, a = tv[ja], b = tv[jb];
    if (geometric) {
      const int64_t ex = (int64_t)q[3 * (size_t)a] - q[3 * (size_t)v], ey = (int64_t)q[3 * (size_t)a + 1] - q[3 * (size_t)v + 1],
                    ez = (int64_t)q[3 * (size_t)a + 2] - q[3 * (size_t)v + 2];
      const int64_t fx = (int64_t)q[3 * (size_t)b] - q[3 * (size_t)v], fy = (int64_t)q[3 * (size_t)b + 1] - q[3 * (size_t)v + 1],
                    fz = (int64_t)q[3 * (size_t)b + 2] - q[3 * (size_t)v + 2];
      nx += (uint64_t)(ey * fz - ez * fy);
      ny += (uint64_t)(ez * fx - ex * fz);
      nz += (uint64_t)(ex * fy - ey * fx);
      ++star;
    }
    if (!mine) return;
    const uint32_t wa = W.at(tri, t, ja), wb = W.at(tri, t, jb);
    if (pred == kAttrPredDistance) {
      const uint32_t nbs[2] = {a, b}, nws[2] = {wa, wb};
      for (int i = 0; i < 2; ++i) {
        if (nbs[i] >= v) continue;
        const uint64_t wt = attr_distance_weight(q, v, nbs[i]);
        const uint16_t* r = W.rec(nbs[i], nws[i]);
        for (uint32_t k = 0; k < n; ++k) wsum[k] += wt * r[o + k];
        wtot += wt;
      }
    }
    if (a < v) {
      const uint16_t* r = W.rec(a, wa);
      for (uint32_t k = 0; k < n; ++k) sum[k] += r[o + k];
      ++cnt;
    }
    if (b < v) {
      const uint16_t* r = W.rec(b, wb);
      for (uint32_t k = 0; k < n; ++k) sum[k] += r[o + k];
      ++cnt;
    }
    if (pred == kAttrPredFit) {
      if (a < v) fit.add(q, v, a, W.rec(a, wa) + o);
      if (b < v) fit.add(q, v, b, W.rec(b, wb) + o);
      return;
    }
    if (pred == kAttrPredTexture) {
      if (a < v && b < v) np += attr_texture(q, v, a, b, W.rec(a, wa) + o, W.rec(b, wb) + o, maxv, rho, psum) ? 1 : 0;
      return;
    }
    if ((pred != kAttrPredPara && pred != kAttrPredAffine) || a >= v || b >= v) return;
    // Across edge (a, b): the known third vertex with the smallest index, in the triangle with
    // the smallest index (order-free: both sides number the triangles alike).
    uint32_t z = kNone, tz = kNone;
    s.each(a, [&](uint32_t t2) {
      ++w;
      if (t2 == t) return;
      const uint32_t* sv = tri + 3 * (size_t)t2;
      const uint32_t c = tri_third(sv, a, b);
      if (c != kNone && c < v && (c < z || (c == z && t2 < tz))) z = c, tz = t2;  // ties: the smaller triangle
    });
    if (z == kNone) return;
    const uint32_t* zv = tri + 3 * (size_t)tz;
    if (W.at(tri, tz, tri_corner(zv, a)) != wa || W.at(tri, tz, tri_corner(zv, b)) != wb) return;  // another chart
    const uint16_t *ra = W.rec(a, wa), *rb = W.rec(b, wb), *rz = W.rec(z, W.at(tri, tz, tri_corner(zv, z)));
    if (pred == kAttrPredAffine) {
      np += attr_affine(q, v, a, b, z, ra + o, rb + o, rz + o, n, maxv, psum) ? 1 : 0;
      return;
    }
    for (uint32_t k = 0; k < n; ++k) psum[k] += (int64_t)ra[o + k] + rb[o + k] - rz[o + k];
    ++np;
  });
  *work += w;
  if (pred == kAttrPredFit && fit.solve(nx, ny, nz, maxv, out)) return false;
  if (attr_pred_geometric(pred) && star < (1u << 24) && (nx | ny | nz) != 0) {
    const int64_t sg = (pred & 1) ? -1 : 1;
    attr_oct_quantize_int(sg * (int64_t)nx, sg * (int64_t)ny, sg * (int64_t)nz, ch.bits, out);
    return false;
  }
  if (np && pred == kAttrPredTexture) {
    for (uint32_t k = 0; k < 2; ++k) {
      out[k] = (int32_t)floor_div(2 * psum[k] + np, 2 * (int64_t)np);  // (means of values on the grid)
      alt[k] = (int32_t)floor_div(2 * psum[2 + k] + np, 2 * (int64_t)np);
    }
    return true;
  }
  for (uint32_t k = 0; k < n; ++k) {
    int64_t y;
    if (pred == kAttrPredDistance && 2 * wtot != 0) y = (int64_t)((2 * wsum[k] + wtot) / (2 * wtot));
    else if (np && pred == kAttrPredAffine) y = floor_div64(psum[k] + (int64_t)np * 32768, (int64_t)np * 65536);
    else if (np) y = floor_div(2 * psum[k] + np, 2 * (int64_t)np);
    else if (cnt) y = floor_div(2 * sum[k] + cnt, 2 * (int64_t)cnt);
    else if (x > 0) y = W.rec(v, 0)[o + k];
    else if (v > 0) y = W.rec(v - 1, 0)[o + k];
    else y = (maxv + 1) / 2;
    out[k] = (int32_t)(y < 0 ? 0 : y > maxv ? maxv : y);
  }
  return false;
}

// Triangle visits one attribute section may spend (a hostile stream meets E_LIMIT; the encoder
// refuses a mesh that would need more).
static inline uint64_t attr_work_limit(uint64_t V, uint64_t T) { return 4096 * (V + T) + (1u << 20); }

// The adaptive models of the attribute sections, kept from level to level.
struct AttrModels {
  UintModel pred;
  SintModel res[kMaxAttrComponents][4];  // [component][magnitude class of the previous residual]
  Prob side[2];  // kAttrPredTexture's side bit [the channel's previous one in the section]
  void init() { prob_fill(*this); }
};

// How a section codes the normal channel (kFlagNormalsLast, format.h).
enum AttrNormalMode : uint32_t {
  kNormalsCoded = 0,    // like the other channels: the values of vertices [first, last)
  kNormalsPreview = 1,  // a level before the last: only the predictor, 2 or 3, which orients the
                        // computed normals (attr_normal_previews); no values
  kNormalsAll = 2,      // the last level: the values of every vertex, [0, last)
  kNormalsOnly = 3      // a normals packet (kFlagNormalParts): kNormalsAll's values, of the
                        // normal channel only (from the cursor's vertex on)
};

// Codes the values of vertices [first, last): per channel its predictor, then every vertex's
// components (with seams: of each of its wedges, in order). preds: per channel, the encoder's
// choice in, the decoder's out. The encoder's records hold every vertex; the decoder writes
// [first, last) (the normals of [0, last) with kNormalsAll, none with kNormalsPreview).
// Where an attribute section is (resumable decoding, format.h): the channel, the next vertex,
// the residual contexts of the channel so far.
struct AttrCursor {
  uint32_t ci, v;
  int open, side;
  int prev[4];
  void init() {
    ci = v = 0;
    open = side = 0;
    prev[0] = prev[1] = prev[2] = prev[3] = 0;
  }
};

// The same, resumable: one budget unit per vertex; it pauses between vertices.
template <class Coder, class Star, class Vals>
strata_status attr_code_values_k(Coder& c, const Star& s, const uint16_t* q, const AttrLayout& L, AttrModels& md,
                                 const Vals& W, uint32_t first, uint32_t last, uint32_t* preds, uint64_t* work,
                                 uint64_t work_limit, uint32_t nmode, AttrCursor& K, uint64_t* budget) {
  for (; K.ci < L.count; ++K.ci) {
    const uint32_t ci = K.ci;
    const AttrChannel& ch = L.ch[ci];
    const uint32_t mode = ch.kind == kAttrNormal ? nmode : kNormalsCoded;
    if (nmode == kNormalsOnly && ch.kind != kAttrNormal) continue;
    if (!K.open) {
      uint32_t p = Coder::kEnc ? preds[ci] : 0;
      if (!c.u(md.pred, p) || p >= kAttrPredCount) return STRATA_E_CORRUPT;
      const bool geometric = attr_pred_geometric(p);
      if (ch.kind != kAttrNormal && geometric) return STRATA_E_CORRUPT;
      if (ch.kind != kAttrUV && (p == kAttrPredTexture || p == kAttrPredFit)) return STRATA_E_CORRUPT;
      preds[ci] = p;
      if (mode == kNormalsPreview) {
        if (!geometric) return STRATA_E_CORRUPT;
        continue;
      }
      K.open = 1;
      K.v = mode >= kNormalsAll ? 0 : first;
      K.prev[0] = K.prev[1] = K.prev[2] = K.prev[3] = 0;
      K.side = 0;
    }
    const uint32_t p = preds[ci];
    const int32_t maxv = (int32_t)((1u << ch.bits) - 1);
    int* const prev = K.prev;
    for (; K.v < last; ++K.v) {
      if (*budget == 0) return kSuspended;
      --*budget;
      const uint32_t v = K.v;
      for (uint32_t x = 0; x < W.wedges(v); ++x) {
        if (x > 0 && W.repeats) {
          // Header bit 17: the channel of this wedge may repeat an earlier wedge's (the first
          // such wedge, by the encoder), which is then copied; no residual.
          uint32_t y = kNone;
          if constexpr (Coder::kEnc) {
            const uint16_t* mine = W.rec(v, x) + ch.offset;
            for (uint32_t j = 0; j < x && y == kNone; ++j) {
              const uint16_t* theirs = W.rec(v, j) + ch.offset;
              uint32_t k = 0;
              while (k < ch.comps && theirs[k] == mine[k]) ++k;
              if (k == ch.comps) y = j;
            }
          }
          int r = y != kNone;
          c.b(W.repeats->rep[ch.kind], r);
          if (r) {
            uint32_t yy = Coder::kEnc ? y : 0;
            if (x > 1 && (!c.u(W.repeats->which, yy) || yy >= x)) return STRATA_E_CORRUPT;
            if (!Coder::kEnc) STRATA_MEMCPY(W.rec(v, x) + ch.offset, W.rec(v, yy) + ch.offset, 2 * ch.comps);
            continue;
          }
        }
        int32_t pr[4], alt[4];
        const bool sided = attr_predict(s, q, W, ch, p, v, x, pr, work, alt);
        if (*work > work_limit) return STRATA_E_LIMIT;
        uint16_t* rec = W.rec(v, x);
        if (sided) {  // kAttrPredTexture: the side (the encoder's: the nearer value)
          int side = 0;
          if constexpr (Coder::kEnc) {
            int64_t e0 = 0, e1 = 0;
            for (uint32_t k = 0; k < 2; ++k) {
              const int64_t y = rec[ch.offset + k];
              e0 += (y - pr[k]) * (y - pr[k]);
              e1 += (y - alt[k]) * (y - alt[k]);
            }
            side = e1 < e0;
          }
          c.b(md.side[K.side], side);
          K.side = side;
          if (side) pr[0] = alt[0], pr[1] = alt[1];
        }
        for (uint32_t k = 0; k < ch.comps; ++k) {
          uint16_t* y = rec + ch.offset + k;
          int32_t r = Coder::kEnc ? (int32_t)*y - pr[k] : 0;
          if (!c.s(md.res[ch.offset + k][prev[k]], r)) return STRATA_E_CORRUPT;
          if (!Coder::kEnc) {
            const int64_t z = (int64_t)pr[k] + r;
            if (z < 0 || z > maxv) return STRATA_E_CORRUPT;
            *y = (uint16_t)z;
          }
          prev[k] = mag_class(r);
        }
      }
    }
    K.open = 0;
  }
  return STRATA_OK;
}

template <class Coder, class Star, class Vals>
strata_status attr_code_values(Coder& c, const Star& s, const uint16_t* q, const AttrLayout& L, AttrModels& md,
                               const Vals& W, uint32_t first, uint32_t last, uint32_t* preds, uint64_t* work,
                               uint64_t work_limit, uint32_t nmode = kNormalsCoded) {
  AttrCursor K;
  K.init();
  uint64_t budget = kUnlimited;
  return attr_code_values_k(c, s, q, L, md, W, first, last, preds, work, work_limit, nmode, K, &budget);
}

// kFlagNormalParts (2.12): the section of one normals packet. It starts with how many vertices
// it codes, n (part_count_code over the vertices left; the encoder gives it), then the normal
// channel's values of those vertices (with seams: of each of their wedges) as the last level's
// section codes them without parts (kNormalsAll). The first packet codes the channel's
// predictor first (in preds, per channel as in attr_code_values_k: the encoder's in, the
// decoder's out); the contexts (K) and the models go on from one packet to the next. K starts
// from init() at the first packet. *done: the last vertex, V - 1, is coded. Resumable as
// attr_code_values_k: *part_end is kNone at a packet's start, then the end of its vertices
// until the packet is done, so that a call that returns kSuspended goes on from there.
template <class Coder, class Star, class Vals>
strata_status attr_code_normal_part(Coder& c, const Star& s, const uint16_t* q, const AttrLayout& L, AttrModels& md,
                                    const Vals& W, uint32_t V, uint32_t* preds, uint64_t* work, uint64_t work_limit,
                                    AttrCursor& K, uint32_t n, bool* done, uint32_t* part_end, uint64_t* budget) {
  *done = false;
  if (*part_end == kNone) {
    if (!part_count_code(c, V - K.v, &n)) return STRATA_E_CORRUPT;
    K.ci = 0;
    K.open = K.v > 0;  // (the first packet opens the channel: its predictor)
    *part_end = K.v + n;
  }
  const strata_status st =
      attr_code_values_k(c, s, q, L, md, W, 0, *part_end, preds, work, work_limit, kNormalsOnly, K, budget);
  if (st == kSuspended) return st;
  *part_end = kNone;
  *done = K.v == V;
  return st;
}

// The attribute section of vertices [first, last) of a stream without seams.
template <class Coder, class Star>
strata_status attr_code(Coder& c, const Star& s, const uint16_t* q, const AttrLayout& L, AttrModels& md, uint16_t* val,
                        uint32_t first, uint32_t last, uint32_t* preds, uint64_t* work, uint64_t work_limit,
                        uint32_t nmode = kNormalsCoded) {
  return attr_code_values(c, s, q, L, md, vertex_values(val, L.comps), first, last, preds, work, work_limit, nmode);
}

// The normals a level before the last shows with kFlagNormalsLast: for every vertex of [0, n),
// in order, the octahedral code of its star's area-weighted normal in that level (predictor
// pred, 2 or 3: the orientation the section names), the very value attr_predict gives, written
// into the normal channel of val. A star without area gets attr_predict's fallback: the mean of
// its neighbours' values of this pass (smaller indices), so nothing older is read.
// attr_normal_previews_range: the same for [from, to), after [0, from) (the decoder computes
// [0, n) in pieces when its work budget runs out). With seams (kFlagSeamNormals; xoff and xval
// as in WedgeView, else null) every extra wedge of the vertex gets the same value: the star is
// the vertex's whole star, so a uv seam shows no crease in a coarse level's shading.
template <class Star>
static inline void attr_normal_previews_range(const Star& s, const uint16_t* q, const AttrLayout& L, uint16_t* val,
                                              uint32_t from, uint32_t to, uint32_t pred, uint64_t* work,
                                              const uint32_t* xoff = nullptr, uint16_t* xval = nullptr) {
  for (uint32_t i = 0; i < L.count; ++i) {
    const AttrChannel& ch = L.ch[i];
    if (ch.kind != kAttrNormal) continue;
    const WedgeView W = vertex_values(val, L.comps);
    for (uint32_t v = from; v < to; ++v) {
      int32_t out[2];
      attr_predict(s, q, W, ch, pred, v, 0, out, work);
      uint16_t* r = val + (size_t)v * L.comps + ch.offset;
      r[0] = (uint16_t)out[0];
      r[1] = (uint16_t)out[1];
      if (xoff)
        for (uint32_t x = xoff[v]; x < xoff[v + 1]; ++x) {
          uint16_t* e = xval + (size_t)x * L.comps + ch.offset;
          e[0] = (uint16_t)out[0];
          e[1] = (uint16_t)out[1];
        }
    }
  }
}

template <class Star>
static inline void attr_normal_previews(const Star& s, const uint16_t* q, const AttrLayout& L, uint16_t* val, uint32_t n,
                                        uint32_t pred, uint64_t* work, const uint32_t* xoff = nullptr,
                                        uint16_t* xval = nullptr) {
  attr_normal_previews_range(s, q, L, val, 0, n, pred, work, xoff, xval);
}

// ---- Attribute seams (kFlagWedges) -----------------------------------------------------------
// A vertex carries 1 + e wedges, each a full attribute record: wedge 0 in val, the e extra ones
// in xval at xoff[v] .. xoff[v] + e - 1 (xoff: prefix sums over the vertices, xoff[0] = 0).
// Every corner of a vertex with extra wedges names the one it uses in cw (one byte per corner,
// at 3t + j). With seams a section replaces attr_code's part with (attr_code_wedges):
//   1. per vertex of [first, last): its extra count e (UintModel);
//   2. per corner of the level's triangles, in triangle order, whose vertex has extra wedges:
//      its wedge, predicted from the same vertex's corners already coded (smaller triangle
//      index) in the triangles across the corner's two edges (the smallest-indexed such
//      triangle each), so the prediction depends on sets of triangles only;
//   3. per channel its predictor, then per vertex of [first, last) and per wedge of it, the
//      components, each predicted from the triangles whose corner at the vertex uses that
//      wedge, with each neighbour's value the wedge its corner in that triangle uses: a seam
//      splits the star, and a chart's values are predicted from that chart only.
// Every level codes the wedges of all its corners again: levels retriangulate, and a corner's
// wedge follows from the triangle it is in. With header bit 21 (wedge history) step 2 first
// asks whether the corner keeps the wedge its slot had when it was last coded, when the slot
// held the same vertex then (8 bits of it): a corner the level left alone costs a fraction of
// a bit.
struct WedgeModels {
  UintModel count;
  Prob hist[3];     // header bit 21: the corner uses its slot's last wedge; [no neighbour prediction,
                    // the prediction agrees, it differs]
  Prob same[3];     // the corner uses the predicted wedge; [one neighbour, two that agree, two that differ]
  Prob other;       // two neighbours differ and the first is wrong: the second
  UintModel index;  // else its rank among the wedges not ruled out
  WedgeRepeatModels rep;  // header bit 17
  void init() { prob_fill(*this); }
};

constexpr uint32_t kNoWedge = 0xFFFFFFFFu;

// Header bit 21: what a corner slot's history holds before the slot is first coded: wedge
// kWedgeUncoded (255, a wedge only a vertex of 256 has) and vertex byte 0, so that such a slot
// mostly offers no candidate.
constexpr uint8_t kWedgeUncoded = 255;
// The wedge history's candidate for corner j of triangle t, of vertex v with k wedges: the wedge
// the first of the triangle's slots j, j + 1, j + 2 (mod 3) that held v when last coded (as far
// as v's low 8 bits tell) had then (kNoWedge: none). A triangle's slots store their corners
// only once all three are coded (attr_code_wedges), so the candidates come from before it.
static inline uint32_t wedge_history_candidate(const WedgeView& W, size_t t, uint32_t j, uint32_t v, uint32_t k) {
  if (!W.htag) return kNoWedge;
  for (uint32_t d = 0; d < 3; ++d) {
    const size_t c = 3 * t + (j + d) % 3;
    if (W.htag[c] == (uint8_t)v && W.hcw[c] < k) return W.hcw[c];
  }
  return kNoWedge;
}
// ... and what a coded corner leaves in it.
static inline void wedge_history_store(const WedgeView& W, size_t c, uint32_t v, uint32_t x) {
  W.hcw[c] = (uint8_t)x;
  W.htag[c] = (uint8_t)v;
}

// The wedges the vertex v of corner j of triangle t uses in the first earlier triangles (< t)
// on its edges (v, a) and (v, b), a and b its next corners (kNoWedge: none); cw: the corners'
// wedges. *w counts the star's triangles visited. attr_code_wedges predicts from them (the
// encoder's wedge choice too).
template <class Star>
static inline void attr_edge_wedges(const Star& s, const uint8_t* cw, uint32_t t, uint32_t j, uint32_t* wa,
                                    uint32_t* wb, uint64_t* w) {
  const uint32_t* tri = s.tri;
  const uint32_t v = tri[3 * (size_t)t + j], a = tri[3 * (size_t)t + (j + 1) % 3], b = tri[3 * (size_t)t + (j + 2) % 3];
  uint32_t ta = kNone, tb = kNone;
  *wa = *wb = kNoWedge;
  s.each(v, [&](uint32_t t2) {
    ++*w;
    if (t2 >= t) return;
    const uint32_t* sv = tri + 3 * (size_t)t2;
    const uint32_t j2 = tri_corner(sv, v);
    const bool ha = sv[0] == a || sv[1] == a || sv[2] == a, hb = sv[0] == b || sv[1] == b || sv[2] == b;
    if (ha && t2 < ta) { ta = t2; *wa = cw[3 * (size_t)t2 + j2]; }
    if (hb && t2 < tb) { tb = t2; *wb = cw[3 * (size_t)t2 + j2]; }
  });
}

// attr_code_wedges' place: the stage (0: not started, 1: the wedge counts, at vertex v; 2: the
// corners, at triangle t; 3: the values, in `values`).
struct WedgeCursor {
  uint32_t stage, v, t;
  AttrCursor values;
  void init() {
    stage = v = t = 0;
    values.init();
  }
};

// Codes the wedge *xp of corner j of triangle t (vertex v, with k > 1 wedges), from wa and wb,
// the wedges of its edges' earlier triangles (attr_edge_wedges), and its slot's history: the
// encoder's in, the decoder's out. False: a malformed section.
template <class Coder>
static inline bool attr_code_corner_wedge(Coder& c, WedgeModels& wm, const WedgeView& W, size_t t, uint32_t j, uint32_t v,
                                          uint32_t k, uint32_t wa, uint32_t wb, uint32_t* xp) {
  uint32_t x = *xp;
  const uint32_t p = wa != kNoWedge ? wa : wb;
  const uint32_t alt = (wa != kNoWedge && wb != kNoWedge && wa != wb) ? wb : kNoWedge;
  if ((p != kNoWedge && p >= k) || (alt != kNoWedge && alt >= k)) return false;
  bool done = false;
  const uint32_t h = wedge_history_candidate(W, t, j, v, k);
  if (h != kNoWedge) {  // header bit 21
    int hit = Coder::kEnc ? (x == h) : 0;
    c.b(wm.hist[p == kNoWedge ? 0 : p == h ? 1 : 2], hit);
    if (hit) { x = h; done = true; }
  }
  if (!done && p != kNoWedge) {
    const int ctx = alt != kNoWedge ? 2 : (wa != kNoWedge && wb != kNoWedge) ? 1 : 0;
    int hit = Coder::kEnc ? (x == p) : 0;
    c.b(wm.same[ctx], hit);
    if (hit) { x = p; done = true; }
    if (!done && alt != kNoWedge) {
      int h2 = Coder::kEnc ? (x == alt) : 0;
      c.b(wm.other, h2);
      if (h2) { x = alt; done = true; }
    }
  }
  if (!done) {
    // The rank of x among the wedges other than p and alt.
    const uint32_t lo = p == kNoWedge ? kNoWedge : (alt != kNoWedge && alt < p ? alt : p);
    const uint32_t hi = alt == kNoWedge ? kNoWedge : (alt > p ? alt : p);
    const uint32_t excluded = (p != kNoWedge) + (alt != kNoWedge);
    if (k <= excluded) return false;
    uint32_t r = 0;
    if (Coder::kEnc) r = x - (lo != kNoWedge && x > lo) - (hi != kNoWedge && x > hi);
    if (!c.u(wm.index, r) || r >= k - excluded) return false;
    if (!Coder::kEnc) {
      x = r;
      if (lo != kNoWedge && x >= lo) ++x;
      if (hi != kNoWedge && x >= hi) ++x;
    }
  }
  *xp = x;
  return true;
}

// The section of vertices [first, last) with seams (see above). xcap: the extra wedges the
// stream may hold (wedge_count - V). The decoder sets xoff[first + 1 .. last], the records and
// cw; the encoder reads them. preds: per channel, the encoder's choice in, the decoder's out.
// Resumable (kSuspended, format.h): a budget unit per 8 wedge counts, per coded corner and per
// 16 triangles, then attr_code_values_k's; it pauses between vertices and between triangles
// (a triangle's wedges are stored only once all three are coded), and the next call, with the
// same coder and cursor, goes on from there.
template <class Coder, class Star>
strata_status attr_code_wedges_k(Coder& c, const Star& s, uint32_t nt, const uint16_t* q, const AttrLayout& L,
                                 AttrModels& md, WedgeModels& wm, const WedgeView& W, uint64_t xcap, uint32_t first,
                                 uint32_t last, uint32_t* preds, uint64_t* work, uint64_t work_limit, uint32_t nmode,
                                 WedgeCursor& K, uint64_t* budget) {
  const uint32_t* tri = s.tri;
  uint32_t* xoff = W.xoff;
  if (K.stage == 0) {
    K.v = first;
    K.stage = 1;
  }
  if (K.stage == 1) {
    for (; K.v < last; ++K.v) {
      if (*budget == 0) return kSuspended;
      const uint32_t v = K.v;
      if (((v - first) & 7) == 7) --*budget;
      uint32_t e = Coder::kEnc ? xoff[v + 1] - xoff[v] : 0;
      if (!c.u(wm.count, e) || e >= kMaxWedgesPerVertex || (uint64_t)xoff[v] + e > xcap) return STRATA_E_CORRUPT;
      if (!Coder::kEnc) xoff[v + 1] = xoff[v] + e;
    }
    K.t = 0;
    K.stage = 2;
  }
  if (K.stage == 2) {
    for (; K.t < nt; ++K.t) {
      if (*budget == 0) return kSuspended;
      const uint32_t t = K.t;
      uint64_t cost = (t & 15) == 15;
      uint32_t xs[3] = {kNoWedge, kNoWedge, kNoWedge};
      for (uint32_t j = 0; j < 3; ++j) {
        const uint32_t v = tri[3 * (size_t)t + j];
        if (v >= last) return STRATA_E_CORRUPT;
        const uint32_t k = W.wedges(v);
        if (k == 1) continue;
        ++cost;
        uint32_t wa, wb;
        attr_edge_wedges(s, W.cw, t, j, &wa, &wb, work);
        if (*work > work_limit) return STRATA_E_LIMIT;
        uint32_t x = Coder::kEnc ? W.cw[3 * (size_t)t + j] : 0;
        if (!attr_code_corner_wedge(c, wm, W, t, j, v, k, wa, wb, &x)) return STRATA_E_CORRUPT;
        xs[j] = x;
      }
      if (!Coder::kEnc)
        for (uint32_t j = 0; j < 3; ++j)
          if (xs[j] != kNoWedge) {
            const size_t ci = 3 * (size_t)t + j;
            W.cw[ci] = (uint8_t)xs[j];
            if (W.htag) wedge_history_store(W, ci, tri[ci], xs[j]);
          }
      *budget -= *budget < cost ? *budget : cost;
    }
    K.values.init();
    K.stage = 3;
  }
  return attr_code_values_k(c, s, q, L, md, W, first, last, preds, work, work_limit, nmode, K.values, budget);
}

// The same in one call.
template <class Coder, class Star>
strata_status attr_code_wedges(Coder& c, const Star& s, uint32_t nt, const uint16_t* q, const AttrLayout& L,
                               AttrModels& md, WedgeModels& wm, const WedgeView& W, uint64_t xcap, uint32_t first,
                               uint32_t last, uint32_t* preds, uint64_t* work, uint64_t work_limit,
                               uint32_t nmode = kNormalsCoded) {
  WedgeCursor K;
  K.init();
  uint64_t budget = kUnlimited;
  return attr_code_wedges_k(c, s, nt, q, L, md, wm, W, xcap, first, last, preds, work, work_limit, nmode, K, &budget);
}

// The output vertex of wedge x of vertex v (a vertex's wedges are consecutive, vertices in order).
static inline uint32_t wedge_vertex(const uint32_t* xoff, uint32_t v, uint32_t x) { return v + xoff[v] + x; }

// Dequantizes channel ch of vertices [0, n) into out (color: comps floats in [0, 1]; normal: 3
// floats, unit length; uv: 2 floats).
static inline void attr_export(const AttrLayout& L, const AttrChannel& ch, const uint16_t* val, uint32_t n, float* out) {
  const float M = (float)((1u << ch.bits) - 1);
  for (uint32_t v = 0; v < n; ++v) {
    const uint16_t* x = val + (size_t)v * L.comps + ch.offset;
    if (ch.kind == kAttrColor) {
      for (uint32_t k = 0; k < ch.comps; ++k) out[(size_t)v * ch.comps + k] = (float)x[k] / M;
    } else if (ch.kind == kAttrNormal) {
      attr_oct_dequantize(x, ch.bits, out + 3 * (size_t)v);
    } else {
      for (uint32_t k = 0; k < 2; ++k) out[2 * (size_t)v + k] = ch.min[k] + (float)x[k] * ch.step[k];
    }
  }
}

}  // namespace strata
