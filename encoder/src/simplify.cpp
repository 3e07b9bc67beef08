#include "simplify.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "mesh_store.hpp"
#include "refine.h"
#include "refine_inter.h"

namespace strata {

namespace {

#define REJECT(k) do { ++w.reasons[k]; return false; } while (0)

using Tri = std::array<uint32_t, 3>;

Tri canonical(const uint32_t* t) {
  int j = (t[1] < t[0] && t[1] < t[2]) ? 1 : (t[2] < t[0] && t[2] < t[1]) ? 2 : 0;
  return {t[j], t[(j + 1) % 3], t[(j + 2) % 3]};
}

struct V3 {
  double x, y, z;
};
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator*(double k, V3 a) { return {k * a.x, k * a.y, k * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// Squared distance from p to the triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
double point_tri_d2(V3 p, V3 a, V3 b, V3 c) {
  V3 ab = b - a, ac = c - a, ap = p - a;
  double d1 = dot(ab, ap), d2 = dot(ac, ap);
  V3 r;
  if (d1 <= 0 && d2 <= 0) r = a;
  else {
    V3 bp = p - b;
    double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) r = b;
    else {
      double vc = d1 * d4 - d3 * d2;
      if (vc <= 0 && d1 >= 0 && d3 <= 0) r = a + (d1 / (d1 - d3)) * ab;
      else {
        V3 cp = p - c;
        double d5 = dot(ab, cp), d6 = dot(ac, cp);
        if (d6 >= 0 && d5 <= d6) r = c;
        else {
          double vb = d5 * d2 - d1 * d6;
          if (vb <= 0 && d2 >= 0 && d6 <= 0) r = a + (d2 / (d2 - d6)) * ac;
          else {
            double va = d3 * d6 - d5 * d4;
            if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) r = b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
            else {
              double den = va + vb + vc;
              if (den <= 0) {  // degenerate: the nearest vertex
                double da = dot(p - a, p - a), db = dot(p - b, p - b), dc = dot(p - c, p - c);
                return std::min(da, std::min(db, dc));
              }
              r = a + (vb / den) * ab + (vc / den) * ac;
            }
          }
        }
      }
    }
  }
  V3 d = p - r;
  return dot(d, d);
}

constexpr double kInf = 1e300;

// Why an inter-layer round refuses a contour (STRATA_TRACE_SIMPLIFY prints them per round, by
// the contour's length): open; a vertex whose star is not two fans with a side each (its
// neighbours in the contour form a triangle with it, or it lies on the boundary); a chord (a
// vertex of the contour itself, not next to it, on a vertex's side: the layer is two vertices
// thick there); a vertex of another contour of the same layer on a side; neighbours in two
// contours below, or above (and of those, when one of the two is a closed 3-vertex contour, a
// cap where the breadth-first front closes); the contour below or above already changed in
// this round; anything else (the band's own checks).
enum InterReject { kRejOpen, kRejStar, kRejChord, kRejSameLayer, kRejTwoBelow, kRejTwoAbove, kRejTwoAboveCap,
                   kRejTouched, kRejOther, kRejKinds };
struct InterTrace {
  size_t candidates = 0, removed = 0;
  size_t why[kRejKinds][4] = {};  // by length: 3, 4-9, 10-29, 30 and more
};

struct Work : MeshStore {
  size_t* reasons = nullptr;  // SimplifyResult::reject_reasons
  InterTrace* itrace = nullptr;  // STRATA_TRACE_SIMPLIFY: this inter-layer round's refusals
  bool inter_reject(int kind, size_t n) {
    if (itrace) ++itrace->why[kind][n <= 3 ? 0 : n < 10 ? 1 : n < 30 ? 2 : 3];
    return false;
  }
  // Error-driven removal (SimplifyOptions::error_driven): every removed vertex is represented
  // by a surviving one (rep: the removed vertices each survivor stands for), and a removal is
  // measured by the distance of those fine vertices to the coarse triangles that replace the
  // star, and of those triangles' centroids to the star.
  bool measure = false;
  bool guard = false;  // the threshold applies (until the rounds stall with it)
  double tau = kInf;   // removals measured above this wait for a later round
  std::vector<std::vector<uint32_t>> rep;
  bool accumulate = false;  // SimplifyOptions::error_accumulate
  std::vector<double> acc;  // per vertex: the error bound of the triangles around it so far

