// The encoder: preparation (drop what cannot be coded, and say so), quantization,
// layering, connectivity and geometry coding, stream assembly and verification with the
// real decoder.
#include "strata/encoder.hpp"

#include <algorithm>
#include <array>
#include <string>
#include <cmath>
#include <cstdlib>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <unordered_map>

#include "format.h"
#include "geom.h"
#include "layering.hpp"
#include "levels.h"
#include "contract.h"
#include "attributes.hpp"
#include "byteform.hpp"
#include "contract.hpp"
#include "mesh_store.hpp"
#include "simplify.hpp"
#include "strata/decoder.h"
#if STRATA_HAVE_ZSTD
#include <zstd.h>
#else
#define STRATA_HAVE_ZSTD 0
#endif

namespace strata {
uint64_t nominal_workspace_bytes(const Header& h);  // decoder/src/decoder.cpp

namespace {

struct Item {
  uint32_t apex;
  int flip;
  bool operator<(const Item& o) const { return apex != o.apex ? apex < o.apex : flip < o.flip; }
};

// Answers the traversal's questions from the layered mesh.
struct MeshOracle {
  const Layering* L;
  std::unordered_map<uint64_t, std::vector<Item>> edge_items[2];
  std::unordered_map<uint32_t, std::vector<std::array<uint32_t, 3>>> loose;  // by layer's first vertex

  static uint64_t key(uint32_t u, uint32_t v) { return ((uint64_t)u << 32) | v; }
  uint32_t n_components() { return (uint32_t)L->components.size(); }
  uint32_t n_layers(uint32_t c) { return (uint32_t)L->components[c].layers.size(); }
  uint32_t n_contours(uint32_t c, uint32_t k) { return (uint32_t)L->components[c].layers[k].contours.size(); }
  void contour_ids(uint32_t c, uint32_t k, uint32_t i, uint32_t* rank, uint32_t* lid) {
    const Contour& ct = L->components[c].layers[k].contours[i];
    *rank = ct.rank;
    *lid = ct.layer_id;
  }
  void contour(uint32_t c, uint32_t k, uint32_t i, uint32_t* len, int* closed) {
    const Contour& ct = L->components[c].layers[k].contours[i];
    *len = ct.length;
    *closed = ct.closed;
  }
  const std::vector<Item>* find(int pass, uint32_t u, uint32_t v) {
    auto it = edge_items[pass].find(key(u, v));
    return it == edge_items[pass].end() ? nullptr : &it->second;
  }
  uint32_t count(int pass, uint32_t u, uint32_t v) {
    auto* p = find(pass, u, v);
    return p ? (uint32_t)p->size() : 0;
  }
  void item(int pass, uint32_t u, uint32_t v, uint32_t i, uint32_t* apex, int* flip) {
    const Item& it = (*find(pass, u, v))[i];
    *apex = it.apex;
    *flip = it.flip;
  }
  std::vector<std::vector<uint32_t>> extras;  // per vertex x: y > x, sorted
  std::unordered_map<uint64_t, std::vector<Item>> kkk;
  uint32_t extra_count(uint32_t x) { return (uint32_t)extras[x].size(); }
  uint32_t extra_item(uint32_t x, uint32_t i) { return extras[x][i]; }
  uint32_t kkk_count(uint32_t x, uint32_t y) {
    auto it = kkk.find(key(x, y));
    return it == kkk.end() ? 0 : (uint32_t)it->second.size();
  }
  void kkk_item(uint32_t x, uint32_t y, uint32_t j, uint32_t* z, int* flip) {
    const Item& it = kkk[key(x, y)][j];
    *z = it.apex;
    *flip = it.flip;
  }
  uint32_t loose_count(uint32_t layer_first) {
    auto it = loose.find(layer_first);
    return it == loose.end() ? 0 : (uint32_t)it->second.size();
  }
  void loose_item(uint32_t layer_first, uint32_t i, uint32_t* a, uint32_t* b, uint32_t* c) {
    const auto& t = loose[layer_first][i];
    *a = t[0];
    *b = t[1];
    *c = t[2];
  }
};

// The contour edge joining x and y, in contour direction, or false.
bool contour_edge(const Layering& L, uint32_t x, uint32_t y, uint32_t* u, uint32_t* v) {
  uint32_t lo = std::min(x, y), hi = std::max(x, y);
  if (hi == lo + 1 && (L.vflag[lo] & kVfNext)) { *u = lo; *v = hi; return true; }
  if ((L.vflag[hi] & kVfClose) && L.contour_start[hi] == lo) { *u = hi; *v = lo; return true; }
  return false;
}

// Is {x, y} an edge inside one layer that is not a contour edge?
bool extra_edge(const MeshOracle& o, uint32_t x, uint32_t y) {
  uint32_t lo = std::min(x, y), hi = std::max(x, y);
  const auto& e = o.extras[lo];
  return std::binary_search(e.begin(), e.end(), hi);
}

// Does the cyclic triangle t have the winding (a, b, c)?
bool same_winding(const uint32_t* t, uint32_t a, uint32_t b) {
  for (int j = 0; j < 3; ++j)
    if (t[j] == a) return t[(j + 1) % 3] == b;
  return false;
}

// Codes one section (fn codes its symbols); *bytes, when given, gets their byte form.
template <class Fn>
std::vector<uint8_t> run_coder(size_t initial_cap, Fn fn, std::vector<uint8_t>* bytes = nullptr) {
  size_t cap = initial_cap;
  while (true) {
    std::vector<uint8_t> buf(cap);
    ConnEncCoder c;
    c.rc.init(buf.data(), buf.size());
    ByteForm form;
    if (bytes) form.attach(c);
    fn(c);
    size_t n = c.rc.finish();
    if (!c.rc.overflow) {
      buf.resize(n);
      if (bytes) *bytes = form.take();
      return buf;
    }
    cap = n + n / 4 + 1024;
  }
}

// Codes a base mesh whose vertices are numbered by its layering L (0..V-1): connectivity and
// geometry sections, the triangles in the order the decoder produces them, and the extra-edge count.
struct BaseCoded {
  std::vector<uint8_t> conn, geom;
  std::vector<uint8_t> conn_b, geom_b;  // their byte forms (the zstd profile)
  std::vector<uint32_t> ctris;
  std::vector<uint8_t> vflag;      // as the decoder's traversal leaves them
  std::vector<uint32_t> layer_id;  // per base vertex, as the decoder's traversal numbers layers
  std::vector<uint32_t> starts;    // per contour rank: its first vertex (kNone: not in the base)
  uint32_t n_extra = 0;
};

// plane: header bit 9 (the geometry section's plane bit) with -1 (try both, keep the smaller)
// or 1 (plane residuals); 0: no bit 9.
BaseCoded code_base(const Layering& L, const std::vector<uint32_t>& nt, const std::vector<uint16_t>& q, int bits,
                    EncodeStats& st, int plane, bool primed) {
  const uint32_t V = (uint32_t)L.old_of_new.size(), T = (uint32_t)(nt.size() / 3);
  // Classify every triangle: A-edge strip, B-edge strip or fan.
  MeshOracle o;
  o.L = &L;
  std::vector<uint32_t> layer_first_of(V);
  for (const auto& comp : L.components)
    for (const auto& lay : comp.layers)
      for (uint32_t x = lay.first; x < lay.first + lay.count; ++x) layer_first_of[x] = lay.first;
  // Non-contour transversal edges.
  o.extras.resize(V);
  size_t n_extra = 0;
  for (uint32_t t = 0; t < T; ++t)
    for (int j = 0; j < 3; ++j) {
      uint32_t x = nt[3 * (size_t)t + j], y = nt[3 * (size_t)t + (j + 1) % 3];
      uint32_t u, v;
      if (L.layer_of[x] != L.layer_of[y] || contour_edge(L, x, y, &u, &v)) continue;
      o.extras[std::min(x, y)].push_back(std::max(x, y));
    }
  for (auto& e : o.extras) {
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
    n_extra += e.size();
  }
  for (uint32_t t = 0; t < T; ++t) {
    const uint32_t* tv = &nt[3 * (size_t)t];
    uint32_t lmin = std::min({L.layer_of[tv[0]], L.layer_of[tv[1]], L.layer_of[tv[2]]});
    int in_low = (L.layer_of[tv[0]] == lmin) + (L.layer_of[tv[1]] == lmin) + (L.layer_of[tv[2]] == lmin);
    bool done = false;
    if (in_low == 2 || in_low == 1) {
      // The two vertices that share a layer, and the apex in the other.
      int apex_j = 0;
      for (int j = 0; j < 3; ++j)
        if ((L.layer_of[tv[j]] == lmin) != (in_low == 2)) apex_j = j;
      uint32_t x = tv[(apex_j + 1) % 3], y = tv[(apex_j + 2) % 3], apex = tv[apex_j];
      uint32_t u, v;
      bool is_contour = contour_edge(L, x, y, &u, &v);
      if (!is_contour) { u = std::min(x, y); v = std::max(x, y); }
      {
        int pass = in_low == 2 ? 0 : 1;
        // Canonical windings: A (u, v, apex), B (v, u, apex).
        bool canonical = pass == 0 ? same_winding(tv, u, v) : same_winding(tv, v, u);
        o.edge_items[pass][MeshOracle::key(u, v)].push_back({apex, canonical ? 0 : 1});
        done = true;
      }
    }
    if (!done && in_low == 3) {
      // Inside one layer: on its smallest non-contour edge, if it has one.
      uint32_t bx = kUnset, by = kUnset, bz = 0;
      for (int j = 0; j < 3; ++j) {
        uint32_t x = std::min(tv[j], tv[(j + 1) % 3]), y = std::max(tv[j], tv[(j + 1) % 3]);
        if (extra_edge(o, x, y) && (x < bx || (x == bx && y < by))) { bx = x; by = y; bz = tv[(j + 2) % 3]; }
      }
      if (bx != kUnset) {
        o.kkk[MeshOracle::key(bx, by)].push_back({bz, same_winding(tv, bx, by) ? 0 : 1});
        done = true;
      }
    }
    if (!done) {
      int mj = 0;
      for (int j = 1; j < 3; ++j)
        if (tv[j] < tv[mj]) mj = j;
      std::array<uint32_t, 3> r = {tv[mj], tv[(mj + 1) % 3], tv[(mj + 2) % 3]};
      o.loose[layer_first_of[r[0]]].push_back(r);
    }
  }
  for (auto& m : o.edge_items)
    for (auto& kv : m) std::sort(kv.second.begin(), kv.second.end());
  for (auto& kv : o.kkk) std::sort(kv.second.begin(), kv.second.end());
  for (auto& kv : o.loose) std::sort(kv.second.begin(), kv.second.end());

  // Connectivity.
  std::vector<uint8_t> vflag(V);
  std::vector<uint32_t> fa(2 * (size_t)V + 1), ctris(3 * (size_t)T);
  ConnWork w{};
  w.vertex_count = V;
  w.triangle_count = T;
  w.vflag = vflag.data();
  w.first_a = fa.data();
  w.last_a = fa.data() + V;
  w.tris = ctris.data();
  std::vector<uint32_t> layer_id(V), starts(L.contour_count, kUnset);
  w.layer_out = layer_id.data();
  w.starts = starts.data();
  w.n_ranks = L.contour_count;
  std::vector<uint32_t> ext_off(V + 1), ext_list(n_extra + 1);
  w.ext_off = ext_off.data();
  w.ext_list = ext_list.data();
  w.ext_cap = (uint32_t)n_extra;
  strata_status cs = STRATA_OK;
  const auto conn_models = std::make_unique<ConnModels>();
  struct Trace { const ConnWork* w; std::vector<std::pair<std::string, double>> acc; } trace{&w, {}};
  bool tracing = std::getenv("STRATA_TRACE_CONN") != nullptr;
  std::vector<uint8_t> conn_b;
  std::vector<uint8_t> conn = run_coder(64 + 2 * (size_t)T + V, [&](ConnEncCoder& c) {
    if (tracing) {
      c.rc.cost_acc = &c.cost;
      c.trace_ctx = &trace;
      c.trace = [](void* ctx, const void* model, double bits) {
        Trace* t = (Trace*)ctx;
        const ConnModels& m = *t->w->models;
        const char* base = (const char*)&m;
        size_t off = (const char*)model - base;
#define STRATA_FIELD(f) {offsetof(ConnModels, f), sizeof(m.f), #f}
        struct F { size_t o, n; const char* name; } fields[] = {
            STRATA_FIELD(components), STRATA_FIELD(layers), STRATA_FIELD(contours), STRATA_FIELD(contour_len),
            STRATA_FIELD(closed), STRATA_FIELD(cnt_one), STRATA_FIELD(cnt_zero), STRATA_FIELD(cnt_more),
            STRATA_FIELD(apex_a), STRATA_FIELD(apex_b), STRATA_FIELD(apex_same), STRATA_FIELD(flip),
            STRATA_FIELD(loose_count), STRATA_FIELD(loose_m), STRATA_FIELD(loose_a), STRATA_FIELD(loose_in_b),
            STRATA_FIELD(loose_b), STRATA_FIELD(ext_zero), STRATA_FIELD(kkk_zero), STRATA_FIELD(ext_more),
            STRATA_FIELD(ext_delta), STRATA_FIELD(kkk_more), STRATA_FIELD(kkk_same), STRATA_FIELD(kkk_apex),
            STRATA_FIELD(kkk_flip)};
#undef STRATA_FIELD
        std::string name = "?";
        for (auto& f : fields)
          if (off >= f.o && off < f.o + f.n) {
            name = f.name;
            if (name == "cnt_one" || name == "cnt_zero" || name == "flip") name += (off - f.o) < f.n / 2 ? "[A]" : "[B]";
          }
        for (auto& kv : t->acc)
          if (kv.first == name) { kv.second += bits; return; }
        t->acc.push_back({name, bits});
      };
    }
    cs = conn_code(c, o, w, *conn_models);
  }, &conn_b);
  if (tracing) {
    double total = 0;
    for (auto& kv : trace.acc) total += kv.second;
    for (auto& kv : trace.acc)
      std::fprintf(stderr, "  %-14s %10.0f bits %6.3f bits/triangle %5.1f%%\n", kv.first.c_str(), kv.second,
                   kv.second / T, 100 * kv.second / total);
  }
  if (cs != STRATA_OK) throw EncodeError(std::string("internal error: connectivity coder: ") + strata_status_name(cs));
  st.components = w.n_components;
  st.layers = w.n_layers;
  st.contours = w.n_contours;
  st.strip_triangles = w.n_strip_tris;
  st.fan_triangles = w.n_fan_tris;

  // Geometry, in the new vertex order, over the triangles exactly as the decoder has them.
  std::vector<uint32_t> off(V + 1), list(3 * (size_t)T);
  build_incidence(ctris.data(), T, V, off.data(), list.data());
  std::vector<uint16_t> qm = q;  // the coder's interface is the decoder's: it takes a mutable array
  std::vector<uint8_t> geom_b, geom;
  // Header bit 16 (primed): the scale the residual models start with, the smallest section's:
  // none, or a mean of 2^(p - 1) grid steps for p around bits - 3 (a contracted base's 20 to
  // 30 vertices: about an eighth of the grid). A base of more than 4,096 vertices (a
  // single-rate stream) is coded once more only, at bits - 3: there the models learn fast
  // and the priming gains a few bytes at most.
  std::vector<uint32_t> primes{0};
  if (primed) {
    const int lo = V > 4096 ? bits - 3 : std::max(1, bits - 6), hi = V > 4096 ? bits - 3 : std::min(15, bits - 1);
    for (int p = lo; p <= hi; ++p) primes.push_back((uint32_t)p);
  }
  const auto geom_models = std::make_unique<GeomModels>();
  for (int want = plane < 0 ? 0 : plane; want <= (plane < 0 ? 1 : plane); ++want)
    for (uint32_t prime : primes) {
      strata_status gs = STRATA_OK;
      std::vector<uint8_t> bytes;
      std::vector<uint8_t> g = run_coder(64 + 6 * (size_t)V, [&](ConnEncCoder& c) {
        gs = geom_code(c, *geom_models, V, ctris.data(), off.data(), list.data(), bits, qm.data(), plane != 0, want, primed, prime);
      }, &bytes);
      if (gs != STRATA_OK) throw EncodeError(std::string("internal error: geometry coder: ") + strata_status_name(gs));
      if (geom.empty() || g.size() < geom.size()) {
        geom = std::move(g);
        geom_b = std::move(bytes);
      }
    }

  BaseCoded b;
  b.conn = std::move(conn);
  b.geom = std::move(geom);
  b.conn_b = std::move(conn_b);
  b.geom_b = std::move(geom_b);
  b.ctris = std::move(ctris);
  b.vflag = std::move(vflag);
  b.layer_id = std::move(layer_id);
  b.starts = std::move(starts);
  b.n_extra = (uint32_t)n_extra;
  return b;
}

// The decoder's mesh, held by the encoder to code the levels with the decoder's own code.
struct LevelMesh : MeshStore {
  LevelState state;  // the decoder keeps the models from level to level: so does its mirror
  std::vector<uint32_t> starts;

