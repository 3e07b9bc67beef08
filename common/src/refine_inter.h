// Inter-layer refinement (paper, Section 3.2.2): a closed contour c that was removed from
// between two closed contours A (below) and B (above) comes back.
//
// The coarse mesh has one closed strip ("band") of |A| + |B| triangles between A and B. It is
// walked from the triangle on A's first edge (A's start s, cnext[s]) along A's direction; the
// chords between consecutive band triangles are chi_0 (the back chord of that first triangle),
// chi_1, ..., chi_{N-1}. The detail names the constraining chords chi_{k_1} < ... < chi_{k_n}:
// one per edge of c. Gap j (the band triangles after chi_{k_j}, up to and including the one
// before chi_{k_{j+1}}, cyclically) becomes the fan of c_j: each A-edge triangle (a, a', b) of
// the gap becomes (a, a', c_j), each B-edge triangle (a, b', b) becomes (c_j, b', b); each
// constraining chord chi_{k_j} = (a, b) becomes the two triangles (a, c_j, c_{j-1}) and
// (c_{j-1}, c_j, b) (windings for a band wound like (a, a', b); all reversed otherwise). Both
// passes (validate, then apply) walk the same band, so a lying stream changes nothing.
#pragma once
#include "dynmesh.h"
#include "refine.h"

