// The topology non-preserving phase (paper, Section 4): generalized triangle contraction and
// its inverse, written once. The encoder contracts a triangle t (or a triangular hole: three
// vertices joined pairwise by edges) to one point: its survivor s keeps its index, its two
// partners disappear, the triangles with two vertices in t (type II) degenerate and go, those
// with three (type III: t and its duplicates) go, those with one (type I) now meet s. Vertices
// left with no triangle (isolated) go too, with their positions. The decoder reads one record
// per contraction, coarsest first, and undoes it here; the encoder runs the same code on its
// mirror of the decoder's mesh and keeps the stream only if every expansion rebuilds the star
// it contracted.
//
// A record, in this order (connectivity section c, positions section g):
//   exists      1 bit: s is a vertex of the coarse mesh (else it was isolated and returns too)
//   s           when it exists: its index, in ceil(log2 vcount) equiprobable bits
//   hole        1 bit: t was a hole, not a triangle of the mesh
//   n3          type III triangles other than t, each with 1 orientation bit
//   n_iso       isolated vertices that come back (they are appended after the partners)
//   n2          type II triangles, each: where its third vertex x is (a slot of s's coarse
//               corner list, an isolated vertex of this record, or any vertex), which edge of
//               t it is on, and its orientation
//   type I      for every triangle around s in the coarse mesh, in corner-list order (the
//               paper sorts them by their other vertices; the list order costs no search),
//               which vertex of t it meets: s itself, the first partner or the second
// Positions (g): s's coarse position is p = round((v0 + v1 + v2) / 3) per axis; the record
// holds the remainder (v0 + v1 + v2) - 3p in {-1, 0, 1}, the partners v1, v2 relative to p,
// and the isolated vertices relative to p; v0 follows. A survivor that was isolated has p
// coded relative to the grid's centre.
// With vertex placement (header bit 10, DynMesh::vertex_placement) p is instead one of the
// three: the record holds which one (at: 0 v0, 1 v1, 2 v2), then the other two relative to p
// in the order v0, v1, v2, then the isolated vertices; no remainder. The coarse levels then
// keep input positions, on the surface, where a centroid cuts inside it.
//
// With compact records (header bit 14, DynMesh::compact_contraction) a survivor after the level's
// first is coded as its gap from the last one, and a survivor whose coarse star is one
// cycle of triangles (contract_ring) codes a bit after s; a ring record then holds only where
// the type II triangles' third vertices cut the cycle (ka, l1, l2) and none of the fields from
// hole on. The positions come after the record's triangles, and t's vertices other than the
// one at p are predicted from their stars (contract_predict) and coded in the frame of the
// star's plane. With star records (header bit 15, DynMesh::star_records) a survivor whose star
// is an open fan, or is made of several parts, gets a ring record over one part too.
//
// The partners take the indices vcount and vcount + 1; t is wound (s, v1, v2).
#pragma once
#include "levels.h"