  V3 pos(uint32_t v) const { return {(double)q[3 * (size_t)v], (double)q[3 * (size_t)v + 1], (double)q[3 * (size_t)v + 2]}; }
  // The error of replacing v's star (fine, as wound) by `coarse`.
  template <class TriT>
  double removal_error(uint32_t v, const std::vector<TriT>& coarse, const std::vector<TriT>& fine) {
    double e = 0;
    for (const TriT& t : coarse) {
      V3 a = pos(t[0]), b = pos(t[1]), c = pos(t[2]);
      const V3 samples[4] = {(1.0 / 3) * (a + b + c), 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)};
      for (int k = 0; k < 4; ++k) {
        double best = kInf;
        for (const TriT& f : fine) best = std::min(best, point_tri_d2(samples[k], pos(f[0]), pos(f[1]), pos(f[2])));
        e = std::max(e, best);
      }
    }
    {
      // v itself lies under the patch; past the threshold already, the rest does not matter.
      V3 p = pos(v);
      double best = kInf;
      for (const TriT& t : coarse) best = std::min(best, point_tri_d2(p, pos(t[0]), pos(t[1]), pos(t[2])));
      e = std::max(e, best);
      if (!accumulate && tau < 1e299 && e > tau * tau) return std::sqrt(e);
    }
    // The fine vertices v stands for may lie under the triangles around the new patch as well
    // as under it: the patch and the triangles of its vertices that are not v's.
    std::vector<std::array<uint32_t, 3>> near;
    for (const TriT& t : coarse) near.push_back({t[0], t[1], t[2]});
    if (!rep[v].empty()) {
      std::vector<uint32_t> slots;
      for (const TriT& t : coarse)
        for (int j = 0; j < 3; ++j)
          for (uint32_t c = m.vfirst[t[j]]; c != kNone; c = m.corner_next[c]) {
            const uint32_t* x = m.tri + 3 * (size_t)(c / 3);
            if (!tri_has(x, v)) slots.push_back(c / 3);
          }
      std::sort(slots.begin(), slots.end());
      slots.erase(std::unique(slots.begin(), slots.end()), slots.end());
      for (uint32_t sl : slots) near.push_back({m.tri[3 * sl], m.tri[3 * sl + 1], m.tri[3 * sl + 2]});
    }
    auto fine_pt = [&](uint32_t u, size_t count) {
      V3 p = pos(u);
      double best = kInf;
      for (size_t i = 0; i < count; ++i) best = std::min(best, point_tri_d2(p, pos(near[i][0]), pos(near[i][1]), pos(near[i][2])));
      e = std::max(e, best);
    };
    for (uint32_t u : rep[v]) fine_pt(u, near.size());
    if (accumulate) {
      double a = acc[v];
      for (const TriT& t : fine)
        for (int k = 0; k < 3; ++k) a = std::max(a, acc[t[k]]);
      return std::sqrt(e) + a;
    }
    return std::sqrt(e);
  }
  // v is gone: the vertices it stood for, and itself, go to the nearest of `to`.
  void hand_over(uint32_t v, const std::vector<uint32_t>& to) {
    auto give = [&](uint32_t u) {
      uint32_t best = kNone;
      double bd = kInf;
      for (uint32_t t : to) {
        V3 d = pos(u) - pos(t);
        if (dot(d, d) < bd) { bd = dot(d, d); best = t; }
      }
      rep[best].push_back(u);
    };
    give(v);
    for (uint32_t u : rep[v]) give(u);
    std::vector<uint32_t>().swap(rep[v]);
  }