namespace strata {

struct InterDetail {
  uint32_t a_start;     // A's contour start
  uint32_t n;           // vertices of c (>= 3)
  uint32_t first;       // k_1: index of the first constraining chord, 0 .. N-1
  const uint32_t* run;  // run[j] = k_{j+2} - k_{j+1} for j = 0 .. n-2 (each >= 1); the last gap is implied
  uint32_t layer;       // c's layer id (strictly between A's and B's)
  int reversed;         // c runs against A's direction
};

constexpr uint32_t kMaxInterContour = 1u << 20;

// The ids c_1..c_n take (band order): ids[j], or id_base + j when ids is null. Their positions
// are the caller's to set.
static inline strata_status inter_apply(DynMesh& m, const InterDetail& d, const uint32_t* ids, uint32_t id_base = 0) {
#define STRATA_CID(j) (ids ? ids[j] : id_base + (uint32_t)(j))
  const uint32_t s = d.a_start;
  if (s >= m.vcap || d.n < 3 || d.n > kMaxInterContour || d.n > m.vcap) return STRATA_E_CORRUPT;
  const uint32_t s2 = m.cnext[s];
  if (s2 == kNone || s2 >= m.vcap) return STRATA_E_CORRUPT;
  const uint32_t la = m.layer[s];
  if (!(d.layer > la)) return STRATA_E_CORRUPT;
  if ((uint64_t)m.tcap - m.tcount < 2ull * d.n) return STRATA_E_CORRUPT;
  // The first band triangle: on A's edge (s, s2), its apex above c's layer.
  uint32_t t1 = kNone, b0 = kNone, found = 0;
  for (uint32_t c = m.vfirst[s]; c != kNone; c = m.corner_next[c]) {
    ++m.work;
    const uint32_t* tv = m.tri + 3 * (size_t)(c / 3);
    if (!tri_has(tv, s2)) continue;
    uint32_t z = tri_third(tv, s, s2);
    if (z != kNone && m.layer[z] > d.layer) {
      if (found++ == 0) { t1 = c / 3; b0 = z; }
    }
  }
  if (found != 1) return STRATA_E_CORRUPT;
  const uint32_t lb = m.layer[b0];
  const int sigma = tri_wound(m.tri + 3 * (size_t)t1, s, s2);
  const uint64_t limit = 2ull * m.vcap + 2;
  // Geomorph starts (m.parent): c_j starts at the midpoint of the middle chord of its gap, on
  // the band (at the chord that opens the gap, the fan of c_j would lean across the whole
  // gap). The gaps' lengths need N, the band's triangle count, which the validate pass counts;
  // the last gap (opened at k_n) runs on past chi_{N-1} to chi_{k_1 - 1}, so its middle may
  // come first. The apply pass walks every chord once: each c_j gets its start once.
  uint64_t band_n = 0, k_last = d.first;
  for (uint32_t j = 0; j + 1 < d.n; ++j) k_last += d.run[j];
  for (int pass = 0; pass < 2; ++pass) {
    const uint64_t last_len = band_n + d.first - k_last;  // pass 1: k_1 + N - k_n
    const uint64_t last_mid = band_n ? (k_last + last_len / 2) % band_n : 0;
    uint64_t mid = last_mid;  // the chord of the current gap whose midpoint its vertex starts at
    // T_i lies between chords chi_{i-1} = (cx, cy) and chi_i = (nx, ny); x: A side, y: B side.
    uint32_t cx = s, cy = b0, slot = t1, nx = s2, ny = b0;
    int a_type = 1;
    uint32_t gap = d.n - 1, next_k = d.first, used = 0;
    for (uint64_t i = 1;; ++i) {
      if (i > limit || ++m.work > m.work_limit) return STRATA_E_CORRUPT;
      if (i - 1 == next_k) {  // a constraining chord: c_gap | c_gap+1
        const uint32_t jr = (gap + 1) % d.n;
        if (pass == 1) {
          const uint32_t cl = STRATA_CID(gap), cr = STRATA_CID(jr);
          if (sigma) { dm_append(m, cx, cr, cl); dm_append(m, cl, cr, cy); }
          else { dm_append(m, cx, cl, cr); dm_append(m, cl, cy, cr); }
        }
        gap = jr;
        ++used;
        next_k = used < d.n ? next_k + d.run[used - 1] : kNone;
        if (used < d.n && d.run[used - 1] == 0) return STRATA_E_CORRUPT;
        mid = used < d.n ? (i - 1) + (next_k - (i - 1)) / 2 : last_mid;
      }
      if (pass == 1 && m.parent && i - 1 == mid) {  // c_gap starts at this chord's midpoint
        const uint32_t cg = STRATA_CID(gap);
        m.parent[2 * (size_t)cg] = cx;
        m.parent[2 * (size_t)cg + 1] = cy;
      }
      const uint32_t* tv = m.tri + 3 * (size_t)slot;
      const uint32_t cj = STRATA_CID(gap);
      if (a_type) {  // (cx, nx, cy): an A edge
        if (tri_wound(tv, cx, nx) != sigma) return STRATA_E_CORRUPT;
        if (pass == 1) dm_replace(m, slot, cy, cj);  // (cx, nx, cy) becomes (cx, nx, c_j)
      } else {  // (cx, ny, cy): a B edge
        if (tri_wound(tv, ny, cy) != sigma) return STRATA_E_CORRUPT;
        if (pass == 1) dm_replace(m, slot, cx, cj);  // (cx, ny, cy) becomes (c_j, ny, cy)
      }
      if (nx == s && ny == b0) {  // chi_i is chi_0: the band is closed, N = i
        band_n = i;
        break;
      }
      uint32_t t, z;
      if (dm_edge_others(m, nx, ny, pass == 0 ? slot : kNone, &t, &z) != 1 || z == kNone) return STRATA_E_CORRUPT;
      cx = nx;
      cy = ny;
      slot = t;
      if (m.layer[z] == la) { nx = z; a_type = 1; }
      else if (m.layer[z] == lb) { ny = z; a_type = 0; }
      else return STRATA_E_CORRUPT;
    }
    if (used != d.n || next_k != kNone) return STRATA_E_CORRUPT;
  }
  // c: layer and contour links.
  for (uint32_t j = 0; j < d.n; ++j) {
    const uint32_t v = STRATA_CID(j);
    m.layer[v] = d.layer;
    m.cnext[v] = d.reversed ? STRATA_CID((j + d.n - 1) % d.n) : STRATA_CID((j + 1) % d.n);
  }
  return m.work > m.work_limit ? STRATA_E_LIMIT : STRATA_OK;
#undef STRATA_CID
}

}  // namespace strata