namespace strata {

struct ContractModels {
  Prob exists, hole, t3_orient, t2_orient, t1_moved[3], t1_second[3], rem[3][2];
  UintModel n3, n_iso, n2, x_slot, x_iso;
  UintModelN<2> x_class, edge;  // 0, 1 or 2: longer prefixes (values above 2) are refused
  ResidualModel res[3][4], p_res[3];
  UintModelN<2> at;  // vertex placement: which of t's vertices sits at p (0..2)
  // Header bit 14 (compact records): whether a record is a ring record and its arcs; whether
  // its survivor is above the last one and the gap.
  Prob ring, s_up;
  UintModel arc[2], s_gap;
  // Header bit 15: whether a record over an open fan, or over a star of several parts, is a
  // ring record; which type II triangle one over a fan lacks (0..3); where each part the type
  // II triangles do not cut goes (0..2).
  Prob fan, parts;
  UintModelN<3> fan_missing;
  UintModelN<2> part_to;
  void init() { prob_fill(*this); }
  // Header bit 13: the partners' residual models res[k][p] start primed (prime_exponential)
  // with typical magnitudes of 200, 80, 90 and 220 grid steps by the previous magnitude class
  // p (a coarse level's edges are long): 35 to 130 bytes less per corpus stream with contraction levels.
  void prime_residuals() {
    static const uint16_t kMean[4] = {200, 80, 90, 220};
    for (int p = 0; p < 4; ++p) prime_exponential(res[0][p], 16u * kMean[p]);
    STRATA_MEMCPY(&res[1], &res[0], sizeof res[0]);  // every axis primes alike
    STRATA_MEMCPY(&res[2], &res[0], sizeof res[0]);
  }
};

// What the encoder knows about one contraction, in the mirror's indices where they exist.
struct ContractRecord {
  int exists;
  uint32_t s;       // when exists
  int hole;
  uint32_t n3;      // extra type III triangles
  const uint8_t* t3_orient;  // n3 bits: 1 = wound (s, v2, v1)
  uint32_t n_iso;
  uint32_t n2;
  uint16_t pos[3][3];  // v0 (s's true position), v1, v2
  uint32_t at;         // vertex placement: which of them s's coarse position is
  const uint16_t* iso_pos;  // 3 * n_iso
};

struct ContractRing;

struct NullContractOracle {
  uint32_t count() { return 0; }
  void record(uint32_t, ContractRecord*) {}
  // Type II triangle j of the current record: x's class (0 slot, 1 isolated, 2 global) and
  // index, the edge of t (0: v0v1, 1: v1v2, 2: v2v0) and orientation (1: wound (b, a, x)).
  void type2(uint32_t, uint32_t, uint32_t*, uint32_t*, uint32_t*, int*) {}
  // Type I: the corner of s in slot t: 0 stays with s, 1 goes to v1, 2 to v2.
  uint32_t type1(uint32_t, uint32_t) { return 0; }
  // Header bit 14: whether record i is a ring record over s's cycle (contract_ring: d
  // triangles and vertices), and then its first arc's start ka and the arcs' lengths l1, l2.
  // With header bit 15 the star may be an open fan or have several parts: then *cut is the
  // part t's type II triangles cut, to[p] where each other part goes (0 s, 1 v1, 2 v2), and
  // for a cut part that is a fan *missing says which type II triangle the record lacks.
  bool ring(uint32_t, const ContractRing&, uint32_t*, uint8_t*, uint32_t*, uint32_t*, uint32_t*, uint32_t*) {
    return false;
  }
  void expanded(uint32_t, uint32_t, uint32_t) {}  // record i: s, the index of its first added vertex
};

// The most triangles around a contraction's survivor (and its partners) a stream may hold.
constexpr uint32_t kMaxContractStar = 1024;

// Ring records (header bit 14) name a survivor star of at most this many triangles.
constexpr uint32_t kMaxRing = 64;

// The coarse star of s as one cycle, for a ring record (header bit 14): slot k holds the
// triangle (s, verts[k], verts[k + 1 mod d]) as wound (cyc[k] / 3), every triangle around s once, the
// verts distinct and none of them s, 3 <= d <= kMaxRing; the walk starts at s's first
// corner. Any other star (more triangles, a boundary, an edge of s with more than two
// triangles or two wound alike, s twice in a triangle) is none.
// With star records (header bit 15), other stars of at most kMaxRing triangles (s once in
// each) are taken apart into parts: each triangle (s, a, b) is followed by the first one in
// corner-list order whose a is its b. First the open fans: from each triangle (in list order)
// whose a is no triangle's b, the walk to a triangle with no follower; then the cycles: from
// each triangle not in a part yet (in list order), the walk back to it. A walk that meets a
// triangle of a part makes the star none. A fan of n triangles is n + 1 slots, the last one
// empty (kNone: between the fan's two boundary edges), a cycle n slots; slot k of a part is
// (s, verts[k], verts[k + 1]) (the part's first vertex after its last slot). The star is a fan
// (one fan of n >= 2 triangles) or parts (two to kMaxStarParts of them), with at most kMaxRing
// slots in all. At most 2 kMaxRing^2 steps (m.work).
// Also kept, for contract_ring_move: s's corners in list order and the slot of each.
enum ContractStar : uint32_t { kStarNone = 0, kStarCycle = 1, kStarFan = 2, kStarParts = 3 };
constexpr uint32_t kMaxStarParts = 16;
struct ContractRing {
  uint32_t d, n;  // slots and triangles, all parts
  uint32_t parts;
  uint32_t part_first[kMaxStarParts], part_slots[kMaxStarParts];  // a part's slots: [first, first + slots)
  uint32_t verts[kMaxRing];
  uint32_t corner[kMaxRing], cyc[kMaxRing];  // s's corners in list order; each slot's corner (kNone: empty)
  uint8_t at[kMaxRing];                      // list index -> slot
  uint32_t part_of(uint32_t g) const {       // the part of slot g
    uint32_t p = 0;
    while (p + 1 < parts && part_first[p + 1] <= g) ++p;
    return p;
  }
};
static inline uint32_t contract_ring(DynMesh& m, uint32_t s, ContractRing* r, bool parts = false) {
  uint32_t a_of[kMaxRing], b_of[kMaxRing], d = 0;
  const uint32_t* const tri = m.tri;
  for (uint32_t cc = m.vfirst[s]; cc != kNone; cc = m.corner_next[cc]) {
    if (d == kMaxRing) return kStarNone;
    const uint32_t j = cc % 3;
    const uint32_t a = tri[j == 2 ? cc - 2 : cc + 1], b = tri[j == 0 ? cc + 2 : cc - 1];  // corners (j + 1) % 3, (j + 2) % 3
    if ((a == s) | (b == s) | (a == b)) return kStarNone;
    r->corner[d] = cc;
    a_of[d] = a;
    b_of[d] = b;
    ++d;
  }
  m.work += (uint64_t)d * d;
  if (d < 2) return kStarNone;
  // Follow b -> the first triangle whose a it is, from the first corner: one cycle through
  // all d exactly when every step finds one and the walk first comes back to the start after
  // d steps. (Those d indices are then distinct, and each is the first match of some step,
  // so no a repeats an earlier one: the a are distinct, and then the b are too.)
  uint32_t cur = 0, k = 0;
  for (; k < d; ++k) {
    r->cyc[k] = r->corner[cur];
    r->verts[k] = a_of[cur];
    r->at[cur] = (uint8_t)k;
    const uint32_t b = b_of[cur];
    uint32_t nxt = 0;
    while (nxt < d && a_of[nxt] != b) ++nxt;
    if (nxt == d || (nxt == 0) != (k + 1 == d)) break;  // open, an a twice, or a shorter cycle
    cur = nxt;
  }
  if (k == d) {
    if (d < 3) return kStarNone;
    r->d = r->n = d;
    r->parts = 1;
    r->part_first[0] = 0;
    r->part_slots[0] = d;
    return kStarCycle;
  }
  if (!parts) return kStarNone;
  m.work += (uint64_t)d * d;
  uint64_t seen = 0;
  uint32_t slot = 0, np = 0;
  for (int pass = 0; pass < 2; ++pass) {  // 0: the fans, 1: the cycles
    for (uint32_t i = 0; i < d; ++i) {
      if (seen >> i & 1) continue;
      if (pass == 0) {
        uint32_t x = 0;
        while (x < d && b_of[x] != a_of[i]) ++x;
        if (x < d) continue;  // not a fan's first triangle
      }
      if (np == kMaxStarParts) return kStarNone;
      r->part_first[np] = slot;
      cur = i;
      while (true) {
        if (seen >> cur & 1) return kStarNone;  // (a cycle closes on its first triangle below)
        if (slot == kMaxRing) return kStarNone;
        seen |= 1ull << cur;
        r->cyc[slot] = r->corner[cur];
        r->verts[slot] = a_of[cur];
        r->at[cur] = (uint8_t)slot;
        ++slot;
        const uint32_t b = b_of[cur];
        uint32_t nxt = 0;
        while (nxt < d && a_of[nxt] != b) ++nxt;
        if (pass == 0 && nxt == d) {  // the fan's end: its empty slot
          if (slot == kMaxRing) return kStarNone;
          r->cyc[slot] = kNone;
          r->verts[slot] = b;
          ++slot;
          break;
        }
        if (nxt == d) return kStarNone;
        if (pass == 1 && nxt == i) break;  // the cycle is closed
        cur = nxt;
      }
      r->part_slots[np] = slot - r->part_first[np];
      ++np;
    }
  }
  r->d = slot;
  r->n = d;
  r->parts = np;
  if (np == 1) return r->d == d + 1 && d >= 2 ? kStarFan : kStarNone;  // (one part: a fan, the cycle is above)
  return kStarParts;
}

// Where a ring record's triangles go: the cut part's slots from ka on, l1 of them to v1 and l2
// to v2, the rest of it to s; every other part p wholly to to[p] (0 s, 1 v1, 2 v2). Their
// corners of s move as dm_replace would one by one (the same corner lists: s's keeps its
// order, each moved corner goes to the head of its new list in turn), first the arcs in
// cycle order, then the other parts, each in its slot order, in one pass over s's list; an
// empty slot moves nothing. s's list is the star's n corners after `extra` corners the record
// added at its head.
STRATA_SIZE_NOINLINE static inline void contract_ring_move(DynMesh& m, uint32_t s, const ContractRing& r, uint32_t extra, uint32_t cut,
                                      uint32_t ka, uint32_t l1, uint32_t l2, const uint8_t* to, uint32_t v1,
                                      uint32_t v2) {
  uint32_t* const next = m.corner_next;
  const uint32_t o = r.part_first[cut], d = r.part_slots[cut], l = l1 + l2;
  auto dest = [&](uint32_t g) -> uint32_t {  // where slot g goes: 0 s, 1 v1, 2 v2
    if (g >= o && g < o + d) {
      const uint32_t k = g - o, off = k >= ka ? k - ka : k + d - ka;
      return off < l1 ? 1 : off < l ? 2 : 0;
    }
    return to[r.part_of(g)];
  };
  uint32_t* link = &m.vfirst[s];
  for (uint32_t e = 0; e < extra; ++e) link = &next[*link];
  for (uint32_t i = 0; i < r.n; ++i) {  // the corners left with s, in their order
    if (dest(r.at[i]) != 0) continue;
    *link = r.corner[i];
    link = &next[r.corner[i]];
  }
  *link = kNone;
  m.work += extra + r.n;
  auto move = [&](uint32_t c, uint32_t w) {
    m.tri[c] = w;
    next[c] = m.vfirst[w];
    m.vfirst[w] = c;
  };
  for (uint32_t j = 0; j < l; ++j) {
    const uint32_t k = ka + j < d ? ka + j : ka + j - d;
    const uint32_t c = r.cyc[o + k];
    if (c != kNone) move(c, j < l1 ? v1 : v2);
  }
  for (uint32_t p = 0; p < r.parts; ++p) {
    if (p == cut || to[p] == 0) continue;
    for (uint32_t g = r.part_first[p]; g < r.part_first[p] + r.part_slots[p]; ++g)
      if (r.cyc[g] != kNone) move(r.cyc[g], to[p] == 1 ? v1 : v2);
  }
}

// Where a contraction level is (resumable decoding, format.h): its record count, the next
// record, the vertices older than the level, the residual contexts so far.
struct ContractCursor {
  uint32_t nops, i, level_first;
  uint32_t prev_s;  // header bit 14: the last record's survivor in this level (kNone: none yet)
  int started;
  int prev_mag[3];
  void init() {
    nops = i = level_first = 0;
    prev_s = kNone;
    started = 0;
    prev_mag[0] = prev_mag[1] = prev_mag[2] = 0;
  }
};

// Header bit 14: the prediction of t's vertex ids[j] (known: the bit mask of ids placed so far,
// the one at p among them) once the record's triangles are in place. If t's third vertex is
// not placed yet, it first goes to the mean of its placed neighbours (p when it has none), and
// the record's isolated vertices wait at p: then every vertex of ids[j]'s star has a position
// both sides agree on. The prediction is then the intra-layer rounds' (kPredParaUmb): the mean
// of the parallelogram prediction and of the neighbours (level_parallelogram), or the
// neighbours' mean alone without a parallelogram; sx, sd: the star's plane sums.
static inline void contract_predict(DynMesh& m, const uint32_t ids[3], uint32_t j, uint32_t known, uint32_t first_new,
                                    const int32_t p[3], int32_t maxq, int32_t pred[3], int64_t sx[3], int64_t sd[3]) {
  uint32_t o = 3;
  for (uint32_t i = 0; i < 3; ++i)
    if (i != j && !(known & (1u << i))) o = i;
  if (o < 3) {
    int64_t sum[3] = {0, 0, 0};
    uint32_t n = 0;
    for (uint32_t cc = m.vfirst[ids[o]]; cc != kNone; cc = m.corner_next[cc]) {
      ++m.work;
      const uint32_t t = cc / 3, jj = cc % 3;
      for (uint32_t e = 1; e <= 2; ++e) {
        const uint32_t w = m.tri[3 * t + (jj + e) % 3];
        const bool placed = w < first_new || (w == ids[0] && (known & 1)) || (w == ids[1] && (known & 2)) ||
                            (w == ids[2] && (known & 4));
        if (!placed) continue;
        ++n;
        for (int k = 0; k < 3; ++k) sum[k] += m.q[3 * (size_t)w + k];
      }
    }
    for (int k = 0; k < 3; ++k)
      m.q[3 * (size_t)ids[o] + k] = n ? (uint16_t)((2 * sum[k] + n) / (2 * (int64_t)n)) : (uint16_t)p[k];
  }
  int64_t ps[3], us[3] = {0, 0, 0};
  uint32_t nu = 0, np = 0, deg = 0;
  for (uint32_t cc = m.vfirst[ids[j]]; cc != kNone && deg <= kMaxRing; cc = m.corner_next[cc]) ++deg;
  if (deg <= kMaxRing) {  // (each corner walks a neighbour's corner list: at most kMaxRing of them)
    np = level_parallelogram(m, ids[j], ps, us, &nu, sx, sd);
  } else {
    // (the plane from the first kMaxPlaneTriangles corners: a hostile record's n2 triangles
    // could otherwise take the sums past 64 bits)
    for (int k = 0; k < 3; ++k) sx[k] = sd[k] = 0;
    for (uint32_t cc = m.vfirst[ids[j]]; cc != kNone; cc = m.corner_next[cc]) {
      ++m.work;
      const uint32_t t = cc / 3, jj = cc % 3;
      const uint16_t* qa = m.q + 3 * (size_t)m.tri[3 * t + (jj + 1) % 3];
      const uint16_t* qb = m.q + 3 * (size_t)m.tri[3 * t + (jj + 2) % 3];
      for (int k = 0; k < 3; ++k) us[k] += qa[k];
      if (nu++ < kMaxPlaneTriangles) plane_add(qa, qb, sx, sd);
    }
  }
  for (int k = 0; k < 3; ++k) {
    const int64_t umb = nu ? (2 * us[k] + nu) / (2 * (int64_t)nu) : p[k];  // >= 0: the floor
    const int64_t x = np ? floor_shift(floor_div(2 * ps[k] + np, 2 * (int64_t)np) + umb + 1, 1) : umb;
    pred[k] = (int32_t)(x < 0 ? 0 : x > maxq ? maxq : x);
  }
}

// A record costs the budget 2 units and one more per 8 corners of its survivor's star; the
// level pauses between records.
template <class Coder, class Oracle>
strata_status contract_level_code_k(Coder& c, Coder& g, Oracle& o, DynMesh& m, ContractModels& md, int bits,
                                    uint32_t* first_changed, ContractCursor& K, uint64_t* budget) {
  const int32_t maxq = (int32_t)((1u << bits) - 1);
  if (!K.started) {
    uint32_t nops = Coder::kEnc ? o.count() : 0;
    if (!c.u(md.n2, nops) || nops > m.vcap) return STRATA_E_CORRUPT;  // n2's model: the count is rare
    K.nops = nops;
    K.level_first = m.vcount;  // the vertices older than the level
    K.started = 1;
  }
  const uint32_t nops = K.nops, level_first = K.level_first;
  int* const prev_mag = K.prev_mag;
  for (; K.i < nops; ++K.i) {
    if (*budget == 0) return kSuspended;
    const uint32_t i = K.i;
    if (c.exhausted() || g.exhausted()) return STRATA_E_CORRUPT;  // records past the end of the data
    ContractRecord r{};
    if (Coder::kEnc) o.record(i, &r);
    int exists = r.exists;
    c.b(md.exists, exists);
    uint32_t s = kNone;
    if (exists) {
      const int nb = bit_length(m.vcount);
      uint32_t sv = Coder::kEnc ? r.s : 0;
      // Header bit 14: after the level's first survivor, a bit for "above the last one", then
      // the gap to it (the encoder sorts the records of a batch by survivor).
      int up = 0;
      if (m.compact_contraction && K.prev_s != kNone) {
        up = Coder::kEnc ? sv > K.prev_s : 0;
        c.b(md.s_up, up);
      }
      if (up) {
        uint32_t gap = Coder::kEnc ? sv - K.prev_s - 1 : 0;
        if (!c.u(md.s_gap, gap) || gap >= m.vcount - K.prev_s - 1) return STRATA_E_CORRUPT;
        sv = K.prev_s + 1 + gap;
      } else {
        if constexpr (Coder::kEnc) c.direct(sv, nb);
        else sv = c.direct(nb);
      }
      if (sv >= m.vcount) return STRATA_E_CORRUPT;
      s = sv;
      K.prev_s = s;
      // A survivor meets at most kMaxContractStar triangles (the encoder never contracts a larger
      // star), so no record walks more than that many corners.
      uint32_t deg = 0;
      for (uint32_t cc = m.vfirst[s]; cc != kNone; cc = m.corner_next[cc])
        if (++deg > kMaxContractStar) return STRATA_E_CORRUPT;
      m.work += deg;
      const uint64_t cost = deg / 8;
      *budget -= *budget < cost ? *budget : cost;
    }
    *budget -= *budget < 2 ? *budget : 2;
    int hole = r.hole;
    uint32_t n3 = r.n3, n_iso = r.n_iso;
    // Header bit 14: a survivor whose coarse star is one cycle (contract_ring) says whether the
    // record is a ring record: t's three type II triangles have their third vertices on the
    // cycle and split it into three arcs, the triangles of each arc going to s, v1, v2.
    ContractRing R;
    uint32_t rd = 0, ka = 0, l1 = 0, l2 = 0, missing = 0, cut = 0;
    uint8_t to[kMaxStarParts] = {0};
    const uint32_t* ring_v = R.verts;
    int ring = 0;
    const uint32_t star = m.compact_contraction && exists ? contract_ring(m, s, &R, m.star_records != 0) : kStarNone;
    if (star != kStarNone) {
      if (Coder::kEnc) ring = o.ring(i, R, &cut, to, &missing, &ka, &l1, &l2) ? 1 : 0;
      c.b(star == kStarCycle ? md.ring : star == kStarFan ? md.fan : md.parts, ring);
    }
    if (ring) {
      hole = 0;
      n3 = n_iso = 0;
      // Header bit 15: a star of several parts names the one t's type II triangles cut (the
      // others go whole to s, v1 or v2, below).
      if (star == kStarParts) {
        const int nb = bit_length(R.parts);
        if constexpr (Coder::kEnc) c.direct(cut, nb);
        else cut = c.direct(nb);
        if (cut >= R.parts) return STRATA_E_CORRUPT;
      }
      rd = R.part_slots[cut];
      ring_v = R.verts + R.part_first[cut];
      const int nb = bit_length(rd);
      // Header bit 15: a record over a fan says which of t's type II triangles is missing (0
      // none; 1, 2, 3: the one on (s, v1), (v1, v2), (v2, s)), its edge a boundary edge of the
      // finer mesh; the empty slot is then the last slot of the arc before that cut (of s, v1,
      // v2), which fixes one of ka, l1, l2.
      if (R.cyc[R.part_first[cut] + rd - 1] == kNone && (!c.u(md.fan_missing, missing) || missing > 3))
        return STRATA_E_CORRUPT;
      if (missing != 1) {
        if constexpr (Coder::kEnc) c.direct(ka, nb);
        else ka = c.direct(nb);
        if (ka >= rd) return STRATA_E_CORRUPT;
      }
      if (missing != 2 && (!c.u(md.arc[0], l1) || l1 > rd - ka * (missing == 3))) return STRATA_E_CORRUPT;
      if (missing == 2) l1 = rd - ka;
      if (missing != 3 && (!c.u(md.arc[1], l2) || l2 > rd - l1)) return STRATA_E_CORRUPT;
      if (missing == 3) l2 = rd - ka - l1;
      if ((missing == 1 && l1 + l2 == rd) || (missing == 3 && l2 == 0)) return STRATA_E_CORRUPT;  // that arc holds the slot
      if (star == kStarParts)
        for (uint32_t p = 0; p < R.parts; ++p) {
          if (p == cut) continue;
          uint32_t w = to[p];
          if (!c.u(md.part_to, w) || w > 2) return STRATA_E_CORRUPT;
          to[p] = (uint8_t)w;
        }
    } else {
      c.b(md.hole, hole);
      if (!c.u(md.n3, n3) || !c.u(md.n_iso, n_iso)) return STRATA_E_CORRUPT;
    }
    const uint64_t new_v = (uint64_t)(exists ? 0 : 1) + 2 + n_iso;
    if (new_v > (uint64_t)m.vcap - m.vcount) return STRATA_E_CORRUPT;
    const uint32_t orig_head = exists ? m.vfirst[s] : kNone;
    const uint32_t first_new = m.vcount;
    if (!exists) {
      s = m.vcount++;
      m.vfirst[s] = kNone;
    }
    const uint32_t v1 = m.vcount++, v2 = m.vcount++;
    m.vfirst[v1] = m.vfirst[v2] = kNone;
    const uint32_t iso0 = m.vcount;
    for (uint32_t k = 0; k < n_iso; ++k) m.vfirst[m.vcount++] = kNone;
    if (first_changed && s < *first_changed) *first_changed = s;
    if (m.parent) {
      for (uint32_t v = first_new; v < m.vcount; ++v) m.parent[2 * (size_t)v] = m.parent[2 * (size_t)v + 1] = s;
      if (!exists) m.parent[2 * (size_t)s] = m.parent[2 * (size_t)s + 1] = kNone;
    }
    if (ring) {
      // t, its type II triangles (wound as the general record's with the reversed bit), the
      // arcs of v1 and v2 (from ka on, in cycle order); the rest stays with s.
      if (4 - (missing ? 1u : 0u) > m.tcap - m.tcount) return STRATA_E_CORRUPT;
      const uint32_t kb = (ka + l1) % rd, kc = (ka + l1 + l2) % rd;
      dm_append(m, s, v1, v2);
      if (missing != 1) dm_append(m, v1, s, ring_v[ka]);
      if (missing != 2) dm_append(m, v2, v1, ring_v[kb]);
      if (missing != 3) dm_append(m, s, v2, ring_v[kc]);
      // (s's list: the corners of t and of the first and third type II triangles, then the ring's)
      contract_ring_move(m, s, R, 3 - (missing == 1) - (missing == 3), cut, ka, l1, l2, to, v1, v2);
    } else {
      // Type III: t itself unless it was a hole, and its duplicates.
      if ((uint64_t)(hole ? 0 : 1) + n3 > (uint64_t)m.tcap - m.tcount) return STRATA_E_CORRUPT;
      if (!hole) dm_append(m, s, v1, v2);
      for (uint32_t j = 0; j < n3; ++j) {
        int rev = Coder::kEnc ? r.t3_orient[j] : 0;
        c.b(md.t3_orient, rev);
        if (rev) dm_append(m, s, v2, v1);
        else dm_append(m, s, v1, v2);
      }
      // Type II: the third vertex x, the edge of t, the orientation.
      uint32_t n2 = r.n2;
      if (!c.u(md.n2, n2) || n2 > m.tcap - m.tcount) return STRATA_E_CORRUPT;
      for (uint32_t j = 0; j < n2; ++j) {
        uint32_t cls = 0, idx = 0, e = 0;
        int rev = 0;
        if (Coder::kEnc) o.type2(i, j, &cls, &idx, &e, &rev);
        if (!c.u(md.x_class, cls) || cls > 2) return STRATA_E_CORRUPT;
        uint32_t x = kNone;
        if (cls == 0) {
          if (!c.u(md.x_slot, idx)) return STRATA_E_CORRUPT;
          uint32_t k = 0;
          for (uint32_t cc = orig_head; cc != kNone && x == kNone; cc = m.corner_next[cc]) {
            if (++m.work > m.work_limit) return STRATA_E_LIMIT;
            const uint32_t t = cc / 3, jj = cc % 3;
            if (k++ == idx) x = m.tri[3 * t + (jj + 1) % 3];
            else if (k++ == idx) x = m.tri[3 * t + (jj + 2) % 3];
          }
        } else if (cls == 1) {
          if (!c.u(md.x_iso, idx) || idx >= n_iso) return STRATA_E_CORRUPT;
          x = iso0 + idx;
        } else {
          const int nb = bit_length(first_new);
          if constexpr (Coder::kEnc) c.direct(idx, nb);
          else idx = c.direct(nb);
          if (idx < first_new) x = idx;
        }
        if (x == kNone || x == s) return STRATA_E_CORRUPT;
        if (!c.u(md.edge, e) || e > 2) return STRATA_E_CORRUPT;
        c.b(md.t2_orient, rev);
        const uint32_t tv[3] = {s, v1, v2};
        const uint32_t a = tv[e], b = tv[(e + 1) % 3];
        if (rev) dm_append(m, b, a, x);
        else dm_append(m, a, b, x);
      }
      // Type I: every triangle around s in the coarse mesh (its corners in corner-list order, those
      // the record added skipped) meets s, v1 or v2.
      int prev = 0;
      for (uint32_t cc = orig_head; cc != kNone;) {
        if (++m.work > m.work_limit) return STRATA_E_LIMIT;
        const uint32_t nxt = m.corner_next[cc], t = cc / 3;
        uint32_t to = Coder::kEnc ? o.type1(i, t) : 0;
        int moved = to != 0, second = to == 2;
        c.b(md.t1_moved[prev], moved);
        if (moved) {
          c.b(md.t1_second[prev], second);
          dm_replace(m, t, s, second ? v2 : v1);
        }
        prev = moved ? 1 + second : 0;
        cc = nxt;
      }
    }
    // Positions.
    {
      int32_t p[3];
      for (int k = 0; k < 3; ++k) {
        if (exists) {
          p[k] = m.q[3 * (size_t)s + k];
        } else {
          const int32_t want = !Coder::kEnc ? 0
                               : m.vertex_placement ? (int32_t)r.pos[r.at < 3 ? r.at : 0][k]
                                                    : (int32_t)((int64_t)(r.pos[0][k] + r.pos[1][k] + r.pos[2][k] + 1) / 3);
          int32_t d = Coder::kEnc ? want - (maxq + 1) / 2 : 0;
          if (!g.s(md.p_res[k], d)) return STRATA_E_CORRUPT;
          const int64_t x = (int64_t)(maxq + 1) / 2 + d;
          if (x < 0 || x > maxq) return STRATA_E_CORRUPT;
          p[k] = (int32_t)x;
        }
      }
      // A survivor older than the level moves: the first time, keep where it was (its geomorph
      // start, dm_moved_in); its parents were only needed in the level that made it.
      uint16_t before[3];
      if (m.parent && exists && s < level_first && !dm_moved_in(m.parent, s, m.level, before)) {
        m.parent[2 * (size_t)s] = kMovedMark | (m.level & 0x7FFFu) << 16 | m.q[3 * (size_t)s + 2];
        m.parent[2 * (size_t)s + 1] = (uint32_t)m.q[3 * (size_t)s] | (uint32_t)m.q[3 * (size_t)s + 1] << 16;
      }
      // The isolated vertices' axis k, relative to p.
      auto iso_axis = [&](int k) {
        for (uint32_t j = 0; j < n_iso; ++j) {
          int32_t d = Coder::kEnc ? (int32_t)r.iso_pos[3 * (size_t)j + k] - p[k] : 0;
          if (!g.s(md.res[k][3], d)) return false;
          const int64_t x = (int64_t)p[k] + d;
          if (x < 0 || x > maxq) return false;
          m.q[3 * (size_t)(iso0 + j) + k] = (uint16_t)x;
        }
        return true;
      };
      if (m.vertex_placement) {
        uint32_t at = Coder::kEnc ? r.at : 0;
        if (!g.u(md.at, at) || at > 2) return STRATA_E_CORRUPT;
        const uint32_t ids[3] = {s, v1, v2};
        for (int k = 0; k < 3; ++k) m.q[3 * (size_t)ids[at] + k] = (uint16_t)p[k];
        uint32_t known = 1u << at;  // of ids: those placed so far
        if (m.compact_contraction)  // the isolated vertices, coded last, wait at p (contract_predict reads them)
          for (uint32_t v = iso0; v < iso0 + n_iso; ++v)
            for (int k = 0; k < 3; ++k) m.q[3 * (size_t)v + k] = (uint16_t)p[k];
        for (uint32_t j = 0; j < 3; ++j) {
          if (j == at) continue;
          // (Tried: against the plane of s's coarse star, as level_plane_code does; 1-2% more
          // contraction bytes on most of the corpus: coarse stars are poor planes.)
          if (m.compact_contraction) {
            // Header bit 14: predicted from its star, coded in the frame of the star's plane.
            int32_t pred[3];
            int64_t sx[3], sd[3], nn[3];
            contract_predict(m, ids, j, known, first_new, p, maxq, pred, sx, sd);
            plane_normal(pred, sx, sd, nn);
            const PlaneFrame f = plane_frame(nn);
            int32_t rr[2] = {0, 0};
            for (int k = 0; k < 3; ++k) {
              const int a = f.axis[k];
              const int32_t off = k == 2 ? plane_offset(f, rr[0], rr[1], maxq) : 0;
              int32_t d = Coder::kEnc ? (int32_t)r.pos[j][a] - pred[a] - off : 0;
              if (!g.s(md.res[k][prev_mag[k]], d)) return STRATA_E_CORRUPT;
              prev_mag[k] = lv_mag(d);
              const int64_t x = (int64_t)pred[a] + off + d;
              if (x < 0 || x > maxq) return STRATA_E_CORRUPT;
              if (k < 2) rr[k] = (int32_t)(x - pred[a]);
              m.q[3 * (size_t)ids[j] + a] = (uint16_t)x;
            }
            known |= 1u << j;
            continue;
          }
          for (int k = 0; k < 3; ++k) {
            int32_t d = Coder::kEnc ? (int32_t)r.pos[j][k] - p[k] : 0;
            if (!g.s(md.res[k][prev_mag[k]], d)) return STRATA_E_CORRUPT;
            prev_mag[k] = lv_mag(d);
            const int64_t x = (int64_t)p[k] + d;
            if (x < 0 || x > maxq) return STRATA_E_CORRUPT;
            m.q[3 * (size_t)ids[j] + k] = (uint16_t)x;
          }
          known |= 1u << j;
        }
      }
      for (int k = 0; k < 3 && !m.vertex_placement; ++k) {
        const int64_t sum = Coder::kEnc ? (int64_t)r.pos[0][k] + r.pos[1][k] + r.pos[2][k] : 0;
        int rem = Coder::kEnc ? (int)(sum - 3 * (int64_t)p[k]) : 0;  // -1, 0 or 1
        int nz = rem != 0, neg = rem < 0;
        g.b(md.rem[k][0], nz);
        if (nz) g.b(md.rem[k][1], neg);
        rem = nz ? (neg ? -1 : 1) : 0;
        int32_t d1 = Coder::kEnc ? (int32_t)r.pos[1][k] - p[k] : 0;
        int32_t d2 = Coder::kEnc ? (int32_t)r.pos[2][k] - p[k] : 0;
        if (!g.s(md.res[k][prev_mag[k]], d1)) return STRATA_E_CORRUPT;
        prev_mag[k] = lv_mag(d1);
        if (!g.s(md.res[k][prev_mag[k]], d2)) return STRATA_E_CORRUPT;
        prev_mag[k] = lv_mag(d2);
        const int64_t x1 = (int64_t)p[k] + d1, x2 = (int64_t)p[k] + d2, x0 = 3 * (int64_t)p[k] + rem - x1 - x2;
        if (x0 < 0 || x0 > maxq || x1 < 0 || x1 > maxq || x2 < 0 || x2 > maxq) return STRATA_E_CORRUPT;
        m.q[3 * (size_t)s + k] = (uint16_t)x0;
        m.q[3 * (size_t)v1 + k] = (uint16_t)x1;
        m.q[3 * (size_t)v2 + k] = (uint16_t)x2;
        if (!iso_axis(k)) return STRATA_E_CORRUPT;  // (axis by axis, after the partners')
      }
      for (int k = 0; k < 3 && m.vertex_placement; ++k)  // vertex placement: after all of t's
        if (!iso_axis(k)) return STRATA_E_CORRUPT;
    }
    if (Coder::kEnc) o.expanded(i, s, first_new);
    if (m.work > m.work_limit) return STRATA_E_LIMIT;
  }
  return STRATA_OK;
}

// One contraction level in one call.
template <class Coder, class Oracle>
strata_status contract_level_code(Coder& c, Coder& g, Oracle& o, DynMesh& m, ContractModels& md, int bits,
                                  uint32_t* first_changed) {
  ContractCursor K;
  K.init();
  uint64_t budget = kUnlimited;
  return contract_level_code_k(c, g, o, m, md, bits, first_changed, K, &budget);
}

// The layering state the topology-preserving levels need, for the mesh the contractions
// rebuilt (whose numbering is the order in which vertices came back): for every contour rank
// whether it is in the mesh; for each one that is, its first vertex (equiprobable bits), its
// layer id (relative to the previous contour's), whether it is closed, then its vertices, each
// the next unassigned neighbour of the one before in corner-list order (0 ends the contour,
// k names the k-th candidate, one past the candidates escapes to any vertex).
struct LayeringModels {
  Prob present[2], closed;
  UintModel next[3];
  SintModel layer;
  void init() { prob_fill(*this); }
};

struct NullLayeringOracle {
  int present(uint32_t) { return 0; }
  uint32_t start(uint32_t) { return 0; }
  int closed(uint32_t) { return 0; }
  uint32_t layer(uint32_t) { return 0; }
  uint32_t next(uint32_t) { return kNone; }  // the vertex after v on its contour
};

// Where the layering is: the next contour rank, the vertices given a layer so far, the
// contexts. Kept from one part of the layering packet to the next (header bit 19).
struct LayeringCursor {
  uint32_t r, assigned;
  int64_t prev_layer;
  int prev_present;
  uint32_t cleared;  // the vertices whose layer and contour link are reset so far (all: started)
  // A section in progress (its ranks end before `end`), and a contour in progress: rank r's
  // walk is at vertex u (from st, layer lay, closed cl).
  int in_section, in_contour, cl;
  uint32_t end, st, u, lay;
  void init() {
    r = assigned = 0;
    prev_layer = 0;
    prev_present = 1;
    cleared = 0;
    in_section = in_contour = cl = 0;
    end = st = u = lay = 0;
  }
};

constexpr uint32_t kLayeringResetPerUnit = 256;  // vertices reset per budget unit

// Sets m.cnext, m.layer (every vertex must get one) and starts[0 .. n_ranks). One section of the
// layering packet: all the ranks, or with parts (header bit 19, kFlagLayeringParts) the section
// starts with how many ranks it codes (part_count_code over the ranks left; the encoder gives it
// in part_ranks), and the cursor goes on from the last part. *done: the last rank is coded (then
// every vertex must have its layer). Resumable (kSuspended, format.h): a rank and a vertex a
// contour's walk visits each cost a unit of *budget (and the first call's reset of the
// vertices a unit per kLayeringResetPerUnit); it pauses before any rank and any vertex, and
// the next call, with the same coder and cursor, goes on from there.
template <class Coder, class Oracle>
strata_status layering_code_k(Coder& c, Oracle& o, DynMesh& m, LayeringModels& md, uint32_t* starts, uint32_t n_ranks,
                              LayeringCursor& K, bool parts, uint32_t part_ranks, bool* done, uint64_t* budget) {
  *done = false;
  while (K.cleared < m.vcount) {  // the first call (the mesh does not change between parts)
    if (*budget == 0) return kSuspended;
    --*budget;
    const uint32_t to = m.vcount - K.cleared > kLayeringResetPerUnit ? K.cleared + kLayeringResetPerUnit : m.vcount;
    for (uint32_t v = K.cleared; v < to; ++v) {
      m.layer[v] = kNone;
      m.cnext[v] = kNone;
    }
    K.cleared = to;
  }
  if (!K.in_section) {
    uint32_t end = n_ranks;
    if (parts) {
      uint32_t count = part_ranks;
      if (!part_count_code(c, n_ranks - K.r, &count)) return STRATA_E_CORRUPT;
      end = K.r + count;
    }
    K.end = end;
    K.in_section = 1;
  }
  const uint32_t end = K.end;
  const int nb = bit_length(m.vcount);
  uint32_t assigned = K.assigned;  // (in a register in the walk; stored where the call returns)
  for (; K.r < end; ++K.r) {
    const uint32_t r = K.r;
    if (!K.in_contour) {
      if (*budget == 0) {
        K.assigned = assigned;
        return kSuspended;
      }
      --*budget;
      if (c.exhausted()) return STRATA_E_CORRUPT;  // ranks past the end of the section
      int pr = Coder::kEnc ? o.present(r) : 0;
      c.b(md.present[K.prev_present], pr);
      K.prev_present = pr;
      starts[r] = kNone;
      if (!pr) continue;
      uint32_t st = Coder::kEnc ? o.start(r) : 0;
      if constexpr (Coder::kEnc) c.direct(st, nb);
      else st = c.direct(nb);
      if (st >= m.vcount || m.layer[st] != kNone) return STRATA_E_CORRUPT;
      int32_t dl = Coder::kEnc ? (int32_t)((int64_t)o.layer(r) - K.prev_layer) : 0;
      if (!c.s(md.layer, dl)) return STRATA_E_CORRUPT;
      const int64_t lay = K.prev_layer + dl;
      if (lay < 0 || lay >= (int64_t)kNone) return STRATA_E_CORRUPT;
      K.prev_layer = lay;
      int cl = Coder::kEnc ? o.closed(r) : 0;
      c.b(md.closed, cl);
      starts[r] = st;
      m.layer[st] = (uint32_t)lay;
      ++assigned;
      K.st = K.u = st;
      K.lay = (uint32_t)lay;
      K.cl = cl;
      K.in_contour = 1;
    }
    uint32_t u = K.u;
    const uint32_t lay = K.lay;
    while (true) {
      if (*budget == 0) {
        K.u = u;
        K.assigned = assigned;
        return kSuspended;
      }
      --*budget;
      uint32_t ncand = 0;
      for (uint32_t cc = m.vfirst[u]; cc != kNone; cc = m.corner_next[cc]) {
        if (++m.work > m.work_limit) return STRATA_E_LIMIT;
        const uint32_t j = cc % 3;  // corners (j + 1) % 3, (j + 2) % 3:
        ncand += (m.layer[m.tri[j == 2 ? cc - 2 : cc + 1]] == kNone) + (m.layer[m.tri[j == 0 ? cc + 2 : cc - 1]] == kNone);
      }
      uint32_t k = 0, x = kNone;
      if (Coder::kEnc) {
        const uint32_t want = o.next(u);
        if (want != kNone) {
          k = ncand + 1;
          uint32_t i = 0;
          for (uint32_t cc = m.vfirst[u]; cc != kNone && k == ncand + 1; cc = m.corner_next[cc]) {
            const uint32_t t = cc / 3, j = cc % 3;
            for (uint32_t h = 1; h <= 2 && k == ncand + 1; ++h) {
              const uint32_t y = m.tri[3 * t + (j + h) % 3];
              if (m.layer[y] != kNone) continue;
              ++i;
              if (y == want) k = i;
            }
          }
          if (k == ncand + 1) x = want;
        }
      }
      if (!c.u(md.next[ncand < 2 ? ncand : 2], k) || k > ncand + 1) return STRATA_E_CORRUPT;
      if (k == 0) break;
      if (k <= ncand) {
        uint32_t i = 0;
        for (uint32_t cc = m.vfirst[u]; cc != kNone && x == kNone; cc = m.corner_next[cc]) {
          const uint32_t t = cc / 3, j = cc % 3;
          for (uint32_t h = 1; h <= 2 && x == kNone; ++h) {
            const uint32_t y = m.tri[3 * t + (j + h) % 3];
            if (m.layer[y] == kNone && ++i == k) x = y;
          }
        }
      } else {
        uint32_t xv = Coder::kEnc ? x : 0;
        if constexpr (Coder::kEnc) c.direct(xv, nb);
        else xv = c.direct(nb);
        x = xv;
      }
      if (x >= m.vcount || m.layer[x] != kNone) return STRATA_E_CORRUPT;
      m.cnext[u] = x;
      m.layer[x] = lay;
      ++assigned;
      u = x;
    }
    if (K.cl) m.cnext[u] = K.st;
    K.in_contour = 0;
  }
  K.in_section = 0;
  K.assigned = assigned;
  *done = end == n_ranks;
  return !*done || assigned == m.vcount ? STRATA_OK : STRATA_E_CORRUPT;
}

// The whole layering in one section (a layering packet without parts).
template <class Coder, class Oracle>
strata_status layering_code(Coder& c, Oracle& o, DynMesh& m, LayeringModels& md, uint32_t* starts, uint32_t n_ranks) {
  LayeringCursor k;
  k.init();
  bool done = false;
  uint64_t budget = kUnlimited;
  return layering_code_k(c, o, m, md, starts, n_ranks, k, false, 0, &done, &budget);
}

}  // namespace strata