  std::vector<uint32_t> star(uint32_t v) {  // slots around v
    std::vector<uint32_t> s;
    for (uint32_t c = m.vfirst[v]; c != kNone; c = m.corner_next[c]) s.push_back(c / 3);
    return s;
  }
  bool edge_exists(uint32_t a, uint32_t b) {
    for (uint32_t c = m.vfirst[a]; c != kNone; c = m.corner_next[c])
      if (tri_has(m.tri + 3 * (size_t)(c / 3), b)) return true;
    return false;
  }
  void remove_slots(std::vector<uint32_t> slots) {
    std::sort(slots.begin(), slots.end());
    slots.erase(std::unique(slots.begin(), slots.end()), slots.end());
    for (size_t i = slots.size(); i-- > 0;) dm_remove(m, slots[i]);
  }
  void add(const std::vector<Tri>& ts) {
    for (const Tri& t : ts) dm_append(m, t[0], t[1], t[2]);
  }
  std::vector<Tri> star_tris(uint32_t v) {
    std::vector<Tri> r;
    for (uint32_t s : star(v)) r.push_back(canonical(m.tri + 3 * (size_t)s));
    std::sort(r.begin(), r.end());
    return r;
  }
};

// One arc of v's link, from vL to vR, starting with triangle t0 = (v, vL, z0): p_1..p_n and the
// winding (sigma: the triangles are wound v -> vL -> p_1, v -> p_i -> p_{i+1}, v -> p_n -> vR).
// Returns false unless it is a simple fan of at most kMaxIntraFan vertices.
bool walk_arc(Work& w, uint32_t v, uint32_t vL, uint32_t vR, uint32_t t0, uint32_t z0, std::vector<uint32_t>& p,
              int& sigma) {
  DynMesh& m = w.m;
  p.clear();
  if (z0 == vR) return false;  // the triangle (v, vL, vR): vL and vR are already joined
  sigma = tri_wound(m.tri + 3 * (size_t)t0, v, vL) ? 1 : 0;
  uint32_t prev_t = t0, cur = z0;
  p.push_back(cur);
  while (true) {
    uint32_t nt = kNone, nz = kNone, cnt = 0;
    for (uint32_t c = m.vfirst[v]; c != kNone; c = m.corner_next[c]) {
      uint32_t s = c / 3;
      if (s == prev_t) continue;
      const uint32_t* t = m.tri + 3 * (size_t)s;
      if (!tri_has(t, cur)) continue;
      ++cnt;
      nt = s;
      nz = tri_third(t, v, cur);
    }
    if (cnt != 1) return false;  // a boundary or a non-manifold edge inside the arc
    if (tri_wound(m.tri + 3 * (size_t)nt, v, cur) != sigma) return false;
    if (nz == vR) return true;
    if (nz == vL || p.size() >= kMaxIntraFan) return false;
    if (std::find(p.begin(), p.end(), nz) != p.end()) return false;
    p.push_back(nz);
    prev_t = nt;
    cur = nz;
  }
}

// The two sides of v's star: pp (towards the previous layer) and pn (the next one), each a fan
// from vL to vR, or empty where v lies on the mesh boundary. A side may pass through vertices of
// v's own layer, but its middle vertex p_m (which the refinement finds on the edge (vL, vR))
// must lie off the layer, and a side never reaches both neighbouring layers.
// The two sides of v's star: pp and pn, each a fan of v's link from vL to vR, or empty where
// v lies on the mesh boundary. The refinement finds a side from the apex p_m of its coarse
// triangle on (vL, vR): below v's layer means the previous side, above the next; a side whose
// p_m lies in v's own layer is known as the other one. The encoder assigns the arcs so that
// rule finds them again; the vertices inside an arc may lie in any layer.
bool star_sides(Work& w, uint32_t v, uint32_t vL, uint32_t vR, std::vector<uint32_t>& pp, int& sp,
                std::vector<uint32_t>& pn, int& sn, int* dent_out = nullptr) {
  DynMesh& m = w.m;
  const uint32_t L = m.layer[v];
  uint32_t ts[3], zs[3], n = 0;
  for (uint32_t c = m.vfirst[v]; c != kNone; c = m.corner_next[c]) {
    const uint32_t* t = m.tri + 3 * (size_t)(c / 3);
    if (!tri_has(t, vL)) continue;
    if (n == 2) return false;  // non-manifold edge (v, vL)
    ts[n] = c / 3;
    zs[n] = tri_third(t, v, vL);
    ++n;
  }
  if (n == 0) return false;
  std::vector<uint32_t> arc[2];
  int sig[2] = {1, 1}, cls[2] = {0, 0};  // class of p_m: -1 below, +1 above, 0 own layer
  size_t used = 0;
  int dent = -1;  // which arc is the dent triangle (v, vL, vR)
  for (uint32_t i = 0; i < n; ++i) {
    if (zs[i] == vR) {
      // A dent: the class that tells the other side apart is the apex beyond (vL, vR).
      if (!dent_out || dent >= 0 || n != 2) return false;
      uint32_t t, x;
      if (dm_edge_others(m, vL, vR, ts[i], &t, &x) != 1 || x == kNone) return false;
      cls[i] = m.layer[x] < L ? -1 : m.layer[x] > L ? 1 : 0;
      dent = (int)i;
      used += 1;
      continue;
    }
    if (!walk_arc(w, v, vL, vR, ts[i], zs[i], arc[i], sig[i])) return false;
    const uint32_t pm = arc[i][(arc[i].size() + 1) / 2 - 1];
    cls[i] = m.layer[pm] < L ? -1 : m.layer[pm] > L ? 1 : 0;
    used += arc[i].size() + 1;
  }
  if (dent_out) *dent_out = dent >= 0;
  int prev_arc;
  if (n == 1) {
    if (cls[0] == 0) return false;
    prev_arc = cls[0] < 0 ? 0 : -1;
  } else {
    if (cls[0] == cls[1]) return false;  // the refinement could not tell the sides apart
    prev_arc = (cls[0] < cls[1]) ? 0 : 1;
  }
  pp.clear();
  pn.clear();
  for (uint32_t i = 0; i < n; ++i) {
    if ((int)i == dent) continue;  // the dent's side stays empty
    if ((int)i == prev_arc) { pp = arc[i]; sp = sig[i]; }
    else { pn = arc[i]; sn = sig[i]; }
  }
  if (dent >= 0) {
    // The dent triangle must continue the other side's winding: (v, vR, vL) when it is wound
    // v -> vL -> p_1.
    const int s2 = pp.empty() ? sn : sp;
    if (tri_wound(m.tri + 3 * (size_t)ts[dent], v, vR) != s2) return false;
  }
  // Nothing else may touch v; with one arc, v must lie on the boundary.
  size_t deg = 0;
  for (uint32_t c = m.vfirst[v]; c != kNone; c = m.corner_next[c]) ++deg;
  return deg == used;
}

// The coarse triangulation of one side (Figure 7).
void coarse_side(uint32_t vL, uint32_t vR, const std::vector<uint32_t>& p, int sigma, std::vector<Tri>& out) {
  const size_t n = p.size();
  if (!n) return;
  const size_t m = (n + 1) / 2;  // 1-based split: vL takes p_1..p_m
  auto put = [&](uint32_t a, uint32_t b, uint32_t c) { out.push_back(sigma ? Tri{a, b, c} : Tri{a, c, b}); };
  for (size_t i = 1; i < m; ++i) put(vL, p[i - 1], p[i]);
  put(vL, p[m - 1], vR);
  for (size_t i = m; i < n; ++i) put(vR, p[i - 1], p[i]);
}

// The error try_decimate would measure for removing v, without the checks it makes after
// the star (kInf when the star does not qualify).
double candidate_error(Work& w, uint32_t vL, uint32_t v, uint32_t vR) {
  DynMesh& m = w.m;
  const uint32_t L = m.layer[v];
  if (m.layer[vL] != L || m.layer[vR] != L) return kInf;
  std::vector<uint32_t> pp, pn;
  int sp = 1, sn = 1, dent = 0;
  const bool ok = star_sides(w, v, vL, vR, pp, sp, pn, sn, &dent);
  if (!ok || (pp.empty() && pn.empty())) return kInf;
  std::vector<Tri> coarse, fine_raw;
  coarse_side(vL, vR, pp, sp, coarse);
  coarse_side(vL, vR, pn, sn, coarse);
  for (uint32_t s : w.star(v)) fine_raw.push_back({m.tri[3 * s], m.tri[3 * s + 1], m.tri[3 * s + 2]});
  return w.removal_error(v, coarse, fine_raw);
}

bool try_decimate(Work& w, uint32_t vL, uint32_t v, uint32_t vR, IntraOp* op) {
  DynMesh& m = w.m;
  const uint32_t L = m.layer[v];
  if (m.layer[vL] != L || m.layer[vR] != L) REJECT(0);
  std::vector<uint32_t> pp, pn;
  int sp = 1, sn = 1, dent = 0;
  if (!star_sides(w, v, vL, vR, pp, sp, pn, sn, &dent)) REJECT(2);
  if (!dent && w.edge_exists(vL, vR)) REJECT(1);
  if (pp.empty() && pn.empty()) REJECT(4);
  std::vector<uint32_t> st = w.star(v);
  // The coarse edges must be new.
  for (auto* side : {&pp, &pn}) {
    const auto& p = *side;
    size_t n = p.size(), msplit = (n + 1) / 2;
    for (size_t i = 2; i <= msplit; ++i)
      if (w.edge_exists(vL, p[i - 1])) REJECT(6);
    for (size_t i = msplit; i < n; ++i)
      if (w.edge_exists(vR, p[i - 1])) REJECT(7);
  }
  std::vector<Tri> coarse;
  coarse_side(vL, vR, pp, sp, coarse);
  coarse_side(vL, vR, pn, sn, coarse);
  std::vector<Tri> fine = w.star_tris(v);
  std::vector<Tri> fine_raw;
  for (uint32_t s : st) fine_raw.push_back({m.tri[3 * s], m.tri[3 * s + 1], m.tri[3 * s + 2]});
  double err = 0;
  if (w.guard || w.accumulate) err = w.removal_error(v, coarse, fine_raw);
  if (w.guard && err > w.tau) REJECT(3);

  // Decimate, then rebuild with the shared refinement and compare.
  w.remove_slots(st);
  w.add(coarse);
  m.cnext[vL] = vR;
  strata_status s = intra_apply(m, vL, v, (uint32_t)pp.size(), (uint32_t)pn.size(), dent);
  bool ok = s == STRATA_OK && w.star_tris(v) == fine;
  if (s == STRATA_OK) {
    // Back to the coarse state either way: drop the rebuilt star.
    w.remove_slots(w.star(v));
    if (ok) {
      w.add(coarse);
      m.cnext[vL] = vR;
    }
  } else {
    // The refinement refused: take the coarse triangles out again.
    std::vector<uint32_t> cs;
    for (const Tri& t : coarse)
      for (uint32_t c = m.vfirst[t[0]]; c != kNone; c = m.corner_next[c]) {
        const uint32_t* x = m.tri + 3 * (size_t)(c / 3);
        if (canonical(x) == canonical(t.data()) && std::find(cs.begin(), cs.end(), c / 3) == cs.end()) {
          cs.push_back(c / 3);
          break;
        }
      }
    w.remove_slots(cs);
  }
  if (!ok) {
    ++w.reasons[8];
    w.add(fine_raw);
    m.cnext[vL] = v;
    m.cnext[v] = vR;
    return false;
  }
  if (w.accumulate)
    for (const Tri& t : coarse)
      for (int k = 0; k < 3; ++k) w.acc[t[k]] = std::max(w.acc[t[k]], err);
  if (w.measure) {
    std::vector<uint32_t> to{vL, vR};
    to.insert(to.end(), pp.begin(), pp.end());
    to.insert(to.end(), pn.begin(), pn.end());
    w.hand_over(v, to);
  }
  op->vL = vL;
  op->v = v;
  op->vR = vR;
  op->n_prev = (uint32_t)pp.size();
  op->n_next = (uint32_t)pn.size();
  op->dent = dent;
  return true;
}

// Encoder-side walk of the band between A and B, the same walk inter_apply makes: the chords
// chi_0, chi_1, ... in order. Returns false if the band is not a closed strip.
bool band_chords(DynMesh& m, uint32_t s, uint32_t lc, std::vector<std::pair<uint32_t, uint32_t>>& chords) {
  chords.clear();
  const uint32_t s2 = m.cnext[s];
  uint32_t t1 = kNone, b0 = kNone, found = 0;
  for (uint32_t c = m.vfirst[s]; c != kNone; c = m.corner_next[c]) {
    const uint32_t* tv = m.tri + 3 * (size_t)(c / 3);
    if (!tri_has(tv, s2)) continue;
    uint32_t z = tri_third(tv, s, s2);
    if (m.layer[z] > lc) { ++found; t1 = c / 3; b0 = z; }
  }
  if (found != 1) return false;
  const uint32_t la = m.layer[s], lb = m.layer[b0];
  uint32_t cx = s, cy = b0, slot = t1, nx = s2, ny = b0;
  chords.push_back({cx, cy});
  for (size_t i = 1; i < 2 * (size_t)m.vcap + 2; ++i) {
    if (nx == s && ny == b0) return true;
    chords.push_back({nx, ny});
    uint32_t t, z;
    if (dm_edge_others(m, nx, ny, slot, &t, &z) != 1) return false;
    cx = nx;
    cy = ny;
    slot = t;
    if (m.layer[z] == la) nx = z;
    else if (m.layer[z] == lb) ny = z;
    else return false;
  }
  return false;
}

struct ContourState {
  std::vector<uint32_t> start;  // by rank
  std::vector<uint8_t> closed, removed, touched;
  std::vector<uint32_t> crank;  // per vertex
};

std::vector<uint32_t> contour_vertices(const Work& w, uint32_t s) {
  std::vector<uint32_t> seq;
  uint32_t u = s;
  do { seq.push_back(u); u = w.m.cnext[u]; } while (u != kNone && u != s && seq.size() <= w.m.vcap);
  return seq;
}

// Removes the closed contour of rank cr if it sits in a tube between two closed contours.
// The vertices of the contour of rank r now (tracing only).
size_t len_of(const Work& w, const ContourState& cs, uint32_t r) { return contour_vertices(w, cs.start[r]).size(); }

bool try_remove_contour(Work& w, ContourState& cs, uint32_t cr, InterOp* op) {
  DynMesh& m = w.m;
  const uint32_t s = cs.start[cr];
  std::vector<uint32_t> c = contour_vertices(w, s);
  const size_t n = c.size();
  if (!cs.closed[cr]) return w.inter_reject(kRejOpen, n);
  if (n < 3 || m.cnext[c.back()] != s) return w.inter_reject(kRejOther, n);
  const uint32_t lc = m.layer[s];
  std::vector<std::vector<uint32_t>> pp(n), pn(n);
  uint32_t ar = kNone, br = kNone;
  for (size_t j = 0; j < n; ++j) {
    int sp = 1, sn = 1;
    if (!star_sides(w, c[j], c[(j + n - 1) % n], c[(j + 1) % n], pp[j], sp, pn[j], sn)) return w.inter_reject(kRejStar, n);
    if (pp[j].empty() || pn[j].empty()) return w.inter_reject(kRejStar, n);
    // A side's vertex in c's own layer: c itself (a chord) or another contour of the layer.
    auto same_layer = [&](uint32_t x) { return w.inter_reject(cs.crank[x] == cr ? kRejChord : kRejSameLayer, n); };
    auto cap = [&](uint32_t r) { return cs.closed[r] && len_of(w, cs, r) == 3; };
    for (uint32_t x : pp[j]) {
      if (ar == kNone) ar = cs.crank[x];
      if (m.layer[x] == lc) return same_layer(x);
      if (m.layer[x] > lc) return w.inter_reject(kRejOther, n);
      if (cs.crank[x] != ar) return w.inter_reject(kRejTwoBelow, n);
    }
    for (uint32_t x : pn[j]) {
      if (br == kNone) br = cs.crank[x];
      if (m.layer[x] == lc) return same_layer(x);
      if (m.layer[x] < lc) return w.inter_reject(kRejOther, n);
      if (cs.crank[x] != br)
        return w.inter_reject(w.itrace && (cap(br) || cap(cs.crank[x])) ? kRejTwoAboveCap : kRejTwoAbove, n);
    }
  }
  if (ar == br || !cs.closed[ar]) return w.inter_reject(kRejOther, n);
  if (cs.touched[ar] || cs.touched[br]) return w.inter_reject(kRejTouched, n);
  const uint32_t la = m.layer[cs.start[ar]], lb = m.layer[cs.start[br]];
  // A's upper side and B's lower side are c alone. B is closed, or a single vertex (a cap:
  // the band becomes a fan).
  std::vector<uint32_t> av = contour_vertices(w, cs.start[ar]), bv = contour_vertices(w, cs.start[br]);
  if (!cs.closed[br] && bv.size() != 1) return w.inter_reject(kRejOther, n);
  const size_t b_edges = cs.closed[br] ? bv.size() : 0;
  for (uint32_t a : av)
    for (uint32_t cc = m.vfirst[a]; cc != kNone; cc = m.corner_next[cc])
      for (int j = 0; j < 3; ++j) {
        uint32_t x = m.tri[3 * (cc / 3) + j];
        if (m.layer[x] > la && cs.crank[x] != cr) return w.inter_reject(kRejOther, n);
      }
  for (uint32_t b : bv)
    for (uint32_t cc = m.vfirst[b]; cc != kNone; cc = m.corner_next[cc])
      for (int j = 0; j < 3; ++j) {
        uint32_t x = m.tri[3 * (cc / 3) + j];
        if (m.layer[x] < lb && cs.crank[x] != cr) return w.inter_reject(kRejOther, n);
      }
  // Band direction: A's. Does c run with it?
  int aligned = -1;
  for (size_t j = 0; j < n && aligned < 0; ++j)
    if (pp[j].size() >= 2) {
      if (m.cnext[pp[j][0]] == pp[j][1]) aligned = 1;
      else if (m.cnext[pp[j][1]] == pp[j][0]) aligned = 0;
      else return w.inter_reject(kRejOther, n);
    }
  if (aligned < 0) return w.inter_reject(kRejOther, n);
  std::vector<size_t> order(n);
  for (size_t j = 0; j < n; ++j) order[j] = aligned ? j : n - 1 - j;
  if (!aligned)
    for (size_t j = 0; j < n; ++j) {
      std::reverse(pp[j].begin(), pp[j].end());
      std::reverse(pn[j].begin(), pn[j].end());
    }
  // Winding of the band, from a fine triangle (c_j, a, a').
  int sigma = -1;
  for (size_t j = 0; j < n && sigma < 0; ++j)
    if (pp[j].size() >= 2)
      for (uint32_t cc = m.vfirst[c[j]]; cc != kNone; cc = m.corner_next[cc]) {
        const uint32_t* t = m.tri + 3 * (size_t)(cc / 3);
        if (tri_has(t, pp[j][0]) && tri_has(t, pp[j][1])) { sigma = tri_wound(t, pp[j][0], pp[j][1]); break; }
      }
  if (sigma < 0) return w.inter_reject(kRejOther, n);
  // Coarse band: each gap (in band order) triangulated as a strip, shorter diagonal first.
  auto dist2 = [&](uint32_t x, uint32_t y) {
    int64_t d = 0;
    for (int k = 0; k < 3; ++k) {
      int64_t e = (int64_t)m.q[3 * (size_t)x + k] - m.q[3 * (size_t)y + k];
      d += e * e;
    }
    return d;
  };
  std::vector<Tri> coarse;
  for (size_t oj = 0; oj < n; ++oj) {
    const auto& P = pp[order[oj]];
    const auto& Q = pn[order[oj]];
    size_t i = 0, k = 0;
    while (i + 1 < P.size() || k + 1 < Q.size()) {
      bool adv_a;
      if (i + 1 >= P.size()) adv_a = false;
      else if (k + 1 >= Q.size()) adv_a = true;
      else adv_a = dist2(P[i + 1], Q[k]) <= dist2(P[i], Q[k + 1]);
      if (adv_a) {
        coarse.push_back(sigma ? Tri{P[i], P[i + 1], Q[k]} : Tri{P[i + 1], P[i], Q[k]});
        ++i;
      } else {
        coarse.push_back(sigma ? Tri{P[i], Q[k + 1], Q[k]} : Tri{P[i], Q[k], Q[k + 1]});
        ++k;
      }
    }
  }
  if (coarse.size() != av.size() + b_edges) return w.inter_reject(kRejOther, n);
  // Chords between gaps must be new edges.
  for (size_t oj = 0; oj < n; ++oj)
    if (w.edge_exists(pp[order[oj]][0], pn[order[oj]][0])) return w.inter_reject(kRejOther, n);
  // The fine star of c, to compare.
  std::vector<uint32_t> fine_slots;
  for (uint32_t v : c)
    for (uint32_t s2 : w.star(v)) fine_slots.push_back(s2);
  std::sort(fine_slots.begin(), fine_slots.end());
  fine_slots.erase(std::unique(fine_slots.begin(), fine_slots.end()), fine_slots.end());
  std::vector<Tri> fine_raw, fine;
  for (uint32_t t : fine_slots) {
    fine_raw.push_back({m.tri[3 * t], m.tri[3 * t + 1], m.tri[3 * t + 2]});
    fine.push_back(canonical(m.tri + 3 * (size_t)t));
  }
  std::sort(fine.begin(), fine.end());
  std::vector<uint32_t> fine_cnext(n);
  for (size_t j = 0; j < n; ++j) fine_cnext[j] = m.cnext[c[j]];
  // Decimate.
  w.remove_slots(fine_slots);
  w.add(coarse);
  auto restore = [&]() {
    std::vector<uint32_t> drop;
    for (uint32_t v : c)
      for (uint32_t s2 : w.star(v)) drop.push_back(s2);
    // Remove whatever now stands where the coarse band was, then the fine triangles return.
    std::vector<Tri> cs2 = coarse;
    for (const Tri& t : cs2)
      for (uint32_t cc = m.vfirst[t[0]]; cc != kNone; cc = m.corner_next[cc])
        if (canonical(m.tri + 3 * (size_t)(cc / 3)) == canonical(t.data())) { drop.push_back(cc / 3); break; }
    w.remove_slots(drop);
    w.add(fine_raw);
    for (size_t j = 0; j < n; ++j) m.cnext[c[j]] = fine_cnext[j];
    for (uint32_t v : c) m.layer[v] = lc;
  };
  // The detail, as the decoder will read the band.
  std::vector<std::pair<uint32_t, uint32_t>> chords;
  if (!band_chords(m, cs.start[ar], lc, chords)) { restore(); return w.inter_reject(kRejOther, n); }
  std::vector<std::pair<uint32_t, uint32_t>> cons;  // (chord index, vertex of the gap after it)
  for (size_t oj = 0; oj < n; ++oj) {
    const size_t j = order[oj];
    std::pair<uint32_t, uint32_t> ch{pp[j][0], pn[j][0]};
    auto it = std::find(chords.begin(), chords.end(), ch);
    if (it == chords.end()) { restore(); return w.inter_reject(kRejOther, n); }
    cons.push_back({(uint32_t)(it - chords.begin()), c[j]});
  }
  std::sort(cons.begin(), cons.end());
  op->ids.clear();
  op->run.clear();
  for (size_t j = 0; j < n; ++j) {
    op->ids.push_back(cons[j].second);
    if (j + 1 < n) op->run.push_back(cons[j + 1].first - cons[j].first);
  }
  op->first = cons[0].first;
  op->start_gap = (uint32_t)(std::find(op->ids.begin(), op->ids.end(), s) - op->ids.begin());
  op->reversed = m.cnext[op->ids[0]] == op->ids[1] ? 0 : 1;
  op->layer = lc;
  op->a_layer = la;
  op->c_rank = cr;
  op->a_rank = ar;
  op->a_len = (uint32_t)av.size();
  op->b_len = (uint32_t)bv.size();
  // Verify with the decoder's own refinement.
  for (uint32_t v : c) m.vfirst[v] = kNone;
  InterDetail d{cs.start[ar], (uint32_t)n, op->first, op->run.data(), lc, op->reversed};
  strata_status st = inter_apply(m, d, op->ids.data());
  bool ok = st == STRATA_OK;
  if (ok) {
    std::vector<uint32_t> now;
    for (uint32_t v : c)
      for (uint32_t s2 : w.star(v)) now.push_back(s2);
    std::sort(now.begin(), now.end());
    now.erase(std::unique(now.begin(), now.end()), now.end());
    std::vector<Tri> got;
    for (uint32_t t : now) got.push_back(canonical(m.tri + 3 * (size_t)t));
    std::sort(got.begin(), got.end());
    ok = got == fine;
    for (size_t j = 0; j < n && ok; ++j) ok = m.cnext[c[j]] == fine_cnext[j];
    // Back to the coarse state (or, below, to the fine one).
    w.remove_slots(now);
    w.add(coarse);
  }
  if (!ok) {
    ++w.reasons[8];
    restore();
    return w.inter_reject(kRejOther, n);
  }
  cs.removed[cr] = 1;
  cs.touched[ar] = cs.touched[br] = 1;
  if (w.measure)
    for (size_t j = 0; j < n; ++j) {
      std::vector<uint32_t> to = pp[j];
      to.insert(to.end(), pn[j].begin(), pn[j].end());
      w.hand_over(c[j], to);
    }
  return true;
}

}  // namespace

