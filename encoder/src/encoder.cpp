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
#include <memory>
#include <unordered_map>

#include "format.h"
#include "geom.h"
#include "layering.hpp"
#include "strata/decoder.h"

namespace strata {
uint64_t nominal_workspace_bytes(uint32_t V, uint32_t T, uint32_t extra_edges);  // decoder/src/decoder.cpp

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
bool extra_edge(const Layering& L, const MeshOracle& o, uint32_t x, uint32_t y) {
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

template <class Fn>
std::vector<uint8_t> run_coder(size_t initial_cap, Fn fn) {
  size_t cap = initial_cap;
  while (true) {
    std::vector<uint8_t> buf(cap);
    ConnEncCoder c;
    c.rc.init(buf.data(), buf.size());
    fn(c);
    size_t n = c.rc.finish();
    if (!c.rc.overflow) {
      buf.resize(n);
      return buf;
    }
    cap = n + n / 4 + 1024;
  }
}

}  // namespace

std::vector<uint8_t> encode(const Mesh& mesh, const EncodeOptions& opt, EncodeStats* stats_out) {
  EncodeStats st;
  if (opt.position_bits < kMinPositionBits || opt.position_bits > kMaxPositionBits)
    throw EncodeError("--bits must be between 8 and 16 (got " + std::to_string(opt.position_bits) + ")");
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

  // 2. Quantization over a cubic grid spanning the bounding box (as Draco does).
  float mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (uint32_t i = 0; i < V; ++i)
    for (int k = 0; k < 3; ++k) {
      float p = mesh.positions[3 * (size_t)kept[i] + k];
      if (!std::isfinite(p)) throw EncodeError("vertex " + std::to_string(kept[i]) + ": coordinate is not finite");
      mn[k] = std::min(mn[k], p);
      mx[k] = std::max(mx[k], p);
    }
  const uint32_t maxq = (1u << opt.position_bits) - 1;
  double extent = std::max({(double)mx[0] - mn[0], (double)mx[1] - mn[1], (double)mx[2] - mn[2]});
  float step = extent > 0 ? (float)(extent / maxq) : 0.0f;
  if (step > 0) {
    // The float step must still reach the far corner of the box.
    while ((double)step * maxq < extent) step = std::nextafter(step, INFINITY);
  }
  std::vector<uint16_t> qold(3 * (size_t)V);
  for (uint32_t i = 0; i < V; ++i)
    for (int k = 0; k < 3; ++k) {
      double p = mesh.positions[3 * (size_t)kept[i] + k];
      long q = step > 0 ? std::lround((p - mn[k]) / step) : 0;
      qold[3 * (size_t)i + k] = (uint16_t)std::min<long>(std::max<long>(q, 0), maxq);
    }

  // 3. Layering and renumbering.
  Layering L = build_layering(V, tris);
  std::vector<uint32_t> nt(tris.size());
  for (size_t i = 0; i < tris.size(); ++i) nt[i] = L.new_of_old[tris[i]];

  // 4. Classify every triangle: A-edge strip, B-edge strip or fan.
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
        if (extra_edge(L, o, x, y) && (x < bx || (x == bx && y < by))) { bx = x; by = y; bz = tv[(j + 2) % 3]; }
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

  // 5. Connectivity.
  std::vector<uint8_t> vflag(V);
  std::vector<uint32_t> fa(2 * (size_t)V + 1), ctris(3 * (size_t)T);
  ConnWork w{};
  w.vertex_count = V;
  w.triangle_count = T;
  w.vflag = vflag.data();
  w.first_a = fa.data();
  w.last_a = fa.data() + V;
  w.tris = ctris.data();
  std::vector<uint32_t> ext_off(V + 1), ext_list(n_extra + 1);
  w.ext_off = ext_off.data();
  w.ext_list = ext_list.data();
  w.ext_cap = (uint32_t)n_extra;
  strata_status cs = STRATA_OK;
  struct Trace { const ConnWork* w; std::vector<std::pair<std::string, double>> acc; } trace{&w, {}};
  bool tracing = std::getenv("STRATA_TRACE_CONN") != nullptr;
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
    cs = conn_code(c, o, w);
  });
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

  // 6. Geometry, in the new vertex order, over the triangles exactly as the decoder has them.
  std::vector<uint16_t> q(3 * (size_t)V);
  for (uint32_t nv = 0; nv < V; ++nv)
    for (int k = 0; k < 3; ++k) q[3 * (size_t)nv + k] = qold[3 * (size_t)L.old_of_new[nv] + k];
  std::vector<uint32_t> off(V + 1), list(3 * (size_t)T);
  build_incidence(ctris.data(), T, V, off.data(), list.data());
  strata_status gs = STRATA_OK;
  std::vector<uint8_t> geom = run_coder(64 + 6 * (size_t)V, [&](ConnEncCoder& c) {
    gs = geom_code(c, V, ctris.data(), off.data(), list.data(), opt.position_bits, q.data());
  });
  if (gs != STRATA_OK) throw EncodeError(std::string("internal error: geometry coder: ") + strata_status_name(gs));

  // 7. Stream: header, then one packet per section.
  Header h{};
  h.version_major = kVersionMajor;
  h.version_minor = kVersionMinor;
  h.flags = 0;
  h.vertex_count = V;
  h.triangle_count = T;
  h.level_count = 1;
  h.packet_count = 2;
  h.max_packet_bytes = (uint32_t)std::max<size_t>(std::max(conn.size(), geom.size()), 1);
  h.stream_bytes = kHeaderBytes + 2 * kPacketHeaderBytes + conn.size() + geom.size();
  h.position_bits = (uint8_t)opt.position_bits;
  for (int k = 0; k < 3; ++k) h.position_min[k] = mn[k];
  h.position_step = step;
  h.extra_edges = (uint32_t)n_extra;
  h.workspace_bytes = nominal_workspace_bytes(V, T, h.extra_edges);
  std::vector<uint8_t> out(h.stream_bytes);
  header_write(h, out.data());
  size_t pos = kHeaderBytes;
  packet_header_write(kPacketBaseConnectivity, 0, conn.data(), (uint32_t)conn.size(), &out[pos]);
  pos += kPacketHeaderBytes;
  std::memcpy(&out[pos], conn.data(), conn.size());
  pos += conn.size();
  packet_header_write(kPacketBaseGeometry, 0, geom.data(), (uint32_t)geom.size(), &out[pos]);
  pos += kPacketHeaderBytes;
  std::memcpy(&out[pos], geom.data(), geom.size());

  st.vertices = V;
  st.triangles = T;
  st.header_bytes = kHeaderBytes + 2 * kPacketHeaderBytes;
  st.connectivity_bytes = conn.size();
  st.geometry_bytes = geom.size();
  st.total_bytes = out.size();
  st.workspace_bytes = h.workspace_bytes;
  st.new_index.assign(in_v, kUnset);
  for (uint32_t i = 0; i < V; ++i) st.new_index[kept[i]] = L.new_of_old[i];

  // 8. Verification with the real decoder: the stream must give back what was coded.
  if (opt.verify) {
    strata_header ph;
    size_t need = 0, ws = 0;
    if (strata_peek_header(out.data(), out.size(), &ph, &need) != STRATA_OK || strata_workspace_size(&ph, &ws) != STRATA_OK)
      throw EncodeError("internal error: the stream header does not parse");
    std::unique_ptr<uint8_t, decltype(&std::free)> wsmem((uint8_t*)std::aligned_alloc(STRATA_WORKSPACE_ALIGN, (ws + 15) & ~(size_t)15), &std::free);
    std::vector<float> pos_out(3 * (size_t)V);
    std::vector<uint32_t> idx_out(3 * (size_t)T);
    std::vector<uint16_t> q_out(3 * (size_t)V);
    strata_mesh_view view{};
    view.positions = pos_out.data();
    view.vertex_capacity = V;
    view.indices = idx_out.data();
    view.index_size = 4;
    view.triangle_capacity = T;
    strata_status ds = strata_decode_quantized(out.data(), out.size(), wsmem.get(), ws, &view, q_out.data());
    if (ds != STRATA_OK) throw EncodeError(std::string("internal error: verification decode failed: ") + strata_status_name(ds));
    if (idx_out != ctris || q_out != q) throw EncodeError("internal error: verification decode differs from the input");
    // The multiset of oriented triangles must be the input's.
    auto canon = [](std::vector<uint32_t> t) {
      std::vector<std::array<uint32_t, 3>> r(t.size() / 3);
      for (size_t i = 0; i < r.size(); ++i) {
        uint32_t* p = &t[3 * i];
        int mj = (p[1] < p[0] && p[1] < p[2]) ? 1 : (p[2] < p[0] && p[2] < p[1]) ? 2 : 0;
        r[i] = {p[mj], p[(mj + 1) % 3], p[(mj + 2) % 3]};
      }
      std::sort(r.begin(), r.end());
      return r;
    };
    if (canon(idx_out) != canon(nt)) throw EncodeError("internal error: decoded triangles differ from the input");
  }
  if (stats_out) *stats_out = std::move(st);
  return out;
}

}  // namespace strata
