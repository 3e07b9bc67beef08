// The inverse operations (refinements), written once: the decoder applies them to climb the
// levels, the encoder runs them on every decimation it makes and keeps the decimation only
// if they rebuild the fine mesh exactly.
//
// Intra-layer refinement (paper, Section 3.2.1). A vertex v was removed from a contour between
// vL and vR, with n_prev neighbours p_1..p_n in the previous layer and n_next in the next one.
// The coarse mesh joins vL and vR with a contour edge, and triangulates each side's polygon
// (vL, p_1, ..., p_n, vR) with the fixed rule of Figure 7: vL takes p_1..p_m, vR takes
// p_m..p_n, where m = ceil(n / 2) (the first half, rounded up, goes to vL); p_m is joined to
// both; p_m lies off v's layer (the p_i in between may lie in it). Refinement finds those fans
// around vL and vR, starting from the side's triangle on the edge (vL, vR), and replaces the n coarse triangles of each side by the n + 1 triangles of
// v's star, with the side's winding. Both passes (validate, then apply) walk the same fans, so
// a stream that does not describe the mesh is refused before anything changes.
#pragma once
#include "dynmesh.h"
#include "strata/common.h"

namespace strata {

constexpr uint32_t kMaxIntraFan = 64;  // n_prev, n_next <= 64 (the encoder never exceeds it)

// Triangles that contain both x and y, other than slot `excl`: how many, the first one in *t
// and its third vertex in *z.
static inline uint32_t dm_edge_others(DynMesh& m, uint32_t x, uint32_t y, uint32_t excl, uint32_t* t, uint32_t* z) {
  // Two loops: up to the first hit, then the count of the rest (branches on the vertex tests:
  // most triangles of x's list hold y in none of their corners).
  const uint32_t* const tri = m.tri;
  const uint32_t* const next = m.corner_next;
  uint32_t n = 0, first = kNone, steps = 0, c = m.vfirst[x];
  for (; c != kNone; c = next[c]) {
    ++steps;
    const uint32_t s = c / 3;
    const uint32_t* tv = tri + 3 * (size_t)s;
    if (tv[0] != y && tv[1] != y && tv[2] != y) continue;
    if (s == excl) continue;
    first = s;
    n = 1;
    c = next[c];
    break;
  }
  for (; c != kNone; c = next[c]) {
    ++steps;
    const uint32_t s = c / 3;
    const uint32_t* tv = tri + 3 * (size_t)s;
    if (tv[0] != y && tv[1] != y && tv[2] != y) continue;
    n += s != excl;
  }
  m.work += steps;
  *t = first;
  *z = n ? tri_third(tri + 3 * (size_t)first, x, y) : kNone;
  return n;
}

// What the validate pass found on one side: the fan triangles in walk order (around vL, then
// around vR) and the third vertex of each, so the apply pass need not walk the corner lists
// again (intra_apply says when that gives the very same result).
struct IntraFan {
  uint32_t pm, steps;
  uint32_t t[kMaxIntraFan], z[kMaxIntraFan];
};

// One side of an intra-layer refinement, whose triangle on (vL, vR) is t0 (kNone: the side
// is empty). apply == 0 validates and records the fans in *f; apply == 1 applies, walking the
// corner lists again, apply == 2 applies along the fans *f recorded.
static inline strata_status intra_side(DynMesh& m, uint32_t vL, uint32_t vR, uint32_t v, uint32_t n, uint32_t t0,
                                       int apply, IntraFan* f) {
  if (n == 0) return t0 == kNone ? STRATA_OK : STRATA_E_CORRUPT;
  if (t0 == kNone) return STRATA_E_CORRUPT;
  const uint32_t* t0v = m.tri + 3 * (size_t)t0;
  // Both sides are validated before either is applied; a hostile record whose fans share
  // triangles would meet v in a triangle the other side changed: refused (the mesh is left
  // half refined, and the decoder stops at the error).
  if (apply && tri_has(t0v, v)) return STRATA_E_CORRUPT;
  const uint32_t pm = tri_third(t0v, vL, vR);
  if (pm == kNone) return STRATA_E_CORRUPT;
  int sigma;  // 1: the side is wound as the polygon (vL, p_1, ..., p_n, vR)
  if (tri_wound(t0v, vL, pm)) sigma = 1;
  else if (tri_wound(t0v, pm, vL)) sigma = 0;
  else return STRATA_E_CORRUPT;
  const uint32_t msplit = (n + 1) / 2;
  if (!apply) f->pm = pm;
  uint32_t k = 0;  // step index into *f
  // Fan around vL: p_m, p_{m-1}, ..., p_1.
  uint32_t p = pm, excl = t0;
  for (uint32_t s = 1; s < msplit; ++s, ++k) {
    uint32_t t, z;
    if (apply == 2) {
      // The recorded triangle, unchanged since the validate pass unless it holds v (it was
      // changed by this walk, or held v already): then the walk refuses it too.
      t = f->t[k];
      z = f->z[k];
      if (tri_has(m.tri + 3 * (size_t)t, v)) return STRATA_E_CORRUPT;
    } else {
      if (dm_edge_others(m, vL, p, excl, &t, &z) != 1 || z == kNone || z == vR) return STRATA_E_CORRUPT;
      // Coarse (vL, z, p) wound as the polygon when sigma.
      if (tri_wound(m.tri + 3 * (size_t)t, vL, z) != sigma) return STRATA_E_CORRUPT;
      if (apply && tri_has(m.tri + 3 * (size_t)t, v)) return STRATA_E_CORRUPT;
      if (!apply) {
        f->t[k] = t;
        f->z[k] = z;
      }
    }
    if (apply) dm_replace(m, t, vL, v);  // (vL, z, p) becomes (v, z, p), wound as it was
    excl = t;
    p = z;
  }
  const uint32_t p1 = p;
  // Fan around vR: p_m, p_{m+1}, ..., p_n.
  p = pm;
  excl = t0;
  for (uint32_t s = msplit; s < n; ++s, ++k) {
    uint32_t t, z;
    if (apply == 2) {
      t = f->t[k];
      z = f->z[k];
      if (tri_has(m.tri + 3 * (size_t)t, v)) return STRATA_E_CORRUPT;
    } else {
      if (dm_edge_others(m, vR, p, excl, &t, &z) != 1 || z == kNone || z == vL) return STRATA_E_CORRUPT;
      // Coarse (vR, p, z) wound as the polygon when sigma.
      if (tri_wound(m.tri + 3 * (size_t)t, vR, p) != sigma) return STRATA_E_CORRUPT;
      if (apply && tri_has(m.tri + 3 * (size_t)t, v)) return STRATA_E_CORRUPT;
      if (!apply) {
        f->t[k] = t;
        f->z[k] = z;
      }
    }
    if (apply) dm_replace(m, t, vR, v);  // (vR, p, z) becomes (v, p, z)
    excl = t;
    p = z;
  }
  if (!apply) f->steps = k;
  const uint32_t pn = p;
  if (apply) {
    if (sigma) {
      dm_set(m, t0, v, vL, p1);
      dm_append(m, v, pn, vR);
    } else {
      dm_set(m, t0, v, p1, vL);
      dm_append(m, v, vR, pn);
    }
  }
  return STRATA_OK;
}

// May the next side's apply pass follow its recorded fans once the previous side is applied?
// Applying a side changes only triangles whose vertices are vL, vR, v and that side's polygon
// vertices (its p_m and the z of its fans); a query of the next side's walk, (vL or vR, p),
// sees the same triangles before and after unless p is one of those (p is never vL nor vR
// once validated). Bounded: at most 65 x 65 comparisons.
static inline int intra_fans_apart(const IntraFan& prev, const IntraFan& next, uint32_t v) {
  for (uint32_t i = 0; i <= next.steps; ++i) {
    const uint32_t p = i == 0 ? next.pm : next.z[i - 1];
    if (p == v || p == prev.pm) return 0;
    for (uint32_t j = 0; j < prev.steps; ++j)
      if (p == prev.z[j]) return 0;
  }
  return 1;
}

// Inserts vertex v between the contour neighbours vL and vR = cnext[vL]. Shared core: the
// encoder calls it with the vertex it removed (to verify the decimation), the decoder through
// intra_refine with the next free index. v must have no triangles yet.
//
// A dent: v also formed the triangle (v, vL, vR) (its empty side holds that one triangle, and
// the edge (vL, vR) already existed). Then the coarse edge (vL, vR) carries the other side's
// triangle and the triangle beyond the dent, which stays; refinement adds the dent back.
static inline strata_status intra_apply(DynMesh& m, uint32_t vL, uint32_t v, uint32_t n_prev, uint32_t n_next,
                                        int dent = 0) {
  if (vL >= m.vcap || v >= m.vcap || v == vL) return STRATA_E_CORRUPT;
  const uint32_t vR = m.cnext[vL];
  if (vR == kNone || vR >= m.vcap || vR == vL || vR == v || m.layer[vR] != m.layer[vL]) return STRATA_E_CORRUPT;
  if (n_prev > kMaxIntraFan || n_next > kMaxIntraFan || (n_prev == 0 && n_next == 0)) return STRATA_E_CORRUPT;
  if (dent && n_prev && n_next) return STRATA_E_CORRUPT;
  const uint32_t grow = (n_prev ? 1u : 0u) + (n_next ? 1u : 0u) + (dent ? 1u : 0u);
  if (m.tcap - m.tcount < grow) return STRATA_E_CORRUPT;
  // The triangles on the edge (vL, vR): one per side. The previous side's apex lies below vL's
  // layer, the next side's above; a side whose apex lies in the layer is the one left over.
  const uint32_t L = m.layer[vL];
  uint32_t ts[2] = {kNone, kNone}, zs[2] = {kNone, kNone}, cnt = 0;
  {
    const uint32_t* const tri = m.tri;
    const uint32_t* const next = m.corner_next;
    uint64_t steps = 0;  // m.work, counted in a register
    for (uint32_t c = m.vfirst[vL]; c != kNone; c = next[c]) {
      ++steps;
      const uint32_t* tv = tri + 3 * (size_t)(c / 3);
      if (tv[0] != vR && tv[1] != vR && tv[2] != vR) continue;
      if (cnt == 2) {
        m.work += steps;
        return STRATA_E_CORRUPT;
      }
      ts[cnt] = c / 3;
      zs[cnt] = tri_third(tv, vL, vR);
      if (zs[cnt] == kNone) {
        m.work += steps;
        return STRATA_E_CORRUPT;
      }
      ++cnt;
    }
    m.work += steps;
  }
  if (cnt != grow) return STRATA_E_CORRUPT;
  int cls[2];
  for (uint32_t i = 0; i < cnt; ++i) cls[i] = m.layer[zs[i]] < L ? -1 : m.layer[zs[i]] > L ? 1 : 0;
  uint32_t t_prev = kNone, t_next = kNone;
  if (dent) {
    // Two triangles: the side's and the one beyond the dent, told apart as the two sides are.
    if (cnt != 2 || cls[0] == cls[1]) return STRATA_E_CORRUPT;
    const int first_prev = cls[0] < cls[1];
    if (n_prev) t_prev = ts[first_prev ? 0 : 1];
    else t_next = ts[first_prev ? 1 : 0];
  } else if (cnt == 1) {
    if (cls[0] == 0) return STRATA_E_CORRUPT;
    if ((cls[0] < 0) != (n_prev > 0)) return STRATA_E_CORRUPT;
    (n_prev ? t_prev : t_next) = ts[0];
  } else if (cnt == 2) {
    if (cls[0] == cls[1]) return STRATA_E_CORRUPT;
    const int first_prev = cls[0] < cls[1];
    t_prev = ts[first_prev ? 0 : 1];
    t_next = ts[first_prev ? 1 : 0];
  }
  // Validate both sides, recording their fans. The apply pass of the previous side runs on
  // the mesh the validate pass saw, so its fans are the recorded ones (a walk only loses the
  // triangles it changed: intra_side); the next side's too unless the two sides' polygons
  // meet (intra_fans_apart), when it walks again.
  IntraFan fp, fn;
  fp.steps = fn.steps = 0;
  fp.pm = fn.pm = kNone;
  strata_status s = intra_side(m, vL, vR, v, n_prev, t_prev, 0, &fp);
  if (s == STRATA_OK) s = intra_side(m, vL, vR, v, n_next, t_next, 0, &fn);
  if (s != STRATA_OK) return s;
  m.layer[v] = L;
  int sigma = 1;  // the winding the dent triangle continues
  if (dent) {
    const uint32_t t0 = n_prev ? t_prev : t_next;
    sigma = tri_wound(m.tri + 3 * (size_t)t0, vL, tri_third(m.tri + 3 * (size_t)t0, vL, vR));
  }
  s = intra_side(m, vL, vR, v, n_prev, t_prev, 2, &fp);
  if (s == STRATA_OK) s = intra_side(m, vL, vR, v, n_next, t_next, n_prev && !intra_fans_apart(fp, fn, v) ? 1 : 2, &fn);
  if (s != STRATA_OK) return s;  // only a stream that lies about the mesh gets here
  if (dent) {
    if (sigma) dm_append(m, v, vR, vL);
    else dm_append(m, v, vL, vR);
  }
  m.cnext[vL] = v;
  m.cnext[v] = vR;
  if (m.parent) {
    // The geomorph start: vR. There vR's fans (floor(n / 2) triangles a side) stay as they
    // were, and the rest of each side's polygon, (vL, p_1, ..., p_m, vR), which the coarse
    // level fans from vL, is fanned from vR: the same polygon, triangulated the other way.
    // With at most two neighbours a side that part is the side's one triangle, and the level
    // starts exactly as the coarse surface. (At the edge's midpoint both fans would move by
    // half the edge: README, "Pictures", gives what that cost on the corpus.)
    m.parent[2 * (size_t)v] = vR;
    m.parent[2 * (size_t)v + 1] = vR;
  }
  return m.work > m.work_limit ? STRATA_E_LIMIT : STRATA_OK;
}

// Decoder form: v is the next free vertex index.
static inline strata_status intra_refine(DynMesh& m, uint32_t vL, uint32_t n_prev, uint32_t n_next, int dent,
                                         uint32_t* v_out) {
  const uint32_t v = m.vcount;
  if (v >= m.vcap || vL >= m.vcount || (m.cnext[vL] != kNone && m.cnext[vL] >= m.vcount)) return STRATA_E_CORRUPT;
  m.vfirst[v] = kNone;
  strata_status s = intra_apply(m, vL, v, n_prev, n_next, dent);
  if (s != STRATA_OK) return s;
  m.vcount++;
  *v_out = v;
  return STRATA_OK;
}

}  // namespace strata