SimplifyResult simplify_intra(const Layering& L, const std::vector<uint32_t>& tris, const SimplifyOptions& opt,
                              const std::vector<uint16_t>& q) {
  const uint32_t V = (uint32_t)L.old_of_new.size();
  SimplifyResult r;
  Work w;
  w.reasons = r.reject_reasons;
  w.layer.assign(V, 0);
  w.cnext.assign(V, kNone);
  ContourState cs;
  cs.crank.assign(V, kNone);
  r.contour_starts.assign(L.contour_count, kNone);
  cs.closed.assign(L.contour_count, 0);
  for (const auto& comp : L.components)
    for (const Layer& lay : comp.layers)
      for (const Contour& c : lay.contours) {
        r.contour_starts[c.rank] = c.first;
        cs.closed[c.rank] = c.closed;
        for (uint32_t j = 0; j < c.length; ++j) {
          w.layer[c.first + j] = c.layer_id;
          cs.crank[c.first + j] = c.rank;
        }
        for (uint32_t j = 0; j + 1 < c.length; ++j) w.cnext[c.first + j] = c.first + j + 1;
        if (c.closed) w.cnext[c.first + c.length - 1] = c.first;
      }
  w.q = q;
  w.init(V, (uint32_t)(tris.size() / 3), V, tris);
  cs.start = r.contour_starts;
  cs.removed.assign(L.contour_count, 0);
  r.removed.assign(V, 0);
  std::vector<uint32_t> len(r.contour_starts.size());
  for (size_t i = 0; i < len.size(); ++i) len[i] = (uint32_t)contour_vertices(w, r.contour_starts[i]).size();
  uint32_t alive = V;
  std::vector<uint32_t> seq;
  std::vector<uint8_t> gone_now(V, 0);
  // Nothing to measure without a cap or a per-round threshold.
  w.measure = w.guard = opt.error_driven && (opt.error_cap > 0 || opt.error_quantile < 1);
  if (w.measure) w.rep.assign(V, {});
  w.accumulate = opt.error_accumulate && w.measure;
  if (w.accumulate) w.acc.assign(V, 0.0);
  double tau = 0, cap = 1e299;
  if (opt.error_cap > 0) {
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (uint32_t v = 0; v < V; ++v)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], (double)q[3 * (size_t)v + k]);
        hi[k] = std::max(hi[k], (double)q[3 * (size_t)v + k]);
      }
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    cap = std::max(0.5, opt.error_cap * std::sqrt(d2));
  }
  std::vector<double> errs;
  static const bool trace_inter = std::getenv("STRATA_TRACE_SIMPLIFY") != nullptr;
  for (int round = 0; round < opt.max_rounds; ++round) {
    if (alive <= opt.stop_vertices) break;
    Round rd;
    static const bool trace_errors = std::getenv("STRATA_TRACE_ERRORS") != nullptr;
    if (w.guard && opt.error_quantile >= 1 && !trace_errors) {
      w.tau = cap;  // no per-round threshold: the cap alone
    } else if (w.guard) {
      // This round's threshold: the error_quantile of its candidates' errors, never below the
      // last round's, so that the finer levels are the ones that removed the smaller errors.
      errs.clear();
      for (size_t ci = 0; ci < r.contour_starts.size(); ++ci) {
        if (cs.removed[ci]) continue;
        const uint32_t s = r.contour_starts[ci];
        seq = contour_vertices(w, s);
        const bool closed = w.m.cnext[seq.back()] == s && seq.size() >= 3;
        if (seq.size() < (closed ? 4u : 3u) || len[ci] <= (closed ? 3u : 2u)) continue;
        for (size_t i = seq.size() - (closed ? 1 : 2); i >= 1; --i) {
          const double e = candidate_error(w, seq[i - 1], seq[i], (i + 1 < seq.size()) ? seq[i + 1] : s);
          if (e < kInf) errs.push_back(e);
        }
      }
      if (errs.empty() || opt.error_quantile >= 1) {
        tau = 1e299;  // no per-round threshold
      } else {
        const size_t k = std::min(errs.size() - 1, (size_t)(opt.error_quantile * (double)errs.size()));
        std::nth_element(errs.begin(), errs.begin() + k, errs.end());
        tau = std::max(tau, errs[k]);
      }
      w.tau = std::min(tau, cap);
      if (trace_errors && !errs.empty()) {
        std::sort(errs.begin(), errs.end());
        std::fprintf(stderr, "round %d: %zu candidates, error / cap at 10/50/90/99%%: %.3g %.3g %.3g %.3g\n", round,
                     errs.size(), errs[errs.size() / 10] / cap, errs[errs.size() / 2] / cap, errs[errs.size() * 9 / 10] / cap,
                     errs[errs.size() * 99 / 100] / cap);
      }
    }
    // Reverse traversal order, so the decoder refines in traversal order.
    for (size_t ci = r.contour_starts.size(); ci-- > 0;) {
      if (cs.removed[ci]) continue;
      const uint32_t s = r.contour_starts[ci];
      seq = contour_vertices(w, s);
      const bool closed = w.m.cnext[seq.back()] == s && seq.size() >= 3;
      if (seq.size() < (closed ? 4u : 3u)) continue;
      // Candidates: not the start, not the end of an open contour, no removed successor.
      for (size_t i = seq.size() - (closed ? 1 : 2); i >= 1; --i) {
        if (len[ci] <= (closed ? 3u : 2u)) break;  // a closed contour keeps 3 vertices, an open one its ends
        if (alive <= opt.stop_vertices) break;
        const uint32_t v = seq[i], vL = seq[i - 1], vR = (i + 1 < seq.size()) ? seq[i + 1] : s;
        if (gone_now[vR]) continue;
        IntraOp op;
        if (try_decimate(w, vL, v, vR, &op)) {
          rd.intra.push_back(op);
          gone_now[v] = 1;
          r.removed[v] = 1;
          len[ci]--;
          --alive;
        } else {
          ++r.rejected;
        }
      }
    }
    for (const IntraOp& op : rd.intra) gone_now[op.v] = 0;
    if (w.guard && (cap >= 1e299 || alive <= opt.uncap_vertices) && rd.intra.size() < opt.min_gain * alive) {
      // The rounds stall under the threshold (and no cap, or few vertices are left: not worth
      // a contraction phase): from here on the paper's rules alone, to the same base.
      w.guard = false;
      if (!rd.intra.empty()) {
        std::reverse(rd.intra.begin(), rd.intra.end());
        r.rounds.push_back(std::move(rd));
      }
      continue;
    }
    if (opt.inter) {
      // After every intra-layer round, remove whole contours (one inter-layer round), then go
      // on; the rounds end when neither removes anything. Interleaved, the layers thin out
      // with the contours, so the coarse levels' triangles stay closer to isotropic (waiting
      // for the intra-layer rounds to stall left a stack of 3-vertex rings: on the corpus,
      // interleaving lowers the error of the 4 to 8 bits per triangle prefixes, camel 6e-3 to
      // 2e-3 at 4, and the streams 0.6% (median)).
      const bool stalled = rd.intra.size() < opt.min_gain * alive;
      cs.touched.assign(L.contour_count, 0);
      Round ir;
      ir.inter = true;
      InterTrace trace;
      if (trace_inter) w.itrace = &trace;
      for (size_t ci = r.contour_starts.size(); ci-- > 0;) {
        if (cs.removed[ci] || cs.touched[ci] || len[ci] < 3 || alive <= opt.stop_vertices) continue;
        ++trace.candidates;
        InterOp op;
        if (try_remove_contour(w, cs, (uint32_t)ci, &op)) {
          ++trace.removed;
          for (uint32_t v : op.ids) r.removed[v] = 1;
          alive -= (uint32_t)op.ids.size();
          ir.ops.push_back(std::move(op));
        }
      }
      if (!rd.intra.empty()) {
        std::reverse(rd.intra.begin(), rd.intra.end());
        r.rounds.push_back(std::move(rd));
      }
      w.itrace = nullptr;
      if (trace_inter) {
        static const char* const kName[kRejKinds] = {"open", "star", "chord", "same layer", "two below", "two above",
                                                     "two above, one a 3-cap", "touched", "other"};
        std::fprintf(stderr, "inter round after intra round %d: %zu of %zu contours removed; refused (contours of 3 / 4-9 / 10-29 / 30+ vertices):",
                     round, trace.removed, trace.candidates);
        for (int k = 0; k < kRejKinds; ++k) {
          const size_t* x = trace.why[k];
          if (x[0] + x[1] + x[2] + x[3])
            std::fprintf(stderr, " %s %zu/%zu/%zu/%zu;", kName[k], x[0], x[1], x[2], x[3]);
        }
        std::fprintf(stderr, "\n");
      }
      if (ir.ops.empty() && !stalled) continue;
      if (ir.ops.empty()) {
        if (w.guard && alive <= opt.uncap_vertices) {
          // Stalled under the cap with few vertices left: not worth a contraction phase.
          w.guard = false;
          continue;
        }
        break;
      }
      std::reverse(ir.ops.begin(), ir.ops.end());
      r.rounds.push_back(std::move(ir));
      continue;
    }
    if (rd.intra.empty()) break;
    std::reverse(rd.intra.begin(), rd.intra.end());
    r.rounds.push_back(std::move(rd));
    if (!opt.inter && r.rounds.back().intra.size() < opt.min_gain * alive) break;
  }
  if (std::getenv("STRATA_TRACE_SIMPLIFY")) {
    std::fprintf(stderr, "rounds (finest first):");
    for (const Round& x : r.rounds) std::fprintf(stderr, " %s%zu", x.inter ? "I" : "", x.removed());
    std::fprintf(stderr, "\n");
  }
  r.tris.assign(w.tri.begin(), w.tri.begin() + 3 * (size_t)w.m.tcount);
  r.cnext = w.cnext;
  r.layer_id = w.layer;
  r.contour_removed = cs.removed;
  return r;
}

}  // namespace strata