  void init(uint32_t V, uint32_t T, uint32_t Vb, const BaseCoded& base, const std::vector<uint16_t>& qb) {
    q.assign(3 * (size_t)V, 0);
    std::copy(qb.begin(), qb.end(), q.begin());
    layer.assign(V, 0);
    std::copy(base.layer_id.begin(), base.layer_id.end(), layer.begin());
    cnext.assign(V, kNone);
    starts = base.starts;
    MeshStore::init(V, T, Vb, base.ctris);
    level_setup(m, base.vflag.data(), Vb);
  }
};

// Answers the level traversal from the simplification's records of one round.
struct LevelOracle {
  const DynMesh* m = nullptr;
  std::vector<uint32_t>* dec_to_fine = nullptr;
  const std::vector<uint16_t>* qf = nullptr;
  std::unordered_map<uint32_t, const IntraOp*> by_vl;  // layering id of vL -> record
  const IntraOp* pending = nullptr;

  int removed_after(uint32_t u, uint32_t* np, uint32_t* nn, int* dent) {
    auto it = by_vl.find((*dec_to_fine)[u]);
    if (it == by_vl.end()) return 0;
    const IntraOp* op = it->second;
    if ((*dec_to_fine)[m->cnext[u]] != op->vR) throw EncodeError("internal error: level order differs from the simplification's");
    *np = op->n_prev;
    *nn = op->n_next;
    *dent = op->dent;
    pending = op;
    return 1;
  }
  void inserted(uint32_t, uint32_t v) { (*dec_to_fine)[v] = pending->v; }
  void position(uint32_t v, uint16_t* q3) {
    for (int k = 0; k < 3; ++k) q3[k] = (*qf)[3 * (size_t)(*dec_to_fine)[v] + k];
  }
};

// Answers the inter-layer level traversal from one round's records.
struct InterOracle {
  const Round* round = nullptr;
  std::vector<uint32_t>* dec_to_fine = nullptr;
  const std::vector<uint16_t>* qf = nullptr;
  uint32_t count() { return (uint32_t)round->ops.size(); }
  void record(uint32_t i, InterRecord* r) {
    const InterOp& op = round->ops[i];
    r->c_rank = op.c_rank;
    r->a_rank = op.a_rank;
    r->n = (uint32_t)op.ids.size();
    r->first = op.first;
    r->start_gap = op.start_gap;
    r->layer_delta = op.layer - op.a_layer - 1;
    r->reversed = op.reversed;
    r->run = op.run.data();
  }
  void inserted(uint32_t i, uint32_t base) {
    const InterOp& op = round->ops[i];
    for (size_t j = 0; j < op.ids.size(); ++j) (*dec_to_fine)[base + j] = op.ids[j];
  }
  void position(uint32_t v, uint16_t* q3) {
    for (int k = 0; k < 3; ++k) q3[k] = (*qf)[3 * (size_t)(*dec_to_fine)[v] + k];
  }
};

// The rounds of one level packet, answered in turn.
struct PacketOracle {
  std::vector<const Round*> rounds_;
  const double* cost = nullptr;     // the connectivity coder's running ideal cost, in bits
  std::vector<double> round_start;  // cost when each round began
  const std::vector<uint16_t>* qf = nullptr;
  LevelOracle intra_o;
  InterOracle inter_o;
  void bind(const DynMesh* m, std::vector<uint32_t>* d2f) {
    intra_o.m = m;
    intra_o.dec_to_fine = d2f;
    intra_o.qf = qf;
    inter_o.dec_to_fine = d2f;
    inter_o.qf = qf;
  }
  uint32_t pred = 0;
  uint32_t rounds() { return (uint32_t)rounds_.size(); }
  uint32_t predictor() { return pred; }
  int select(uint32_t i) {
    const Round* rd = rounds_[i];
    if (cost) round_start.push_back(*cost);
    intra_o.by_vl.clear();
    for (const IntraOp& op : rd->intra) intra_o.by_vl[op.vL] = &op;
    inter_o.round = rd;
    return rd->inter ? 1 : 0;
  }
  LevelOracle& intra() { return intra_o; }
  InterOracle& inter() { return inter_o; }
};

// Splits every intra-layer round that alone grows the mesh by more than `growth` (the fine
// rounds about double it) into parts of consecutive records, in decoder order (contour rank),
// so that each part makes a level of its own (EncodeOptions::level_growth). The refinements
// keep their order: part k is decoded after part k - 1 with nothing in between, so every
// record meets the mesh it met in the unsplit round, and the finest mesh is the same. Parts
// hold at least 64 records. T: the input's triangles; every removal took about two.
void split_large_rounds(SimplifyResult& sr, size_t T, double growth) {
  if (!(growth > 1.0)) return;
  std::vector<Round> out;
  out.reserve(sr.rounds.size());
  size_t tris = T;  // before the round (the finer mesh)
  for (Round& rd : sr.rounds) {
    const size_t removed = rd.removed();
    const size_t coarse = tris > 2 * removed ? tris - 2 * removed : 1;
    size_t parts = 1;
    if (!rd.inter) {
      const double g = (double)tris / (double)coarse;
      parts = (size_t)std::floor(std::log(g) / std::log(growth) + 0.5);
      parts = std::min(parts, rd.intra.size() / 64);
      parts = std::max<size_t>(parts, 1);
    }
    tris = coarse;
    if (parts == 1) {
      out.push_back(std::move(rd));
      continue;
    }
    // Decoder order: part 0 first, so it is the last in the decimation order.
    std::vector<Round> sub(parts);
    const size_t n = rd.intra.size();
    for (size_t j = 0; j < n; ++j) sub[j * parts / n].intra.push_back(rd.intra[j]);
    for (size_t k = parts; k-- > 0;) {
      sub[k].part = true;
      out.push_back(std::move(sub[k]));
    }
  }
  sr.rounds = std::move(out);
}

// ---- The topology non-preserving phase ------------------------------------------------------

// Answers contract_level_code from the contraction records, in the mirror's numbering (e2m:
// encoder id -> mirror index, growing as the expansions bring vertices back), and checks every
// expansion against the star it contracted.
struct ContractOracle {
  std::vector<const ContractOp*> ops;  // decode order
  DynMesh* m = nullptr;
  std::vector<uint32_t>* e2m = nullptr;
  std::vector<uint32_t>* m2e = nullptr;
  std::vector<uint32_t> slots;
  std::multimap<std::array<uint32_t, 2>, uint8_t> t1;
  uint32_t cur_s = kNone;
  // The paper's estimate of each record's connectivity (Section 4): a hole bit; per type I
  // triangle 1 bit (the common vertex is v0) or 2; per type II triangle the index of its
  // other vertex (log2 n) and 3 bits for the edge; per type III triangle an orientation bit;
  // the indices of the survivor and of the isolated vertices (log2 n each), n the vertex count.
  double paper_bits = 0;
  size_t ring_records = 0;  // header bit 14: the records coded as ring records
  size_t star_records = 0;  // header bit 15: of those, the ones over an open fan or a star of several parts
  size_t star_offers = 0;   // header bit 15: records whose survivor's star is such a star (each codes a bit)
  bool sort_batches = false;  // header bit 14: each batch's records by survivor

