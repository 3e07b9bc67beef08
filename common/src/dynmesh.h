// The mesh that refinements operate on, in caller memory: triangle slots with per-vertex
// corner lists (vertex -> incident triangles), quantized positions, and the layering state
// each level needs (layer of every vertex, next vertex along its contour). The decoder keeps
// one in its workspace; the encoder keeps one to verify every decimation with the very same
// refinement code (refine.h).
#pragma once
#include "deps.h"

namespace strata {

constexpr uint32_t kNone = 0xFFFFFFFFu;

struct DynMesh {
  uint32_t vcap, tcap;      // capacities (the finest level's counts)
  uint32_t vcount, tcount;  // current level
  uint32_t* tri;            // 3 * tcap vertex indices
  uint32_t* corner_next;    // 3 * tcap: next corner around the same vertex
  uint32_t* vfirst;         // vcap: first corner of each vertex
  uint16_t* q;              // 3 * vcap quantized coordinates
  uint32_t* layer;          // vcap: layer id (unique across components)
  uint32_t* cnext;          // vcap: next vertex along the contour, kNone at an open end
  uint32_t* parent;         // optional, 2 * vcap: the two vertices whose midpoint an added vertex
                            // starts from in a geomorph (refinements fill it when not null)
  uint64_t work, work_limit;  // steps spent walking corner lists, and the cap (hostile input)
  // Layering levels' positions in steps of 2^refine_shift grid units (header bit 7: the paper's
  // separate bit budgets, --bits below --bits-coarse); 0: every grid point. Whoever sets up
  // a mesh sets it (value-initialization gives 0).
  uint32_t refine_shift;
  // Header bit 9 (kFlagPlaneResiduals): every level packet says whether its intra-layer rounds
  // code positions against the tangent plane (levels.h, level_plane_code). Set like refine_shift.
  uint32_t plane_residuals;
  // Header bit 10 (kFlagVertexPlacement): a contraction's survivor sits at one of its
  // triangle's vertices, not at their centroid (contract.h).
  uint32_t vertex_placement;
  // Header bit 11 (kFlagCompactInter): compact inter-layer records (levels.h,
  // inter_level_code_k).
  uint32_t compact_inter;
  // Header bit 12 (kFlagCountContexts): intra-layer counts in the contexts of lv_sides
  // (levels.h).
  uint32_t count_contexts;
  // Header bit 14 (kFlagCompactContraction): compact contraction records: survivor gaps, ring
  // records, partners predicted from their stars (contract.h).
  uint32_t compact_contraction;
  // Header bit 15 (kFlagStarRecords): ring records also over a survivor's open fan or a star of
  // several parts (contract.h).
  uint32_t star_records;
  // The level being decoded, for the geomorph marks of contraction survivors (contract.h;
  // read only with parent).
  uint32_t level;
};

// Geomorph mark of a vertex an expansion moved (contract.h): its parent pair holds, instead of
// two vertices, its position before the level: parent[2v] = kMovedMark | level << 16 | q[2],
// parent[2v + 1] = q[0] | q[1] << 16. The mark's bit 31 with level < 2^15 is never kNone, and a
// vertex index never has bit 31 (indices stay below 2^30).
constexpr uint32_t kMovedMark = 0x80000000u;
static inline bool dm_moved_in(const uint32_t* parent, uint32_t v, uint32_t level, uint16_t q_before[3]) {
  const uint32_t w0 = parent[2 * (size_t)v], w1 = parent[2 * (size_t)v + 1];
  if (w0 == kNone || !(w0 & kMovedMark) || ((w0 >> 16) & 0x7FFFu) != (level & 0x7FFFu)) return false;
  q_before[0] = (uint16_t)(w1 & 0xFFFFu);
  q_before[1] = (uint16_t)(w1 >> 16);
  q_before[2] = (uint16_t)(w0 & 0xFFFFu);
  return true;
}

static inline void dm_link(DynMesh& m, uint32_t t) {
  for (uint32_t j = 0; j < 3; ++j) {
    uint32_t c = 3 * t + j, v = m.tri[c];
    m.corner_next[c] = m.vfirst[v];
    m.vfirst[v] = c;
  }
}

static inline void dm_unlink_corner(DynMesh& m, uint32_t c) {
  uint32_t* const next = m.corner_next;
  uint32_t* p = &m.vfirst[m.tri[c]];
  uint64_t steps = 0;  // corners visited, c included (m.work), counted in a register
  for (uint32_t x = *p; x != kNone; x = *p) {
    ++steps;
    if (x == c) { *p = next[c]; break; }
    p = &next[x];
  }
  m.work += steps;
}

static inline void dm_unlink(DynMesh& m, uint32_t t) {
  for (uint32_t j = 0; j < 3; ++j) dm_unlink_corner(m, 3 * t + j);
}

// Rebuilds every corner list from the triangle slots [0, tcount).
static inline void dm_relink_all(DynMesh& m) {
  for (uint32_t v = 0; v < m.vcap; ++v) m.vfirst[v] = kNone;
  for (uint32_t t = 0; t < m.tcount; ++t) dm_link(m, t);
}

// Overwrites slot t with (a, b, c).
static inline void dm_set(DynMesh& m, uint32_t t, uint32_t a, uint32_t b, uint32_t c) {
  dm_unlink(m, t);
  m.tri[3 * t] = a;
  m.tri[3 * t + 1] = b;
  m.tri[3 * t + 2] = c;
  dm_link(m, t);
}

// Puts vertex `to` in place of vertex `from` in slot t (winding kept): one corner relinked.
static inline void dm_replace(DynMesh& m, uint32_t t, uint32_t from, uint32_t to) {
  for (uint32_t j = 0; j < 3; ++j) {
    const uint32_t c = 3 * t + j;
    if (m.tri[c] != from) continue;
    dm_unlink_corner(m, c);
    m.tri[c] = to;
    m.corner_next[c] = m.vfirst[to];
    m.vfirst[to] = c;
    return;
  }
}

// Appends (a, b, c); the caller has checked tcount < tcap.
static inline uint32_t dm_append(DynMesh& m, uint32_t a, uint32_t b, uint32_t c) {
  uint32_t t = m.tcount++;
  m.tri[3 * t] = a;
  m.tri[3 * t + 1] = b;
  m.tri[3 * t + 2] = c;
  dm_link(m, t);
  return t;
}

// Removes slot t, moving the last slot into it (its index changes to t).
static inline void dm_remove(DynMesh& m, uint32_t t) {
  uint32_t last = m.tcount - 1;
  dm_unlink(m, t);
  if (t != last) {
    dm_unlink(m, last);
    for (int j = 0; j < 3; ++j) m.tri[3 * t + j] = m.tri[3 * last + j];
    dm_link(m, t);
  }
  m.tcount--;
}

// These three are written without branches (selects): their outcomes are data the walks
// cannot predict.
static inline int tri_has(const uint32_t* t, uint32_t v) { return (t[0] == v) | (t[1] == v) | (t[2] == v); }

// The vertex of t that is neither a nor b (the first such one), kNone when there is none.
static inline uint32_t tri_third(const uint32_t* t, uint32_t a, uint32_t b) {
  const uint32_t t0 = t[0], t1 = t[1], t2 = t[2];
  const uint32_t r2 = ((t2 != a) & (t2 != b)) ? t2 : kNone;
  const uint32_t r1 = ((t1 != a) & (t1 != b)) ? t1 : r2;
  return ((t0 != a) & (t0 != b)) ? t0 : r1;
}

// Is the cyclic triangle t wound (a, b, ...)? (Decided at the first corner holding a.)
static inline int tri_wound(const uint32_t* t, uint32_t a, uint32_t b) {
  const uint32_t t0 = t[0], t1 = t[1], t2 = t[2];
  const int w2 = (t2 == a) & (t0 == b);
  const int w1 = t1 == a ? (t2 == b) : w2;
  return t0 == a ? (t1 == b) : w1;
}

}  // namespace strata
