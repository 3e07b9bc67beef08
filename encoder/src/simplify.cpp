#include "simplify.hpp"

#include <algorithm>
#include <array>

#include "refine.h"

namespace strata {

namespace {

#define REJECT(k) do { ++w.reasons[k]; return false; } while (0)

using Tri = std::array<uint32_t, 3>;

Tri canonical(const uint32_t* t) {
  int j = (t[1] < t[0] && t[1] < t[2]) ? 1 : (t[2] < t[0] && t[2] < t[1]) ? 2 : 0;
  return {t[j], t[(j + 1) % 3], t[(j + 2) % 3]};
}

struct Work {
  DynMesh m{};
  size_t* reasons = nullptr;  // SimplifyResult::reject_reasons
  std::vector<uint32_t> tri, corner_next, vfirst, layer, cnext;
  std::vector<uint16_t> q;

  void init(uint32_t V, const std::vector<uint32_t>& tris) {
    uint32_t T = (uint32_t)(tris.size() / 3);
    tri = tris;
    corner_next.assign(3 * (size_t)T, kNone);
    vfirst.assign(V, kNone);
    q.assign(3 * (size_t)V, 0);
    m.vcap = V;
    m.tcap = T;
    m.vcount = V;
    m.tcount = T;
    m.tri = tri.data();
    m.corner_next = corner_next.data();
    m.vfirst = vfirst.data();
    m.q = q.data();
    m.layer = layer.data();
    m.cnext = cnext.data();
    m.work = 0;
    m.work_limit = UINT64_MAX;
    dm_relink_all(m);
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
bool star_sides(Work& w, uint32_t v, uint32_t vL, uint32_t vR, std::vector<uint32_t>& pp, int& sp,
                std::vector<uint32_t>& pn, int& sn) {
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
  pp.clear();
  pn.clear();
  size_t used = 0;
  for (uint32_t i = 0; i < n; ++i) {
    std::vector<uint32_t> arc;
    int sigma = 1;
    if (!walk_arc(w, v, vL, vR, ts[i], zs[i], arc, sigma)) return false;
    bool lower = false, upper = false;
    for (uint32_t x : arc) {
      lower |= m.layer[x] < L;
      upper |= m.layer[x] > L;
    }
    if (lower == upper) return false;  // both layers, or neither
    const uint32_t pm = arc[(arc.size() + 1) / 2 - 1];
    if (m.layer[pm] == L) return false;
    auto& dst = lower ? pp : pn;
    if (!dst.empty()) return false;  // two arcs on the same side
    dst = arc;
    (lower ? sp : sn) = sigma;
    used += arc.size() + 1;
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

bool try_decimate(Work& w, uint32_t vL, uint32_t v, uint32_t vR, IntraOp* op) {
  DynMesh& m = w.m;
  const uint32_t L = m.layer[v];
  if (m.layer[vL] != L || m.layer[vR] != L) REJECT(0);
  if (w.edge_exists(vL, vR)) REJECT(1);
  std::vector<uint32_t> pp, pn;
  int sp = 1, sn = 1;
  if (!star_sides(w, v, vL, vR, pp, sp, pn, sn)) REJECT(2);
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

  // Decimate, then rebuild with the shared refinement and compare.
  w.remove_slots(st);
  w.add(coarse);
  m.cnext[vL] = vR;
  strata_status s = intra_apply(m, vL, v, (uint32_t)pp.size(), (uint32_t)pn.size());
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
  op->vL = vL;
  op->v = v;
  op->vR = vR;
  op->n_prev = (uint32_t)pp.size();
  op->n_next = (uint32_t)pn.size();
  return true;
}

}  // namespace

SimplifyResult simplify_intra(const Layering& L, const std::vector<uint32_t>& tris, const SimplifyOptions& opt) {
  const uint32_t V = (uint32_t)L.old_of_new.size();
  SimplifyResult r;
  Work w;
  w.reasons = r.reject_reasons;
  w.layer.assign(V, 0);
  w.cnext.assign(V, kNone);
  uint32_t layer_base = 0;
  for (const auto& comp : L.components) {
    for (size_t k = 0; k < comp.layers.size(); ++k) {
      const Layer& lay = comp.layers[k];
      for (uint32_t x = lay.first; x < lay.first + lay.count; ++x) w.layer[x] = layer_base + (uint32_t)k;
      for (const Contour& c : lay.contours) {
        r.contour_starts.push_back(c.first);
        for (uint32_t j = 0; j + 1 < c.length; ++j) w.cnext[c.first + j] = c.first + j + 1;
        if (c.closed) w.cnext[c.first + c.length - 1] = c.first;
      }
    }
    layer_base += (uint32_t)comp.layers.size() + 1;  // a gap: layers of two components never touch
  }
  w.init(V, tris);
  r.removed.assign(V, 0);
  std::vector<uint32_t> len(r.contour_starts.size());
  for (size_t i = 0; i < len.size(); ++i) {
    uint32_t n = 0, u = r.contour_starts[i];
    do { ++n; u = w.cnext[u]; } while (u != kNone && u != r.contour_starts[i]);
    len[i] = n;
  }
  uint32_t alive = V;
  std::vector<uint32_t> seq;
  std::vector<uint8_t> gone_now(V, 0);
  for (int round = 0; round < opt.max_rounds; ++round) {
    std::vector<IntraOp> ops;
    // Reverse traversal order, so the decoder refines in traversal order.
    for (size_t ci = r.contour_starts.size(); ci-- > 0;) {
      const uint32_t s = r.contour_starts[ci];
      seq.clear();
      uint32_t u = s;
      do { seq.push_back(u); u = w.cnext[u]; } while (u != kNone && u != s);
      const bool closed = u == s && seq.size() >= 3;
      if (seq.size() < 4) continue;
      // Candidates: not the start, not the end of an open contour, no removed successor.
      for (size_t i = seq.size() - (closed ? 1 : 2); i >= 1; --i) {
        if (len[ci] <= 3) break;
        const uint32_t v = seq[i], vL = seq[i - 1], vR = (i + 1 < seq.size()) ? seq[i + 1] : s;
        if (gone_now[vR]) continue;
        IntraOp op;
        if (try_decimate(w, vL, v, vR, &op)) {
          ops.push_back(op);
          gone_now[v] = 1;
          r.removed[v] = 1;
          len[ci]--;
          --alive;
        } else {
          ++r.rejected;
        }
      }
    }
    for (const IntraOp& op : ops) gone_now[op.v] = 0;
    if (ops.empty()) break;
    // Stored in the decoder's order.
    std::reverse(ops.begin(), ops.end());
    r.rounds.push_back(std::move(ops));
    if (r.rounds.back().size() < opt.min_gain * alive) break;
  }
  r.tris.assign(w.tri.begin(), w.tri.begin() + 3 * (size_t)w.m.tcount);
  r.cnext = w.cnext;
  r.layer_id = w.layer;
  return r;
}

}  // namespace strata