  uint32_t count() { return (uint32_t)ops.size(); }
  void record(uint32_t i, ContractRecord* r) {
    if (sort_batches && (i == 0 || ops[i]->batch != ops[i - 1]->batch)) {
      // The first record of a batch (or of its part in this level): its records commute, so
      // they go by survivor, in the mirror's numbering (the survivors that were isolated last),
      // for the survivors' gaps (header bit 14).
      size_t j = i;
      while (j < ops.size() && ops[j]->batch == ops[i]->batch) ++j;
      auto key = [&](const ContractOp* op) { return op->s_isolated ? kUnset : (*e2m)[op->s]; };
      std::stable_sort(ops.begin() + i, ops.begin() + j,
                       [&](const ContractOp* a, const ContractOp* b) { return key(a) < key(b); });
    }
    const ContractOp& op = *ops[i];
    r->exists = !op.s_isolated;
    slots.clear();
    cur_s = kNone;
    if (r->exists) {
      cur_s = (*e2m)[op.s];
      if (cur_s == kUnset) throw EncodeError("internal error: a contraction's survivor is not in the mesh");
      r->s = cur_s;
      for (uint32_t cc = m->vfirst[cur_s]; cc != kNone; cc = m->corner_next[cc]) {
        const uint32_t t = cc / 3, j = cc % 3;
        slots.push_back(m->tri[3 * t + (j + 1) % 3]);
        slots.push_back(m->tri[3 * t + (j + 2) % 3]);
      }
    }
    r->hole = op.hole ? 1 : 0;
    r->n3 = (uint32_t)op.t3_orient.size();
    r->t3_orient = op.t3_orient.data();
    r->n_iso = (uint32_t)op.iso.size();
    r->n2 = (uint32_t)op.t2.size();
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r->pos[j][k] = op.pos[j][k];
    r->at = op.at;
    r->iso_pos = op.iso_pos.data();
    t1.clear();
    for (const auto& e : op.t1) t1.insert(e);
    const double lg = std::log2(std::max<double>(2.0, (double)m->vcount));
    paper_bits += 1 + (double)op.t3_orient.size() + lg * (1.0 + (double)op.iso.size()) +
                  (double)op.t2.size() * (lg + 3);
    for (const auto& e : op.t1) paper_bits += e.second == 0 ? 1 : 2;
  }
  void type2(uint32_t i, uint32_t j, uint32_t* cls, uint32_t* idx, uint32_t* e, int* rev) {
    const ContractOp& op = *ops[i];
    const ContractOp::TypeII& t2 = op.t2[j];
    *e = t2.edge;
    *rev = t2.rev;
    auto it = std::find(op.iso.begin(), op.iso.end(), t2.x);
    if (it != op.iso.end()) {
      *cls = 1;
      *idx = (uint32_t)(it - op.iso.begin());
      return;
    }
    const uint32_t mx = (*e2m)[t2.x];
    if (mx == kUnset) throw EncodeError("internal error: a type II vertex is not in the mesh");
    auto st = std::find(slots.begin(), slots.end(), mx);
    if (st != slots.end()) {
      *cls = 0;
      *idx = (uint32_t)(st - slots.begin());
    } else {
      *cls = 2;
      *idx = mx;
    }
  }
  uint32_t type1(uint32_t, uint32_t t) {
    const uint32_t* tv = m->tri + 3 * (size_t)t;
    int j = 0;
    while (j < 3 && tv[j] != cur_s) ++j;
    if (j == 3) throw EncodeError("internal error: type I triangle without its survivor");
    const std::array<uint32_t, 2> key{(*m2e)[tv[(j + 1) % 3]], (*m2e)[tv[(j + 2) % 3]]};
    auto it = t1.find(key);
    if (it == t1.end()) throw EncodeError("internal error: a type I triangle has no record");
    const uint32_t to = it->second;
    t1.erase(it);
    return to;
  }
  // Header bit 14: record i is a ring record when its contraction has exactly the shape one
  // describes: a triangle (no hole, no duplicate, no isolated vertex), three type II triangles
  // wound as the ring's, one per edge of t, their third vertices on the cycle in the order
  // x_a, x_b, x_c, and the cycle's triangles from x_a to x_b going to v1, from x_b to x_c to
  // v2, the rest staying with s. Header bit 15 (star records): the star may be an open fan or
  // have several parts; the three vertices must then be on one part (each once in the star),
  // every other part must go whole to one of s, v1, v2, and when the cut part is a fan one
  // type II triangle may be missing if the fan's empty slot is the last slot of the arc before
  // its cut (the decoder then derives that cut: contract.h).
  bool ring(uint32_t i, const ContractRing& R, uint32_t* cut, uint8_t* to, uint32_t* missing, uint32_t* ka,
            uint32_t* l1, uint32_t* l2) {
    const ContractOp& op = *ops[i];
    const bool general = R.parts > 1 || R.n < R.d;
    star_offers += general;
    if (op.s_isolated || op.hole || !op.t3_orient.empty() || !op.iso.empty() || op.t1.size() != R.n) return false;
    if (op.t2.size() != 3 && op.t2.size() != 2) return false;
    uint32_t g_of[3] = {kNone, kNone, kNone}, P = kNone;
    for (const ContractOp::TypeII& t2 : op.t2) {
      if (!t2.rev || g_of[t2.edge] != kNone) return false;
      const uint32_t mx = (*e2m)[t2.x];
      uint32_t hits = 0;
      for (uint32_t g = 0; g < R.d; ++g)
        if (R.verts[g] == mx) {
          g_of[t2.edge] = g;
          ++hits;
        }
      if (hits != 1) return false;
      const uint32_t p = R.part_of(g_of[t2.edge]);
      if (P != kNone && p != P) return false;
      P = p;
    }
    const uint32_t o = R.part_first[P], d = R.part_slots[P];
    const uint32_t* const verts = R.verts + o;
    const bool fan = R.cyc[o + d - 1] == kNone;
    if (op.t2.size() == 2 && !fan) return false;
    uint32_t k_of[3], miss = 0;
    for (uint32_t e = 0; e < 3; ++e) {
      k_of[e] = g_of[e] - o;
      if (g_of[e] == kNone) {
        miss = e + 1;
        k_of[e] = 0;  // the cut after the empty slot
      }
    }
    const uint32_t a = (k_of[1] + d - k_of[0]) % d, b = (k_of[2] + d - k_of[1]) % d, c = (k_of[0] + d - k_of[2]) % d;
    if (a + b + c != d) return false;
    // What the decoder derives for the missing cut must be these arcs (contract.h).
    if ((miss == 1 && (k_of[0] != 0 || c == 0)) || (miss == 2 && a != d - k_of[0]) ||
        (miss == 3 && (b == 0 || b != d - k_of[0] - a)))
      return false;
    for (uint32_t k = 0; k < d; ++k) {
      if (R.cyc[o + k] == kNone) continue;  // a fan's empty slot
      const std::array<uint32_t, 2> key{(*m2e)[verts[k]], (*m2e)[verts[(k + 1) % d]]};
      auto it = t1.find(key);
      if (it == t1.end() || t1.count(key) != 1) return false;
      const uint32_t off = (k + d - k_of[0]) % d;
      const uint32_t want = off < a ? 1 : off < a + b ? 2 : 0;
      if (it->second != want) return false;
    }
    for (uint32_t p = 0; p < R.parts; ++p) {  // the other parts, each whole
      if (p == P) continue;
      const uint32_t po = R.part_first[p], pd = R.part_slots[p];
      uint32_t w = kNone;
      for (uint32_t k = 0; k < pd; ++k) {
        if (R.cyc[po + k] == kNone) continue;
        const std::array<uint32_t, 2> key{(*m2e)[R.verts[po + k]], (*m2e)[R.verts[po + (k + 1) % pd]]};
        auto it = t1.find(key);
        if (it == t1.end() || t1.count(key) != 1 || (w != kNone && it->second != w)) return false;
        w = it->second;
      }
      to[p] = (uint8_t)w;
    }
    *cut = P;
    *missing = miss;
    *ka = k_of[0];
    *l1 = a;
    *l2 = b;
    t1.clear();
    ++ring_records;
    if (general) ++star_records;
    return true;
  }
  void assign(uint32_t enc, uint32_t mi) {
    (*e2m)[enc] = mi;
    if (m2e->size() <= mi) m2e->resize(mi + 1, kUnset);
    (*m2e)[mi] = enc;
  }
  void expanded(uint32_t i, uint32_t s, uint32_t first_new) {
    const ContractOp& op = *ops[i];
    uint32_t k = first_new;
    if (op.s_isolated) assign(op.s, k++);
    if ((*e2m)[op.s] != s) throw EncodeError("internal error: the survivor moved");
    assign(op.b, k++);
    assign(op.c, k++);
    for (uint32_t x : op.iso) assign(x, k++);
    // The star must be the one contracted, the positions the true ones.
    auto canon = [](std::array<uint32_t, 3> t) {
      int r = (t[1] < t[0] && t[1] < t[2]) ? 1 : (t[2] < t[0] && t[2] < t[1]) ? 2 : 0;
      return std::array<uint32_t, 3>{t[r], t[(r + 1) % 3], t[(r + 2) % 3]};
    };
    std::vector<uint32_t> slot_ids;
    for (uint32_t v : {s, (*e2m)[op.b], (*e2m)[op.c]})
      for (uint32_t cc = m->vfirst[v]; cc != kNone; cc = m->corner_next[cc]) slot_ids.push_back(cc / 3);
    std::sort(slot_ids.begin(), slot_ids.end());
    slot_ids.erase(std::unique(slot_ids.begin(), slot_ids.end()), slot_ids.end());
    std::vector<std::array<uint32_t, 3>> got, want;
    for (uint32_t t : slot_ids) {
      const uint32_t* tv = m->tri + 3 * (size_t)t;
      got.push_back(canon({(*m2e)[tv[0]], (*m2e)[tv[1]], (*m2e)[tv[2]]}));
    }
    for (const auto& t : op.star) want.push_back(canon(t));
    std::sort(got.begin(), got.end());
    std::sort(want.begin(), want.end());
    bool ok = got == want && t1.empty();
    const uint32_t ids[3] = {op.s, op.b, op.c};
    for (int j = 0; j < 3 && ok; ++j)
      for (int a = 0; a < 3; ++a) ok = ok && m->q[3 * (size_t)(*e2m)[ids[j]] + a] == op.pos[j][a];
    if (!ok) throw EncodeError("internal error: an expansion does not rebuild the contracted star");
  }
};

// Answers layering_code from the coarsest topology-preserving mesh's layering (as its own
// base coding numbered it: b_*), through b2m (that numbering -> the mirror's).
struct LayeringOracle {
  const std::vector<uint32_t>* b_cnext;   // per base vertex: next along the contour, kNone at an open end
  const std::vector<uint32_t>* b_layer;
  const std::vector<uint32_t>* b_starts;
  const std::vector<uint32_t>* b2m;
  std::vector<uint32_t> m2b;
  uint32_t cur_start = kNone;
  // With a packet budget: the coder's running cost (ideal bits) as each rank starts.
  const double* cost = nullptr;
  std::vector<double> cost_at;
  int present(uint32_t r) {
    if (cost) {
      if (cost_at.size() <= r) cost_at.resize((size_t)r + 1);
      cost_at[r] = *cost;
    }
    return (*b_starts)[r] != kUnset && (*b_starts)[r] != kNone;
  }
  uint32_t start(uint32_t r) { cur_start = (*b_starts)[r]; return (*b2m)[cur_start]; }
  int closed(uint32_t) {
    uint32_t u = cur_start;
    for (size_t n = 0; n <= b_cnext->size(); ++n) {
      u = (*b_cnext)[u];
      if (u == kNone) return 0;
      if (u == cur_start) return 1;
    }
    return 0;
  }
  uint32_t layer(uint32_t) { return (*b_layer)[cur_start]; }
  uint32_t next(uint32_t mv) {
    const uint32_t b = m2b[mv], n = (*b_cnext)[b];
    return (n == kNone || n == cur_start) ? kNone : (*b2m)[n];
  }
};

struct ContractionCoded {
  std::vector<std::vector<uint8_t>> packets;  // contraction levels, coarsest first
  std::vector<uint8_t> layering;              // the layering packet
  std::vector<std::vector<uint8_t>> conn_b, geom_b;  // the byte forms of the contraction levels' sections
  std::vector<uint8_t> layering_b;                   // and of the layering packet
  // With a packet budget the layering packet may come in parts (header bit 19): their sections,
  // byte forms and contour ranks (empty: one packet, layering and layering_b).
  std::vector<std::vector<uint8_t>> layering_parts, layering_parts_b;
  std::vector<uint32_t> layering_part_ranks;
  bool layering_uncut = false;  // a cut was tried and none fitted the budget
  BaseCoded base;                             // the contracted base
  std::vector<uint16_t> qc;                   // its positions, in its numbering
  uint32_t vc = 0, tc = 0, contour_count = 0;
  MeshStore mirror;                           // the decoder's mesh after the expansions
  std::vector<uint32_t> starts;               // and its contour table
  std::vector<uint32_t> m2b;                  // mirror index -> base (Lb) index
  std::vector<LevelStats> levels;
  double bits = 0;
  size_t geometry_bytes = 0;
  size_t type1 = 0, type2 = 0, type3 = 0, isolated = 0, vanished = 0, holes = 0;
  size_t preserving = 0;  // contractions of the topology-preserving first phase
  double paper_bits = 0;  // the paper's estimate of the same records
  size_t ring_records = 0, star_records = 0, star_offers = 0;
};

// The coarsest topology-preserving mesh (Lb numbering: bt, qb, and its base coding) contracted
// to at most `target` triangles, and the packets that rebuild it. False when nothing contracts.
bool code_contraction(const Layering& Lb, const std::vector<uint32_t>& bt, const std::vector<uint16_t>& qb,
                      const BaseCoded& tp, uint32_t V, uint32_t T, uint32_t target, int bits, ContractionCoded& out,
                      ContractOrder contract_order, bool vertex_placement, int plane, bool primed,
                      bool compact_contraction, bool star_records, double batch_fraction, bool primed_base,
                      const std::vector<std::vector<uint32_t>>* charts, size_t level_budget) {
  const uint32_t Vb = (uint32_t)Lb.old_of_new.size();
  ContractResult cr = contract_mesh(Vb, bt, qb, target, contract_order, vertex_placement, batch_fraction, charts);
  if (cr.ops.empty()) return false;
  for (const ContractOp& op : cr.ops) {
    out.type1 += op.t1.size();
    out.type2 += op.t2.size();
    out.type3 += op.t3_orient.size();
    out.isolated += op.iso.size();
    out.vanished += op.s_isolated;
    out.holes += op.hole;
  }
  // The contracted mesh, compacted and numbered by its own layering.
  std::vector<uint32_t> c_of_b(Vb, kUnset), b_of_c;
  for (uint32_t v : cr.tris)
    if (c_of_b[v] == kUnset) { c_of_b[v] = (uint32_t)b_of_c.size(); b_of_c.push_back(v); }
  const uint32_t Vc = (uint32_t)b_of_c.size(), Tc = (uint32_t)(cr.tris.size() / 3);
  std::vector<uint32_t> tc(cr.tris.size());
  for (size_t i = 0; i < tc.size(); ++i) tc[i] = c_of_b[cr.tris[i]];
  Layering Lc = build_layering(Vc, tc);
  std::vector<uint32_t> ntc(tc.size());
  for (size_t i = 0; i < tc.size(); ++i) ntc[i] = Lc.new_of_old[tc[i]];
  out.qc.assign(3 * (size_t)Vc, 0);
  for (uint32_t n = 0; n < Vc; ++n)
    for (int k = 0; k < 3; ++k) out.qc[3 * (size_t)n + k] = cr.q[3 * (size_t)b_of_c[Lc.old_of_new[n]] + k];
  EncodeStats scratch;
  out.base = code_base(Lc, ntc, out.qc, bits, scratch, plane, primed_base);
  out.vc = Vc;
  out.tc = Tc;
  out.contour_count = Lc.contour_count;
  // The mirror: the decoder's mesh from the base on.
  MeshStore& ms = out.mirror;
  ms.q.assign(3 * (size_t)V, 0);
  std::copy(out.qc.begin(), out.qc.end(), ms.q.begin());
  ms.init(V, T, Vc, out.base.ctris);
  ms.m.vertex_placement = vertex_placement;  // header bit 10
  ms.m.compact_contraction = compact_contraction;  // header bit 14
  ms.m.star_records = compact_contraction && star_records;  // header bit 15
  std::vector<uint32_t> e2m(Vb, kUnset), m2e(Vc, kUnset);
  for (uint32_t n = 0; n < Vc; ++n) {
    e2m[b_of_c[Lc.old_of_new[n]]] = n;
    m2e[n] = b_of_c[Lc.old_of_new[n]];
  }
  // Levels: expansions coarsest first, grouped until the triangles double.
  std::vector<const ContractOp*> order;
  for (size_t i = cr.ops.size(); i-- > 0;) order.push_back(&cr.ops[i]);
  ContractModels models;
  models.init();
  if (primed) models.prime_residuals();  // header bit 13
  size_t i0 = 0;
  uint32_t tcount = Tc;
  // Decode order: the topology-changing expansions first, then the preserving ones; a level
  // never mixes them, so the level where the topology-changing ones end has the input's topology.
  const size_t changing = cr.ops.size() - cr.preserving;
  out.preserving = cr.preserving;
  while (i0 < order.size()) {
    size_t i1 = i0;
    uint32_t grow = tcount;
    const size_t stop = i0 < changing ? changing : order.size();
    while (i1 < stop && (i1 == i0 || grow < 2 * tcount)) {
      grow += 1 + (uint32_t)order[i1]->t3_orient.size() + (uint32_t)order[i1]->t2.size();
      ++i1;
    }
    size_t cap_c = 256 + 64 * (i1 - i0), cap_g = 256 + 32 * (i1 - i0);
    while (true) {
      MeshStore trial = ms;
      std::vector<uint32_t> te2m = e2m, tm2e = m2e;
      ContractModels tmodels = models;
      ContractOracle o;
      o.ops.assign(order.begin() + i0, order.begin() + i1);
      o.sort_batches = compact_contraction;
      o.m = &trial.m;
      o.e2m = &te2m;
      o.m2e = &tm2e;
      std::vector<uint8_t> cbuf(cap_c), gbuf(cap_g);
      ConnEncCoder cc, gc;
      cc.rc.init(cbuf.data(), cbuf.size());
      gc.rc.init(gbuf.data(), gbuf.size());
      cc.rc.cost_acc = &cc.cost;
      ByteForm cform, gform;
      cform.attach(cc);
      gform.attach(gc);
      strata_status s = contract_level_code(cc, gc, o, trial.m, tmodels, bits, nullptr);
      if (s != STRATA_OK) throw EncodeError(std::string("internal error: contraction coder: ") + strata_status_name(s));
      const size_t nc = cc.rc.finish(), ng = gc.rc.finish();
      if (cc.rc.overflow || gc.rc.overflow) {
        cap_c = std::max(cap_c, nc + 1024);
        cap_g = std::max(cap_g, ng + 1024);
        continue;
      }
      // Over the packet budget (EncodeOptions::max_packet_bytes): fewer records, in proportion
      // (a batch may end in the next level: its records commute), coded again.
      const size_t sized = nc + ng + kMaxLevelPrefixBytes;
      if (level_budget && sized > level_budget && i1 - i0 > 1) {
        const size_t keep = (size_t)((double)(i1 - i0) * 0.9 * (double)level_budget / (double)sized);
        i1 = i0 + std::min(i1 - i0 - 1, std::max<size_t>(1, keep));
        continue;
      }
      ms = std::move(trial);
      e2m = std::move(te2m);
      m2e = std::move(tm2e);
      models = tmodels;
      // The sections; the stream writer puts the level's counts in front (level_prefix_write).
      std::vector<uint8_t> payload(cbuf.begin(), cbuf.begin() + nc);
      payload.insert(payload.end(), gbuf.begin(), gbuf.begin() + ng);
      out.packets.push_back(std::move(payload));
      out.conn_b.push_back(cform.take());
      out.geom_b.push_back(gform.take());
      LevelStats ls{ms.m.vcount, ms.m.tcount, 0, nc, ng, i0 < changing};
      ls.records = i1 - i0;
      out.levels.push_back(ls);
      out.bits += cc.cost;
      out.paper_bits += o.paper_bits;
      out.ring_records += o.ring_records;
      out.star_records += o.star_records;
      out.star_offers += o.star_offers;
      out.geometry_bytes += ng;
      break;
    }
    tcount = ms.m.tcount;
    i0 = i1;
  }
  if (ms.m.vcount != Vb || ms.m.tcount != bt.size() / 3)
    throw EncodeError("internal error: the expansions do not rebuild the topology-preserving base");
  // The layering packet: the topology-preserving base's contours, in the mirror's numbering.
  std::vector<uint32_t> b_cnext(Vb, kNone);
  {
    uint32_t cur = 0;
    for (uint32_t x = 0; x < Vb; ++x) {
      const uint8_t f = tp.vflag[x];
      if (f & kVfStart) cur = x;
      b_cnext[x] = (f & kVfNext) ? x + 1 : (f & kVfClose) ? cur : kNone;
    }
  }
  LayeringOracle lo;
  lo.b_cnext = &b_cnext;
  lo.b_layer = &tp.layer_id;
  lo.b_starts = &tp.starts;
  lo.b2m = &e2m;
  lo.m2b = m2e;
  out.starts.assign(tp.starts.size(), kNone);
  LayeringModels lmod;
  strata_status ls = STRATA_OK;
  const uint32_t n_ranks = (uint32_t)out.starts.size();
  out.layering = run_coder(64 + (size_t)Vb, [&](ConnEncCoder& c) {
    lmod.init();
    c.rc.cost_acc = &c.cost;
    lo.cost = &c.cost;
    lo.cost_at.clear();
    ls = layering_code(c, lo, ms.m, lmod, out.starts.data(), n_ranks);
    lo.cost = nullptr;
  }, &out.layering_b);
  if (ls != STRATA_OK) throw EncodeError(std::string("internal error: layering coder: ") + strata_status_name(ls));
  // Over the packet budget: parts of consecutive contour ranks (header bit 19), cut where the
  // whole section's running cost crosses a share of the budget; the parts are coded again,
  // each with its own coder, the models and the cursor going on from part to part. A part over
  // the budget makes the share smaller.
  if (level_budget && out.layering.size() > level_budget && n_ranks > 1) {
    double share = 0.9;
    for (int attempt = 0; attempt < 8 && out.layering_parts.empty(); ++attempt, share *= 0.8) {
      const double target = 8.0 * share * (double)level_budget;
      std::vector<uint32_t> ranks;  // per part
      uint32_t first = 0;
      for (uint32_t r = 1; r < n_ranks; ++r)
        if (lo.cost_at[r] - lo.cost_at[first] > target) {
          ranks.push_back(r - first);
          first = r;
        }
      ranks.push_back(n_ranks - first);
      if (ranks.size() < 2) continue;
      LayeringCursor k;
      k.init();
      lmod.init();
      std::vector<std::vector<uint8_t>> parts, parts_b;
      bool fits = true, done = false;
      for (size_t p = 0; p < ranks.size() && fits; ++p) {
        int runs = 0;
        std::vector<uint8_t> form;
        // (a capacity the whole section fits in: a part never codes again from a moved cursor)
        parts.push_back(run_coder(2 * out.layering.size() + 64, [&](ConnEncCoder& c) {
          if (runs++) throw EncodeError("internal error: a layering part overflowed its coder");
          uint64_t budget = kUnlimited;
          ls = layering_code_k(c, lo, ms.m, lmod, out.starts.data(), n_ranks, k, true, ranks[p], &done, &budget);
        }, &form));
        parts_b.push_back(std::move(form));
        if (ls != STRATA_OK) throw EncodeError(std::string("internal error: layering part: ") + strata_status_name(ls));
        fits = parts.back().size() <= level_budget;
      }
      if (!done && fits) throw EncodeError("internal error: the layering parts do not end");
      if (fits) {
        out.layering_parts = std::move(parts);
        out.layering_parts_b = std::move(parts_b);
        out.layering_part_ranks = std::move(ranks);
      }
    }
    if (out.layering_parts.empty()) {  // no cut fitted: the whole packet again (encode() reports it)
      out.layering_uncut = true;
      run_coder(64 + (size_t)Vb, [&](ConnEncCoder& c) {
        lmod.init();
        ls = layering_code(c, lo, ms.m, lmod, out.starts.data(), n_ranks);
      });
    }
  }
  for (uint32_t d = 0; d < Vb; ++d) {
    const uint32_t b = m2e[d];
    if (ms.m.layer[d] != tp.layer_id[b] || ms.m.cnext[d] != (b_cnext[b] == kNone ? kNone : e2m[b_cnext[b]]))
      throw EncodeError("internal error: the layering packet does not rebuild the contours");
  }
  out.m2b = std::move(m2e);
  return true;
}

}  // namespace

bool encoder_has_zstd() { return STRATA_HAVE_ZSTD != 0; }

std::vector<uint8_t> zstd_section(const std::vector<uint8_t>& raw, int level) {
  if (raw.empty()) return {};
#if STRATA_HAVE_ZSTD
  std::unique_ptr<ZSTD_CCtx, size_t (*)(ZSTD_CCtx*)> cx(ZSTD_createCCtx(), &ZSTD_freeCCtx);
  if (!cx) throw EncodeError("zstd: out of memory");
  ZSTD_CCtx_setParameter(cx.get(), ZSTD_c_compressionLevel, level);
  ZSTD_CCtx_setParameter(cx.get(), ZSTD_c_contentSizeFlag, 1);
  ZSTD_CCtx_setParameter(cx.get(), ZSTD_c_checksumFlag, 0);
  std::vector<uint8_t> out(ZSTD_compressBound(raw.size()));
  const size_t n = ZSTD_compress2(cx.get(), out.data(), out.size(), raw.data(), raw.size());
  if (ZSTD_isError(n)) throw EncodeError(std::string("zstd: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
#else
  (void)level;
  throw EncodeError("this build has no zstd profile");
#endif
}

namespace {
constexpr size_t kMinPacketBudget = 256;  // --max-packet-bytes at least this
constexpr int kMaxPacketPasses = 8;
// One packet of a stream encode_pass wrote: its type, payload bytes, and whether the encoder
// could have cut it smaller (a level of more than one record).
struct PacketSize {
  uint8_t type;
  size_t bytes;
  bool splittable;
  size_t level;  // its level (the layering packet: the level before it)
  // With seams, its attribute section (every corner's wedge), which no cut makes smaller, fills it.
  bool wedges_fill;
};
}  // namespace

// The whole encoder. level_budget: with max_packet_bytes, the bytes a level packet's counts and
// range-coded sections may take (0: no bound); packets: what the stream's packets are.
static std::vector<uint8_t> encode_pass(const Mesh& mesh, const EncodeOptions& opt, size_t level_budget,
                                        EncodeStats* stats_out, std::vector<PacketSize>* packets) {
  EncodeStats st;
  if (opt.position_bits < kMinPositionBits || opt.position_bits > kMaxPositionBits)
    throw EncodeError("--bits must be between 8 and 16 (got " + std::to_string(opt.position_bits) + ")");
  // The paper's separate bit budgets: the base and the contraction levels on the grid of
  // --bits-coarse, the layering levels' new vertices in steps of 2^(coarse - bits) of it.
  const int grid_bits = opt.coarse_bits ? opt.coarse_bits : opt.position_bits;
  if (grid_bits < opt.position_bits || grid_bits > kMaxPositionBits)
    throw EncodeError("--bits-coarse must be between --bits (" + std::to_string(opt.position_bits) +
                      ") and 16 (got " + std::to_string(opt.coarse_bits) +
                      "): the coarse levels' vertices get at least the bits of the finer ones");
  const uint32_t shift = (uint32_t)(grid_bits - opt.position_bits);
  if (!(opt.error_quantile > 0 && opt.error_quantile <= 1))
    throw EncodeError("--error-quantile must be in (0, 1] (got " + std::to_string(opt.error_quantile) + ")");
  if (!(opt.error_cap >= 0 && opt.error_cap <= 1))
    throw EncodeError("--error-cap must be in [0, 1] (got " + std::to_string(opt.error_cap) + ")");
  if (!(opt.contraction_batch >= 0 && opt.contraction_batch <= 1))
    throw EncodeError("--contraction-batch must be in [0, 1] (got " + std::to_string(opt.contraction_batch) + ")");
  if (!(opt.layering_stop >= 0 && opt.layering_stop <= 1))
    throw EncodeError("--layering-stop must be in [0, 1] (got " + std::to_string(opt.layering_stop) + ")");
  if (opt.intra_predictor < -1 || opt.intra_predictor >= (int)kPredCount)
    throw EncodeError("--intra-predictor must be between 0 and " + std::to_string(kPredCount - 1) + ", or auto");
  if (opt.attribute_predictor < -1 || opt.attribute_predictor >= (int)kAttrPredCount)
    throw EncodeError("--attribute-predictor must be between 0 and " + std::to_string(kAttrPredCount - 1) + ", or auto");
  const size_t in_v = mesh.vertex_count(), in_t = mesh.triangle_count();
  st.input_vertices = in_v;
  st.input_triangles = in_t;
  if (mesh.positions.size() % 3 || mesh.triangles.size() % 3) throw EncodeError("mesh arrays are not multiples of 3");
  if (in_v > kMaxVertices || in_t > kMaxTriangles) throw EncodeError("mesh too large for the format");

  // 1. Drop triangles with a repeated vertex index and vertices no triangle uses.
  std::vector<uint32_t> tris;
  tris.reserve(mesh.triangles.size());
  for (size_t t = 0; t < in_t; ++t) {
    uint32_t a = mesh.triangles[3 * t], b = mesh.triangles[3 * t + 1], c = mesh.triangles[3 * t + 2];
    if (a >= in_v || b >= in_v || c >= in_v)
      throw EncodeError("triangle " + std::to_string(t) + ": vertex index out of range");
    if (a == b || b == c || a == c) { st.dropped_degenerate++; continue; }
    tris.push_back(a); tris.push_back(b); tris.push_back(c);
  }
  std::vector<uint32_t> compact(in_v, kUnset);
  std::vector<uint32_t> kept;
  for (uint32_t i : tris)
    if (compact[i] == kUnset) compact[i] = 0;
  for (size_t i = 0; i < in_v; ++i)
    if (compact[i] != kUnset) { compact[i] = (uint32_t)kept.size(); kept.push_back((uint32_t)i); }
  st.dropped_unreferenced = in_v - kept.size();
  for (auto& i : tris) i = compact[i];
  if (st.dropped_degenerate)
    st.notes.push_back("dropped " + std::to_string(st.dropped_degenerate) + " degenerate triangle(s) (repeated vertex index)");
  if (st.dropped_unreferenced)
    st.notes.push_back("dropped " + std::to_string(st.dropped_unreferenced) + " unreferenced vertex(es)");
  const uint32_t V = (uint32_t)kept.size(), T = (uint32_t)(tris.size() / 3);
  if (T == 0) throw EncodeError("the mesh has no triangle to encode");
  // Vertex attributes, quantized per kept vertex (coded once the levels are known, step 7b).
  AttrSet attrs = quantize_attributes(mesh, kept, compact, opt, st.notes);

  // 2. Quantization over a cubic grid spanning the bounding box (as Draco does).
  float mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (uint32_t i = 0; i < V; ++i)
    for (int k = 0; k < 3; ++k) {
      float p = mesh.positions[3 * (size_t)kept[i] + k];
      if (!std::isfinite(p)) throw EncodeError("vertex " + std::to_string(kept[i]) + ": coordinate is not finite");
      mn[k] = std::min(mn[k], p);
      mx[k] = std::max(mx[k], p);
    }
  const uint32_t maxq = (1u << grid_bits) - 1;
  double extent = std::max({(double)mx[0] - mn[0], (double)mx[1] - mn[1], (double)mx[2] - mn[2]});
  float step = extent > 0 ? (float)(extent / maxq) : 0.0f;
  if (extent > 0) {
    // A box too small for normal floats still gets a usable step; the float step must reach
    // the far corner of the box, and every grid point must stay a finite float.
    step = std::max(step, std::numeric_limits<float>::min());
    while ((double)step * maxq < extent) step = std::nextafter(step, INFINITY);
    // Every grid point min + q * step must be a finite float (the decoder refuses others).
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(mn[k] + (float)maxq * step) || !std::isfinite((float)maxq * step))
        throw EncodeError("the bounding box spans more than the float range (largest extent " +
                          std::to_string(extent) + "): it cannot be quantized");
  }
  std::vector<uint16_t> qold(3 * (size_t)V);
  for (uint32_t i = 0; i < V; ++i)
    for (int k = 0; k < 3; ++k) {
      double p = mesh.positions[3 * (size_t)kept[i] + k];
      long q = step > 0 ? std::lround((p - mn[k]) / step) : 0;
      qold[3 * (size_t)i + k] = (uint16_t)std::min<long>(std::max<long>(q, 0), maxq);
    }

  // 3. Layering of the input, in its own numbering (layering ids). Progressive streams lower
  // the bumps (LayeringOptions): more closed contours for the inter-layer rounds.
  LayeringOptions lopt;
  lopt.lower_bumps = opt.progressive;
  Layering L = build_layering(V, tris, lopt);
  std::vector<uint32_t> ft(tris.size());
  for (size_t i = 0; i < tris.size(); ++i) ft[i] = L.new_of_old[tris[i]];
  std::vector<uint16_t> qf(3 * (size_t)V);
  for (uint32_t nv = 0; nv < V; ++nv)
    for (int k = 0; k < 3; ++k) qf[3 * (size_t)nv + k] = qold[3 * (size_t)L.old_of_new[nv] + k];

  // 4. Intra-layer simplification rounds (none for a single-resolution stream).
  SimplifyOptions so;
  so.error_driven = opt.removal_order == EncodeOptions::RemovalOrder::error;
  so.error_quantile = opt.error_quantile;
  if (!opt.preserve_topology) so.error_cap = opt.error_cap;
  so.error_accumulate = opt.error_accumulate;
  so.uncap_vertices = 8 * opt.base_triangles;  // about 16 x base_triangles triangles
  if (!opt.preserve_topology) so.stop_vertices = (uint32_t)(opt.layering_stop * V);
  // Error-driven rounds each remove fewer vertices: they get more rounds to reach the same base.
  so.max_rounds = opt.progressive ? (so.error_driven ? 4 * opt.max_rounds : opt.max_rounds) : 0;
  SimplifyResult sr = simplify_intra(L, ft, so, qf);
  // Not with seams without the wedge history (--wedge-history off): every level codes the wedges
  // of all its corners again (attr.h), so two levels where there was one cost more attribute
  // bytes on a seamed mesh (uv_sphere.obj, split when this was written: 5,093 against 4,634);
  // their levels keep the grouping of before the split (the triangles grow by half). With the
  // history (format 2.13) a corner the level leaves alone is cheap, so the rounds are split as
  // without seams.
  const bool all_wedges = attrs.wedges() && !(attrs.flags & kFlagWedgeHistory);
  const double level_growth = all_wedges ? std::max(1.5, opt.level_growth) : opt.level_growth;
  if (opt.split_rounds && !all_wedges) split_large_rounds(sr, (size_t)T, level_growth);
  const uint32_t R = (uint32_t)sr.rounds.size();
  if (std::getenv("STRATA_TRACE_SIMPLIFY")) {
    std::map<uint32_t, size_t> hist;
    size_t nc = 0;
    for (const auto& comp : L.components)
      for (const auto& lay : comp.layers)
        for (const auto& ct : lay.contours) { hist[std::min<uint32_t>(ct.length, 10) + (ct.closed ? 100 : 0)]++; ++nc; }
    std::fprintf(stderr, "layering: %zu contours; by length (+100 closed):", nc);
    for (auto& kv : hist) std::fprintf(stderr, " %u:%zu", kv.first, kv.second);
    std::fprintf(stderr, "\n");
    std::fprintf(stderr, "simplify: %u rounds, rejected by reason:", R);
    for (size_t k = 0; k < 9; ++k) std::fprintf(stderr, " %zu", sr.reject_reasons[k]);
    std::fprintf(stderr, "\n");
  }

  // 5. The base mesh: the coarsest level, numbered by its inherited layering.
  Layering Lb = derive_layering(L, sr.cnext, sr.removed, sr.contour_removed, sr.tris);
  const uint32_t Vb = (uint32_t)Lb.old_of_new.size(), Tb = (uint32_t)(sr.tris.size() / 3);
  if (std::getenv("STRATA_TRACE_SIMPLIFY")) {
    std::map<uint32_t, size_t> hist;
    size_t nc = 0, nl = 0;
    for (const auto& comp : Lb.components) {
      nl += comp.layers.size();
      for (const auto& lay : comp.layers)
        for (const auto& ct : lay.contours) { hist[std::min<uint32_t>(ct.length, 10) + (ct.closed ? 100 : 0)]++; ++nc; }
    }
    std::fprintf(stderr, "base: %u vertices, %zu layers, %zu contours; by length (+100 closed):", Vb, nl, nc);
    for (auto& kv : hist) std::fprintf(stderr, " %u:%zu", kv.first, kv.second);
    std::fprintf(stderr, "\n");
  }
  std::vector<uint32_t> bt(sr.tris.size());
  for (size_t i = 0; i < bt.size(); ++i) bt[i] = Lb.new_of_old[sr.tris[i]];
  std::vector<uint16_t> qb(3 * (size_t)Vb);
  for (uint32_t b = 0; b < Vb; ++b)
    for (int k = 0; k < 3; ++k) qb[3 * (size_t)b + k] = qf[3 * (size_t)Lb.old_of_new[b] + k];
  const int plane = opt.plane_residuals < 0 ? -1 : opt.plane_residuals;  // header bit 9 unless 0
  BaseCoded base = code_base(Lb, bt, qb, grid_bits, st, plane, opt.primed_base);
  st.preserving_base_vertices = Vb;
  st.preserving_base_triangles = Tb;

  // 5b. The topology non-preserving phase: that base contracted to a few triangles, the
  // expansions that rebuild it, and its layering.
  ContractionCoded ctr;
  // With seams, each base vertex's uv charts, which the contraction order keeps apart where it
  // can.
  std::vector<std::vector<uint32_t>> base_charts;
  if (attrs.wedges() && opt.seam_contraction && opt.progressive && !opt.preserve_topology) {
    const std::vector<std::vector<uint32_t>> of_kept = vertex_uv_charts(mesh, attrs, compact, V);
    base_charts.resize(Vb);
    for (uint32_t b = 0; b < Vb; ++b) base_charts[b] = of_kept[L.old_of_new[Lb.old_of_new[b]]];
  }
  const bool contracted = opt.progressive && !opt.preserve_topology && Tb > opt.base_triangles &&
                          code_contraction(Lb, bt, qb, base, V, T, opt.base_triangles, grid_bits, ctr,
                                           opt.contraction_order == EncodeOptions::ContractionOrder::paper
                                               ? kContractPaper
                                               : kContractQuadric,
                                           opt.contraction_placement == EncodeOptions::ContractionPlacement::vertex,
                                           plane, opt.primed_residuals, opt.compact_contraction, opt.star_records,
                                           opt.compact_contraction ? opt.contraction_batch : 0.0, opt.primed_base,
                                           base_charts.empty() ? nullptr : &base_charts, level_budget);

  // 6. Levels: the decoder's own mesh, refined with the shared code, coarsest round first.
  LevelMesh lm;
  std::vector<uint32_t> dec_to_fine(V, kUnset);
  if (contracted) {
    static_cast<MeshStore&>(lm) = std::move(ctr.mirror);
    lm.starts = ctr.starts;
    for (uint32_t d = 0; d < Vb; ++d) dec_to_fine[d] = Lb.old_of_new[ctr.m2b[d]];
    st.levels.push_back({ctr.vc, ctr.tc, 0, ctr.base.conn.size(), ctr.base.geom.size(), false});
    for (const LevelStats& ls : ctr.levels) st.levels.push_back(ls);
  } else {
    lm.init(V, T, Vb, base, qb);
    for (uint32_t b = 0; b < Vb; ++b) dec_to_fine[b] = Lb.old_of_new[b];
    st.levels.push_back({Vb, Tb, 0, base.conn.size(), base.geom.size(), false});
  }
  // The layering levels code their vertices in steps of 2^shift: the mirror keeps what the
  // decoder will have (the later predictions start from it).
  lm.m.refine_shift = shift;
  lm.m.plane_residuals = plane != 0;  // header bit 9
  lm.m.compact_inter = opt.compact_inter ? 1u : 0u;  // header bit 11
  lm.m.count_contexts = opt.count_contexts ? 1u : 0u;  // header bit 12
  // The level models, as the decoder sets them up after the base (from the header flags).
  lm.state.init((opt.compact_inter ? kFlagCompactInter : 0u) | (opt.count_contexts ? kFlagCountContexts : 0u) |
                (opt.primed_residuals ? kFlagPrimedResiduals : 0u));
  const uint32_t layering_first_vertex = lm.m.vcount;
  std::vector<std::vector<uint8_t>> level_packets;
  std::vector<std::vector<uint8_t>> level_conn_b, level_geom_b;  // their sections' byte forms
  std::vector<uint32_t> run_buf(V + 1);
  // Levels: consecutive rounds, coarsest first, grouped until the triangles grow by half
  // (every refinement adds about two triangles per vertex).
  std::vector<std::vector<uint32_t>> groups;
  {
    size_t start = Tb, now = Tb;
    for (uint32_t r = R; r-- > 0;) {
      // A part of a split round starts a level: its parts each grow the mesh less than
      // level_growth, and grouped again they would make the one level the split cut.
      if (groups.empty() || (double)now >= level_growth * (double)start || sr.rounds[r].part ||
          groups.back().size() >= kMaxRoundsPerLevel) {
        groups.emplace_back();
        start = now;
      }
      groups.back().push_back(r);
      now += 2 * sr.rounds[r].removed();
    }
  }
  // The levels to code, in decoder order. With a packet budget (EncodeOptions::
  // max_packet_bytes), a level whose sections exceed it goes back split: a group of rounds into
  // two groups, a single round into parts of consecutive records (as split_large_rounds cuts
  // them, held in split_parts), each coded again from the same mesh.
  std::deque<std::vector<const Round*>> work;
  for (const std::vector<uint32_t>& grp : groups) {
    work.emplace_back();
    for (uint32_t r : grp) work.back().push_back(&sr.rounds[r]);
  }
  std::deque<Round> split_parts;  // (a deque: the work list points into it)
  while (!work.empty()) {
    PacketOracle po;
    po.qf = &qf;
    po.rounds_ = std::move(work.front());
    work.pop_front();
    std::vector<uint8_t> cbuf, gbuf;
    uint32_t inserted = 0;
    size_t removed = 0;
    for (const Round* rd : po.rounds_) removed += rd->removed();
    strata_status ls = STRATA_OK;
    // Both sections are coded in one pass; the buffers grow until they fit. Every predictor is
    // tried; the smallest packet wins.
    size_t cap_c = 64 + 4 * removed, cap_g = 64 + 8 * removed;
    size_t best = SIZE_MAX;
    LevelMesh best_mesh;
    std::vector<uint32_t> best_d2f;
    std::vector<double> best_starts;
    std::vector<uint8_t> best_c, best_g, best_cb, best_gb;
    // With plane residuals on auto, each predictor with them, then the best one without (the
    // plane almost always wins: the other three are seldom worth their encode time).
    uint32_t best_pk = kPredCount;
    for (uint32_t pw = 0; pw < 2 * kPredCount; ++pw) {
      const uint32_t pk = pw % kPredCount;
      const bool with_plane = pw < kPredCount;
      if (opt.intra_predictor >= 0 && pk != (uint32_t)opt.intra_predictor) continue;
      if (with_plane ? plane == 0 : plane == 1) continue;
      if (!with_plane && plane < 0 && pk != best_pk) continue;
      po.pred = pk | (with_plane ? (uint32_t)kPredPlane : 0u);
      while (true) {
        LevelMesh trial = lm;  // the pass refines the mesh: retry from the same state
        std::vector<uint32_t> d2f = dec_to_fine;
        po.bind(&trial.m, &d2f);
        cbuf.assign(cap_c, 0);
        gbuf.assign(cap_g, 0);
        ConnEncCoder cc, gc;
        cc.rc.init(cbuf.data(), cbuf.size());
        gc.rc.init(gbuf.data(), gbuf.size());
        cc.rc.cost_acc = &cc.cost;  // per-round connectivity cost, for the statistics
        ByteForm cform, gform;
        cform.attach(cc);
        gform.attach(gc);
        po.cost = &cc.cost;
        po.round_start.clear();
        ls = level_packet_code(cc, gc, po, trial.m, trial.state, trial.starts.data(), (uint32_t)trial.starts.size(),
                               grid_bits, run_buf.data(), (uint32_t)run_buf.size(), &inserted);
        size_t nc = cc.rc.finish(), ng = gc.rc.finish();
        if (ls != STRATA_OK) throw EncodeError(std::string("internal error: level coder: ") + strata_status_name(ls));
        if (cc.rc.overflow || gc.rc.overflow) {
          cap_c = std::max(cap_c, nc + 1024);
          cap_g = std::max(cap_g, ng + 1024);
          continue;
        }
        po.round_start.push_back(cc.cost);
        if (nc + ng < best) {
          best = nc + ng;
          if (with_plane) best_pk = pk;
          cbuf.resize(nc);
          gbuf.resize(ng);
          best_c = cbuf;
          best_g = gbuf;
          best_cb = cform.take();
          best_gb = gform.take();
          best_mesh = std::move(trial);
          best_d2f = std::move(d2f);
          best_starts = po.round_start;
        }
        break;
      }
    }
    if (level_budget && best + kMaxLevelPrefixBytes > level_budget) {
      const std::vector<const Round*>& grp = po.rounds_;
      if (grp.size() > 1) {  // two groups, the first half of the rounds first
        const size_t h = grp.size() / 2;
        work.emplace_front(grp.begin() + (ptrdiff_t)h, grp.end());
        work.emplace_front(grp.begin(), grp.begin() + (ptrdiff_t)h);
        continue;
      }
      // One round: parts of consecutive records, of about 90% of the budget; part 0 (the first
      // records) is decoded first. Each record meets the mesh it met in the whole round (an
      // inter-layer record names its contour by the contours absent since the part's last
      // record: the first record of a part counts from rank 0, and is coded as such).
      const Round& rd = *grp[0];
      const size_t n = rd.inter ? rd.ops.size() : rd.intra.size();
      if (n >= 2) {
        const double want = (double)(best + kMaxLevelPrefixBytes) / (0.9 * (double)level_budget);
        const size_t parts = std::min(n, std::max<size_t>(2, (size_t)std::ceil(want)));
        const size_t first = split_parts.size();
        for (size_t k = 0; k < parts; ++k) {
          split_parts.emplace_back();
          split_parts.back().part = true;
          split_parts.back().inter = rd.inter;
        }
        for (size_t j = 0; j < n; ++j) {
          Round& part = split_parts[first + j * parts / n];
          if (rd.inter) part.ops.push_back(rd.ops[j]);
          else part.intra.push_back(rd.intra[j]);
        }
        for (size_t k = parts; k-- > 0;) work.push_front({&split_parts[first + k]});
        continue;
      }
      // A single record: the level stays whole (encode() reports it).
    }
    cbuf = std::move(best_c);
    gbuf = std::move(best_g);
    lm = std::move(best_mesh);
    dec_to_fine = std::move(best_d2f);
    po.round_start = std::move(best_starts);
    if (inserted != removed) throw EncodeError("internal error: a level lost records");
    // The sections; the stream writer puts the level's counts in front (level_prefix_write).
    std::vector<uint8_t> payload(cbuf.begin(), cbuf.end());
    payload.insert(payload.end(), gbuf.begin(), gbuf.end());
    LevelStats ls2{lm.m.vcount, lm.m.tcount, 0, cbuf.size(), gbuf.size(), false};
    for (size_t ri = 0; ri < po.rounds_.size(); ++ri) {
      const Round* rd = po.rounds_[ri];
      const double bits = po.round_start[ri + 1] - po.round_start[ri];
      (rd->inter ? ls2.inter_bits : ls2.intra_bits) += bits;
      if (!rd->inter) ls2.intra_removed += rd->intra.size();
      ls2.records += rd->inter ? rd->ops.size() : rd->intra.size();
      ls2.rounds++;
      ls2.inter_rounds += rd->inter;
      for (const InterOp& op : rd->ops) {
        ls2.inter_records++;
        ls2.paper_bound_bits += op.a_len + op.ids.size() + op.b_len;
      }
    }
    st.levels.push_back(ls2);
    level_packets.push_back(std::move(payload));
    level_conn_b.push_back(std::move(best_cb));
    level_geom_b.push_back(std::move(best_gb));
  }
  if (lm.m.vcount != V || lm.m.tcount != T) throw EncodeError("internal error: the levels do not reach the input");
  std::vector<uint32_t> fine_to_dec(V, kUnset);
  for (uint32_t d = 0; d < V; ++d) fine_to_dec[dec_to_fine[d]] = d;

  // 7. Stream: header, the base packets, one packet per level. With attributes, each level's
  // attribute section follows its geometry in the same packet (the geometry section's size
  // comes first), so a level is whole or not there: the stream is first assembled without
  // them, decoded level by level to code them (7b), then assembled again with them.
  Header h{};
  const uint32_t NL = (uint32_t)level_packets.size(), CL = contracted ? (uint32_t)ctr.packets.size() : 0;
  const BaseCoded& b0 = contracted ? ctr.base : base;
  const bool layering_packet = contracted && NL > 0;  // the layering levels need it, nothing else
  size_t framing_bytes = 0;  // header, packet headers, level counts and section sizes
  // The zstd profile's section sizes, for the statistics: per level {connectivity, geometry,
  // attributes}, and the layering packet.
  std::vector<std::array<size_t, 3>> zsizes;
  size_t zlayering = 0;
  // attr: the attribute sections (range coded), or null for a stream without them. z: the zstd
  // profile, from the byte forms (attr_b: the attribute sections').
  uint32_t attr_max_predictor = 0;  // the largest attribute predictor the sections use (step 7b)
  std::vector<std::pair<uint8_t, size_t>> packet_sizes;  // the last assembly's packets: type, payload bytes
  NormalParts nparts;  // with a packet bound: the finest level's normals packets (2.12), if any
  size_t znormals = 0;  // their zstd frames' bytes
  auto assemble = [&](const std::vector<std::vector<uint8_t>>* attr, bool z,
                      const std::vector<std::vector<uint8_t>>* attr_b) {
    std::vector<std::vector<uint8_t>> pk;  // every packet after the header, in order
    std::vector<uint8_t> types, flags;
    size_t count_bytes = 0;
    size_t unpacked = 1;  // zstd: the largest sum of one packet's byte forms
    zsizes.assign(st.levels.size(), {0, 0, 0});
    auto Z = [&](const std::vector<uint8_t>& raw) { return zstd_section(raw, opt.zstd_level); };
    // A zstd level packet: the counts (the sections' compressed sizes), the frames.
    auto level_z = [&](size_t li, const std::vector<uint8_t>& cr, const std::vector<uint8_t>& gr,
                       const std::vector<uint8_t>* ar) {
      const LevelStats &pa = st.levels[li - 1], &pb = st.levels[li];
      const std::vector<uint8_t> c = Z(cr), g = Z(gr), a = ar ? Z(*ar) : std::vector<uint8_t>();
      unpacked = std::max(unpacked, cr.size() + gr.size() + (ar ? ar->size() : 0));
      zsizes[li] = {c.size(), g.size(), a.size()};
      const uint32_t cb = (uint32_t)c.size(), gb = (uint32_t)g.size();
      uint8_t pre[kMaxLevelPrefixBytes];
      const size_t n = level_prefix_write((uint32_t)pa.vertices, (uint32_t)pa.triangles, (uint32_t)pb.vertices,
                                          (uint32_t)pb.triangles, cb, ar ? &gb : nullptr, pre);
      count_bytes += n;
      std::vector<uint8_t> p(pre, pre + n);
      p.insert(p.end(), c.begin(), c.end());
      p.insert(p.end(), g.begin(), g.end());
      p.insert(p.end(), a.begin(), a.end());
      return p;
    };
    // A level packet: its counts relative to the level before (st.levels), with attributes the
    // geometry section's size, then the sections.
    auto level = [&](size_t li, const std::vector<uint8_t>& sec, const std::vector<uint8_t>* a) {
      const LevelStats &pa = st.levels[li - 1], &pb = st.levels[li];
      const uint32_t cb = (uint32_t)pb.connectivity_bytes, gb = (uint32_t)(sec.size() - cb);
      uint8_t pre[kMaxLevelPrefixBytes];
      const size_t n = level_prefix_write((uint32_t)pa.vertices, (uint32_t)pa.triangles, (uint32_t)pb.vertices,
                                          (uint32_t)pb.triangles, cb, a ? &gb : nullptr, pre);
      count_bytes += n;
      std::vector<uint8_t> p(pre, pre + n);
      p.insert(p.end(), sec.begin(), sec.end());
      if (a) p.insert(p.end(), a->begin(), a->end());
      return p;
    };
    if (z) {
      const std::vector<uint8_t>* a0 = attr ? &(*attr_b)[0] : nullptr;
      std::vector<uint8_t> c0 = Z(b0.conn_b), gz = Z(b0.geom_b), g0;
      unpacked = std::max({unpacked, b0.conn_b.size(), b0.geom_b.size() + (a0 ? a0->size() : 0)});
      zsizes[0] = {c0.size(), gz.size(), 0};
      if (a0) {
        uint8_t pre[10];
        const size_t n = leb_put(pre, gz.size());
        count_bytes += n;
        g0.assign(pre, pre + n);
        g0.insert(g0.end(), gz.begin(), gz.end());
        g0.insert(g0.end(), attrs.descriptor.begin(), attrs.descriptor.end());
        const std::vector<uint8_t> az = Z(*a0);
        zsizes[0][2] = az.size();
        g0.insert(g0.end(), az.begin(), az.end());
      } else {
        g0 = std::move(gz);
      }
      pk.push_back(std::move(c0)), types.push_back(kPacketBaseConnectivity), flags.push_back(0);
      pk.push_back(std::move(g0)), types.push_back(kPacketBaseGeometry), flags.push_back(0);
      for (uint32_t i = 0; i < CL; ++i) {
        pk.push_back(level_z(1 + i, ctr.conn_b[i], ctr.geom_b[i], attr ? &(*attr_b)[1 + i] : nullptr));
        types.push_back(kPacketContraction);
        flags.push_back(ctr.levels[i].changes_topology ? kPacketFlagTopology : 0);
      }
      if (layering_packet && !ctr.layering_parts_b.empty()) {
        zlayering = 0;
        for (const std::vector<uint8_t>& b : ctr.layering_parts_b) {
          pk.push_back(Z(b)), types.push_back(kPacketLayering), flags.push_back(0);
          unpacked = std::max(unpacked, b.size());
          zlayering += pk.back().size();
        }
      } else if (layering_packet) {
        pk.push_back(Z(ctr.layering_b)), types.push_back(kPacketLayering), flags.push_back(0);
        unpacked = std::max(unpacked, ctr.layering_b.size());
        zlayering = pk.back().size();
      }
      for (uint32_t i = 0; i < NL; ++i) {
        pk.push_back(level_z(1 + CL + i, level_conn_b[i], level_geom_b[i], attr ? &(*attr_b)[1 + CL + i] : nullptr));
        types.push_back(kPacketLevel);
        flags.push_back(0);
      }
      znormals = 0;
      if (attr)
        for (const std::vector<uint8_t>& b : nparts.bytes) {
          pk.push_back(Z(b)), types.push_back(kPacketNormals), flags.push_back(0);
          unpacked = std::max(unpacked, b.size());
          znormals += pk.back().size();
        }
    } else {
    std::vector<uint8_t> g0 = b0.geom;
    if (attr) {
      uint8_t pre[10];
      const size_t n = leb_put(pre, b0.geom.size());
      count_bytes += n;
      g0.assign(pre, pre + n);
      g0.insert(g0.end(), b0.geom.begin(), b0.geom.end());
      g0.insert(g0.end(), attrs.descriptor.begin(), attrs.descriptor.end());
      g0.insert(g0.end(), (*attr)[0].begin(), (*attr)[0].end());
    }
    pk.push_back(b0.conn), types.push_back(kPacketBaseConnectivity), flags.push_back(0);
    pk.push_back(std::move(g0)), types.push_back(kPacketBaseGeometry), flags.push_back(0);
    for (uint32_t i = 0; i < CL; ++i) {
      pk.push_back(level(1 + i, ctr.packets[i], attr ? &(*attr)[1 + i] : nullptr));
      types.push_back(kPacketContraction);
      flags.push_back(ctr.levels[i].changes_topology ? kPacketFlagTopology : 0);
    }
    if (layering_packet && !ctr.layering_parts.empty()) {
      for (const std::vector<uint8_t>& part : ctr.layering_parts)
        pk.push_back(part), types.push_back(kPacketLayering), flags.push_back(0);
    } else if (layering_packet) {
      pk.push_back(ctr.layering), types.push_back(kPacketLayering), flags.push_back(0);
    }
    for (uint32_t i = 0; i < NL; ++i) {
      pk.push_back(level(1 + CL + i, level_packets[i], attr ? &(*attr)[1 + CL + i] : nullptr));
      types.push_back(kPacketLevel);
      flags.push_back(0);
    }
    if (attr)
      for (const std::vector<uint8_t>& sec : nparts.sections)
        pk.push_back(sec), types.push_back(kPacketNormals), flags.push_back(0);
    }
    h = Header{};
    h.version_major = kVersionMajor;
    const bool seams = attr && attrs.wedges();
    // (the distance predictor of the attributes is 2.2's too)
    // (normals at the finest level are 2.3's)
    h.version_minor = attr && (attrs.flags & kFlagNormalsLast)                        ? 3
                      : seams || (attr && attr_max_predictor >= kAttrPredDistance) ? 2
                      : z                                                            ? 1
                                                                                     : 0;  // the oldest minor version that has what the stream uses
    h.flags = (contracted ? kFlagContraction : 0) | (attr ? attrs.flags : 0) | (z ? kFlagZstd : 0);
    if (plane != 0) {  // the base geometry and every level packet code a plane bit
      h.flags |= kFlagPlaneResiduals;
      h.version_minor = 4;
    }
    if (contracted && opt.contraction_placement == EncodeOptions::ContractionPlacement::vertex) {
      h.flags |= kFlagVertexPlacement;
      h.version_minor = 4;
    }
    if (opt.compact_inter && NL > 0) {  // the layering levels' inter-layer records (none without levels)
      h.flags |= kFlagCompactInter;
      h.version_minor = 5;
    }
    if (opt.count_contexts && NL > 0) {  // the layering levels' intra-layer records
      h.flags |= kFlagCountContexts;
      h.version_minor = 6;
    }
    if (opt.primed_residuals && (NL > 0 || contracted)) {  // the levels' residual models
      h.flags |= kFlagPrimedResiduals;
      h.version_minor = 7;
    }
    if (opt.compact_contraction && contracted) {  // the contraction records
      h.flags |= kFlagCompactContraction;
      h.version_minor = 8;
      if (opt.star_records && ctr.star_offers > 0) {  // (else no record depends on it: a 2.8 stream)
        h.flags |= kFlagStarRecords;
        h.version_minor = 9;
      }
    }
    if (opt.primed_base) {  // the base geometry's prime field
      h.flags |= kFlagPrimedBase;
      h.version_minor = 9;
    }
    if (attr && attr_max_predictor >= kAttrPredAffine) h.version_minor = 9;  // (the affine predictor is 2.9's)
    if (attr && (attrs.flags & kFlagWedgeRepeats)) h.version_minor = 9;     // (bit 17)
    if (attr && (attrs.flags & kFlagSeamNormals)) h.version_minor = 10;     // (bit 18)
    if (attr && attr_max_predictor >= kAttrPredNormalStar) h.version_minor = 10;  // (the whole-star normals)
    h.unpacked_bytes = z ? (uint32_t)unpacked : 0;
    if (unpacked > 0xFFFFFFFFu) throw EncodeError("a packet's byte form exceeds 4 GiB: too large for the zstd profile");
    h.vertex_count = V;
    h.triangle_count = T;
    h.wedge_count = seams ? V + attrs.xoff[V] : 0;
    h.level_count = 1 + CL + NL;
    if (layering_packet && !ctr.layering_parts.empty()) {  // header bit 19: the layering packet in parts
      h.flags |= kFlagLayeringParts;
      h.layering_packets = (uint32_t)ctr.layering_parts.size();
      h.version_minor = 11;
    }
    if (attr && !nparts.sections.empty()) {  // header bit 20: the finest level's normals packets
      h.flags |= kFlagNormalParts;
      h.normal_packets = (uint32_t)nparts.sections.size();
      h.version_minor = 12;
    }
    if (attr && (attrs.flags & kFlagWedgeHistory)) h.version_minor = 13;  // (bit 21)
    if (h.level_count > kMaxLevels + 1)
      throw EncodeError((level_budget ? "--max-packet-bytes " + std::to_string(opt.max_packet_bytes) + ": " : std::string()) +
                        "the stream would have " + std::to_string(h.level_count) + " levels, more than the format's " +
                        std::to_string(kMaxLevels + 1) + (level_budget ? " (a larger bound)" : ""));
    h.packet_count = (uint32_t)pk.size();
    h.contraction_levels = CL;
    h.base_contour_count = contracted ? ctr.contour_count : 0;
    size_t maxp = 1, rest = 0, packet_headers = 0;
    for (const auto& p : pk) {
      maxp = std::max(maxp, p.size());
      packet_headers += packet_header_size((uint32_t)p.size());
      rest += packet_header_size((uint32_t)p.size()) + p.size();
    }
    h.max_packet_bytes = (uint32_t)maxp;
    h.position_bits = (uint8_t)grid_bits;
    if (shift) {
      h.flags |= kFlagRefineBits;
      h.version_minor = std::max<uint8_t>(h.version_minor, 2);
    }
    h.refine_bits = (uint8_t)opt.position_bits;
    for (int k = 0; k < 3; ++k) h.position_min[k] = mn[k];
    h.position_step = step;
    h.base_vertex_count = contracted ? ctr.vc : Vb;
    h.base_triangle_count = contracted ? ctr.tc : Tb;
    h.extra_edges = b0.n_extra;
    h.contour_count = L.contour_count;
    h.workspace_bytes = nominal_workspace_bytes(h);
    // stream_bytes counts the header, whose length depends on it: the least fixed point.
    h.stream_bytes = rest;
    while (h.stream_bytes != rest + header_size(h)) h.stream_bytes = rest + header_size(h);
    std::vector<uint8_t> o(h.stream_bytes);
    size_t pos = header_write(h, o.data());
    size_t lv = 0;
    for (size_t i = 0; i < pk.size(); ++i) {
      pos += packet_header_write(types[i], flags[i], pk[i].data(), (uint32_t)pk[i].size(), &o[pos]);
      if (!pk[i].empty()) std::memcpy(&o[pos], pk[i].data(), pk[i].size());
      pos += pk[i].size();
      // (the finest level is reached at its own packet, as strata_level_info's end_offset says)
      if (types[i] == kPacketLevel || types[i] == kPacketContraction || types[i] == kPacketBaseGeometry)
        st.levels[lv++].bytes = pos;
    }
    if (pos != o.size()) throw EncodeError("internal error: the stream size");
    framing_bytes = h.header_bytes + packet_headers + count_bytes;
    packet_sizes.clear();
    for (size_t i = 0; i < pk.size(); ++i) packet_sizes.push_back({types[i], pk[i].size()});
    return o;
  };
  const bool zstd = opt.entropy == EncodeOptions::Entropy::zstd;
  if (zstd && !encoder_has_zstd()) throw EncodeError("this build has no zstd profile (configure with STRATA_WITH_ZSTD and libzstd)");
  if (zstd && (opt.zstd_level < 1 || opt.zstd_level > 22))
    throw EncodeError("--zstd-level must be between 1 and 22 (got " + std::to_string(opt.zstd_level) + ")");
  std::vector<uint8_t> out = assemble(nullptr, false, nullptr);
  std::vector<std::vector<uint8_t>> attr_sections, attr_bytes;
  // 7b. The attributes of every level, then the stream that carries them.
  if (attrs.present()) {
    AttrSet in_order = attrs;  // records in the stream's vertex order
    const uint32_t S = attrs.L.comps;
    for (uint32_t d = 0; d < V; ++d)
      std::memcpy(&in_order.val[(size_t)d * S], &attrs.val[(size_t)L.old_of_new[dec_to_fine[d]] * S], S * sizeof(uint16_t));
    // Seams: the extra wedges in the stream's vertex order, and the input's corners in its ids.
    WedgeSource wsrc;
    if (attrs.wedges()) {
      in_order.xoff.assign((size_t)V + 1, 0);
      in_order.xval.clear();
      for (uint32_t d = 0; d < V; ++d) {
        const uint32_t k = L.old_of_new[dec_to_fine[d]];
        in_order.xoff[d + 1] = in_order.xoff[d] + (attrs.xoff[k + 1] - attrs.xoff[k]);
        in_order.xval.insert(in_order.xval.end(), attrs.xval.begin() + (size_t)attrs.xoff[k] * S,
                             attrs.xval.begin() + (size_t)attrs.xoff[k + 1] * S);
      }
      for (size_t t = 0; 3 * t + 2 < mesh.triangles.size(); ++t) {
        const size_t c = 3 * t;
        if (attrs.corner_wedge[c] == 0xFF) continue;
        for (int j = 0; j < 3; ++j) {
          wsrc.tris.push_back(fine_to_dec[L.new_of_old[compact[mesh.triangles[c + j]]]]);
          wsrc.wedge.push_back(attrs.corner_wedge[c + j]);
        }
      }
      wsrc.q.resize(3 * (size_t)V);
      for (uint32_t d = 0; d < V; ++d)
        for (int k = 0; k < 3; ++k) wsrc.q[3 * (size_t)d + k] = qf[3 * (size_t)dec_to_fine[d] + k];
    }
    // With a packet bound, the finest level's normals may come in normals packets (2.12).
    nparts.budget = level_budget && st.levels.size() > 1 ? level_budget : 0;
    nparts.finest_bytes = st.levels.back().connectivity_bytes + st.levels.back().geometry_bytes;
    attr_sections = code_attribute_levels(out, in_order, opt.attribute_predictor, zstd ? &attr_bytes : nullptr,
                                          attrs.wedges() ? &wsrc : nullptr, &attr_max_predictor, &nparts);
    const std::vector<std::vector<uint8_t>>& sections = attr_sections;
    out = assemble(&sections, false, nullptr);
    st.attribute_flags = attrs.flags;
    st.attribute_max_predictor = attr_max_predictor;
    st.attribute_bytes = attrs.descriptor.size();
    for (size_t i = 0; i < sections.size(); ++i) {
      // Level 0's part also holds the descriptor (as strata_level_info reports it).
      st.levels[i].attribute_bytes = sections[i].size() + (i == 0 ? attrs.descriptor.size() : 0);
      st.attribute_bytes += sections[i].size();
    }
    // The normals packets count as the finest level's attributes (as strata_level_info does).
    st.normal_packets = nparts.sections.size();
    for (const auto& sec : nparts.sections) {
      st.levels.back().attribute_bytes += sec.size();
      st.attribute_bytes += sec.size();
    }
    attrs.val = std::move(in_order.val);
    attrs.xoff = std::move(in_order.xoff);
    attrs.xval = std::move(in_order.xval);
  }
  // 7c. The zstd profile: the same packets from the sections' byte forms, each one zstd frame.
  if (zstd) {
    st.range_bytes = out.size();
    out = assemble(attrs.present() ? &attr_sections : nullptr, true, attrs.present() ? &attr_bytes : nullptr);
    st.zstd = true;
    st.unpacked_bytes = h.unpacked_bytes;
    for (size_t i = 0; i < st.levels.size(); ++i) {
      st.levels[i].connectivity_bytes = zsizes[i][0];
      st.levels[i].geometry_bytes = zsizes[i][1];
      if (attrs.present()) st.levels[i].attribute_bytes = zsizes[i][2] + (i == 0 ? attrs.descriptor.size() : 0);
    }
    if (attrs.present()) {
      st.levels.back().attribute_bytes += znormals;
      st.attribute_bytes = attrs.descriptor.size() + znormals;
      for (const auto& z : zsizes) st.attribute_bytes += z[2];
    }
  }

  st.vertices = V;
  st.triangles = T;
  st.base_vertices = h.base_vertex_count;
  st.base_triangles = h.base_triangle_count;
  st.contraction_levels = CL;
  st.contractions = 0;
  for (uint32_t i = 0; i < CL; ++i) st.contractions += ctr.levels[i].records;
  st.contraction_bits = ctr.bits;
  st.contraction_paper_bits = ctr.paper_bits;
  st.contraction_ring_records = ctr.ring_records;
  st.contraction_star_records = ctr.star_records;
  st.preserving_contractions = contracted ? ctr.preserving : 0;
  st.topology_level = 0;
  for (size_t i = 1; i < st.levels.size(); ++i)
    if (st.levels[i].changes_topology) st.topology_level = i;
  if (contracted) {
    st.contraction_type1 = ctr.type1;
    st.contraction_type2 = ctr.type2;
    st.contraction_type3 = ctr.type3;
    st.contraction_isolated = ctr.isolated;
    st.contraction_vanished = ctr.vanished;
    st.contraction_holes = ctr.holes;
  }
  st.contraction_geometry_bytes = ctr.geometry_bytes;
  if (zstd) {
    st.contraction_geometry_bytes = 0;
    for (uint32_t i = 0; i < CL; ++i) st.contraction_geometry_bytes += zsizes[1 + i][1];
  }
  size_t layering_range = ctr.layering.size();
  if (!ctr.layering_parts.empty()) {
    layering_range = 0;
    for (const auto& part : ctr.layering_parts) layering_range += part.size();
  }
  st.layering_bytes = layering_packet ? (zstd ? zlayering : layering_range) : 0;
  st.header_bytes = framing_bytes;
  st.connectivity_bytes = st.levels[0].connectivity_bytes + st.layering_bytes;
  st.geometry_bytes = st.levels[0].geometry_bytes;
  for (size_t i = 1; i < st.levels.size(); ++i) {
    st.connectivity_bytes += st.levels[i].connectivity_bytes;
    st.geometry_bytes += st.levels[i].geometry_bytes;
  }
  st.total_bytes = out.size();
  st.workspace_bytes = h.workspace_bytes;
  st.max_packet_bytes = h.max_packet_bytes;
  st.rejected_decimations = sr.rejected;
  st.new_index.assign(in_v, kUnset);
  for (uint32_t i = 0; i < V; ++i) st.new_index[kept[i]] = fine_to_dec[L.new_of_old[i]];

  // 8. Verification with the real decoder: the whole stream must give back the input.
  if (opt.verify) {
    strata_header ph;
    size_t need = 0, ws = 0;
    if (strata_peek_header(out.data(), out.size(), &ph, &need) != STRATA_OK || strata_workspace_size(&ph, &ws) != STRATA_OK)
      throw EncodeError("internal error: the stream header does not parse");
    std::unique_ptr<uint8_t, decltype(&std::free)> wsmem((uint8_t*)std::aligned_alloc(STRATA_WORKSPACE_ALIGN, (ws + 15) & ~(size_t)15), &std::free);
    // With seams the output has a vertex per wedge (W), each naming its stream vertex.
    const uint32_t W = attrs.wedges() ? V + attrs.xoff[V] : V;
    std::vector<float> pos_out(3 * (size_t)W);
    std::vector<uint32_t> idx_out(3 * (size_t)T), src_out(W);
    std::vector<uint16_t> q_out(3 * (size_t)W);
    strata_mesh_view view{};
    view.positions = pos_out.data();
    view.vertex_capacity = W;
    view.indices = idx_out.data();
    view.index_size = 4;
    view.triangle_capacity = T;
    view.source_vertices = src_out.data();
    // Attributes: each channel exported as the decoder's own dequantization of the records.
    std::vector<float> attr_out[kAttrKinds];
    for (uint32_t ci = 0; ci < attrs.L.count; ++ci) {
      const AttrChannel& ch = attrs.L.ch[ci];
      const size_t per = ch.kind == kAttrColor ? ch.comps : ch.kind == kAttrNormal ? 3 : 2;
      attr_out[ci].assign(per * W, -7.0f);
      (ch.kind == kAttrColor ? view.colors : ch.kind == kAttrNormal ? view.normals : view.uvs) = attr_out[ci].data();
    }
    strata_status ds = strata_decode_quantized(out.data(), out.size(), wsmem.get(), ws, &view, q_out.data());
    if (ds != STRATA_OK) throw EncodeError(std::string("internal error: verification decode failed: ") + strata_status_name(ds));
    if (view.vertex_count != W) throw EncodeError("internal error: verification decode gives another vertex count");
    // Output vertex o is wedge x of stream vertex src_out[o]: its record.
    std::vector<uint32_t> wedge_of(W, 0);
    std::vector<uint16_t> rec((size_t)W * std::max<uint32_t>(attrs.L.comps, 1));
    for (uint32_t o = 0; o < W; ++o) {
      const uint32_t d = src_out[o];
      if (d >= V) throw EncodeError("internal error: verification decode gives a bad source vertex");
      const uint32_t x = attrs.wedges() ? o - (d + attrs.xoff[d]) : 0;
      if (attrs.wedges() && x > attrs.xoff[d + 1] - attrs.xoff[d]) throw EncodeError("internal error: verification: wedge order");
      wedge_of[o] = x;
      if (attrs.L.comps)
        std::memcpy(&rec[(size_t)o * attrs.L.comps],
                    x == 0 ? &attrs.val[(size_t)d * attrs.L.comps] : &attrs.xval[(size_t)(attrs.xoff[d] + x - 1) * attrs.L.comps],
                    attrs.L.comps * sizeof(uint16_t));
    }
    // The same dequantization, compiled here and in the decoder: equal but for the last bits
    // where one build contracts a multiply-add and the other does not (aarch64's default).
    for (uint32_t ci = 0; ci < attrs.L.count; ++ci) {
      std::vector<float> want(attr_out[ci].size());
      attr_export(attrs.L, attrs.L.ch[ci], rec.data(), W, want.data());
      for (size_t i = 0; i < want.size(); ++i)
        if (!(std::fabs(want[i] - attr_out[ci][i]) <= 1e-5f * (1.0f + std::fabs(want[i]))))
          throw EncodeError("internal error: verification decode gives other attributes");
    }
    // Exact, but for the layering levels' vertices with --bits-coarse: within half their step.
    for (uint32_t o = 0; o < W; ++o)
      for (int k = 0; k < 3; ++k) {
        const int32_t diff = (int32_t)q_out[3 * (size_t)o + k] - (int32_t)qf[3 * (size_t)dec_to_fine[src_out[o]] + k];
        const int32_t tol = shift && src_out[o] >= layering_first_vertex ? (int32_t)1 << (shift - 1) : 0;
        if (diff < -tol || diff > tol) throw EncodeError("internal error: verification decode gives other positions");
      }
    // The multiset of oriented triangles, with the wedge of every corner, must be the input's.
    using Key = std::array<uint32_t, 6>;
    auto canon = [](const std::vector<uint32_t>& t, const std::vector<uint32_t>& w) {
      std::vector<Key> r(t.size() / 3);
      for (size_t i = 0; i < r.size(); ++i) {
        const uint32_t* p = &t[3 * i];
        int mj = (p[1] < p[0] && p[1] < p[2]) ? 1 : (p[2] < p[0] && p[2] < p[1]) ? 2 : 0;
        for (int j = 0; j < 3; ++j) {
          r[i][2 * j] = p[(mj + j) % 3];
          r[i][2 * j + 1] = w[3 * i + (mj + j) % 3];
        }
      }
      std::sort(r.begin(), r.end());
      return r;
    };
    std::vector<uint32_t> got(3 * (size_t)T), got_w(3 * (size_t)T);
    for (size_t i = 0; i < got.size(); ++i) {
      if (idx_out[i] >= W) throw EncodeError("internal error: verification decode gives a bad index");
      got[i] = src_out[idx_out[i]];
      got_w[i] = wedge_of[idx_out[i]];
    }
    std::vector<uint32_t> want(ft.size()), want_w(ft.size(), 0);
    for (size_t i = 0; i < ft.size(); ++i) want[i] = fine_to_dec[ft[i]];
    if (attrs.wedges()) {
      // ft lists the kept triangles in input order: their corners' wedges, in the same order.
      size_t n = 0;
      for (size_t c = 0; c < attrs.corner_wedge.size() && n < want_w.size(); ++c)
        if (attrs.corner_wedge[c] != 0xFF) want_w[n++] = attrs.corner_wedge[c];
      if (n != want_w.size()) throw EncodeError("internal error: verification: corner count");
    }
    if (canon(got, got_w) != canon(want, want_w)) throw EncodeError("internal error: decoded triangles differ from the input");
  }
  if (packets) {
    // A level packet can be cut smaller when it holds more than one record and its attribute
    // section is not what fills it: with seams every level's holds the wedge of each of its
    // corners, and no cut makes that smaller. (With normals at the finest level, the finest
    // level's normals go into normals packets, 2.12, when its packet is over the budget.)
    packets->clear();
    size_t li = 0, lp = 0, np = 0;  // the level of the last level packet, the next layering part, normals packet
    size_t finest_parts = znormals;  // the finest level's normals packets, in its attribute_bytes
    if (!zstd)
      for (const auto& sec : nparts.sections) finest_parts += sec.size();
    for (const auto& ps : packet_sizes) {
      if (ps.first == kPacketLayering) {
        // A part of more than one contour rank can be cut, and so can the whole packet (its
        // range-coded section may fit the budget while its zstd frame does not) unless a cut
        // was tried and none fitted.
        const bool cut = ctr.layering_parts.empty() ? !ctr.layering_uncut && ctr.starts.size() > 1
                                                    : ctr.layering_part_ranks[lp] > 1;
        packets->push_back({ps.first, ps.second, cut, li, false});
        ++lp;
        continue;
      }
      if (ps.first == kPacketNormals) {  // a run of more than one vertex can be cut
        packets->push_back({ps.first, ps.second, nparts.counts[np++] > 1, li, false});
        continue;
      }
      const bool level_packet = ps.first == kPacketLevel || ps.first == kPacketContraction;
      if (level_packet) ++li;
      const LevelStats& ls = st.levels[std::min(li, st.levels.size() - 1)];
      const size_t own = ls.attribute_bytes - (li + 1 == st.levels.size() ? finest_parts : 0);
      const bool fills = level_packet && own + kMaxLevelPrefixBytes >= opt.max_packet_bytes;
      // (With the wedge history, header bit 21, a smaller level codes fewer corners' wedges at any
      // cost, so such a level is cut like any other; without it every level codes them all.)
      const bool wedges_fill = fills && (st.attribute_flags & kFlagWedges) && !(st.attribute_flags & kFlagWedgeHistory);
      packets->push_back({ps.first, ps.second, level_packet && ls.records > 1 && !wedges_fill, li, wedges_fill});
    }
  }
  if (stats_out) *stats_out = std::move(st);
  return out;
}

// With max_packet_bytes N, passes with a level budget B: each level packet's counts and
// range-coded sections within B (levels split until they fit, encode_pass). The attribute
// sections, which come after, and the zstd frames are only known once a pass is done, so B
// starts a little under N and shrinks in proportion to the largest packet over N, until every
// packet fits. A packet the encoder cannot cut (the base, a level of one record, a layering part
// of one contour) over N is an error that names it.
std::vector<uint8_t> encode(const Mesh& mesh, const EncodeOptions& opt, EncodeStats* stats_out) {
  const size_t N = opt.max_packet_bytes;
  if (!N) return encode_pass(mesh, opt, 0, stats_out, nullptr);
  if (N < kMinPacketBudget)
    throw EncodeError("--max-packet-bytes must be at least " + std::to_string(kMinPacketBudget) + " (got " +
                      std::to_string(N) + ")");
  if (N > 0xFFFFFFFFu) throw EncodeError("--max-packet-bytes must be below 4 GiB");
  EncodeOptions o = opt;
  double budget = (double)N * 0.97;
  size_t last_worst = 0;
  std::string last_what;
  bool seams = false;
  int passes = 0;
  for (int pass = 1; pass <= kMaxPacketPasses; ++pass) {
    EncodeStats st;
    std::vector<PacketSize> packets;
    std::vector<uint8_t> out = encode_pass(mesh, o, (size_t)budget, &st, &packets);
    size_t worst = 0, worst_level = 0;
    uint8_t worst_type = 0;
    for (const PacketSize& p : packets) {
      if (p.bytes <= N) continue;
      if (!p.splittable) {
        const char* what = p.type == kPacketBaseConnectivity ? "the base connectivity packet"
                           : p.type == kPacketBaseGeometry   ? "the base geometry packet"
                           : p.type == kPacketLayering       ? "the layering packet"
                                                             : nullptr;
        throw EncodeError(
            std::string("--max-packet-bytes ") + std::to_string(N) + ": " +
            (what ? std::string(what)
             : p.type == kPacketNormals ? std::string("a normals packet of one vertex")
                                        : "level " + std::to_string(p.level) + "'s packet") +
            " takes " +
            std::to_string(p.bytes) + " bytes and cannot be split" +
            (p.type == kPacketLayering ? std::string(" (the contours of the topology-preserving base: a lower "
                                                     "--layering-stop, or a larger bound)")
             : what && !opt.progressive ? std::string(" (a single-rate stream is one level)")
             : what && opt.preserve_topology ? std::string(" (the coarsest level the layering reaches)")
             : what ? std::string(" (the base mesh: a smaller --base-triangles, or a larger bound)")
             : p.type == kPacketNormals ? std::string()
             : p.wedges_fill
                 ? std::string(" (its attribute section alone fills it: with attribute seams, every level codes the "
                               "wedge of each of its corners)")
                 : std::string(" (a level of one record)")));
      }
      if (p.bytes > worst) worst = p.bytes, worst_level = p.level, worst_type = p.type;
    }
    if (worst == 0) {
      if (opt.verify && !o.verify) {  // the trial passes skipped it: the same pass, verified
        o.verify = true;
        out = encode_pass(mesh, o, (size_t)budget, &st, nullptr);
      }
      st.encode_passes = (size_t)pass;
      if (stats_out) *stats_out = std::move(st);
      return out;
    }
    last_worst = worst;
    last_what = worst_type == kPacketLayering  ? std::string("a layering part")
                : worst_type == kPacketNormals ? std::string("a normals packet")
                                               : "level " + std::to_string(worst_level) + "'s packet";
    seams = (st.attribute_flags & kFlagWedges) != 0;
    passes = pass;
    budget *= 0.97 * (double)N / (double)worst;
    if (budget < kMinPacketBudget / 2) break;
    o.verify = false;  // checked once, on the pass that fits
  }
  throw EncodeError("--max-packet-bytes " + std::to_string(N) + ": no level budget kept every packet within it in " +
                    std::to_string(passes) + " passes (the last one left " + last_what + " at " +
                    std::to_string(last_worst) + " bytes" +
                    (seams ? "; with attribute seams every level codes the wedge of each of its corners" : "") + ")");
}

}  // namespace strata
