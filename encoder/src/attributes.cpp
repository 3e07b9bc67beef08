// Encoder side of the vertex attributes: quantization and the per-level sections.
#include "attributes.hpp"
#include "byteform.hpp"

#include <algorithm>
#include <numeric>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <array>
#include <utility>

#include "conn.h"
#include "strata/decoder.h"

namespace strata {

namespace {

constexpr uint32_t kUnsetIndex = 0xFFFFFFFFu;

void put_f32(std::vector<uint8_t>& out, float f) {
  out.resize(out.size() + 4);
  store_lef32(&out[out.size() - 4], f);
}

int check_bits(int bits, int lo, const char* opt) {
  if (bits < lo || bits > kMaxAttrBits)
    throw EncodeError(std::string(opt) + " must be between " + std::to_string(lo) + " and " + std::to_string(kMaxAttrBits) +
                      " (got " + std::to_string(bits) + ")");
  return bits;
}

}  // namespace

AttrSet quantize_attributes(const Mesh& mesh, const std::vector<uint32_t>& kept, const std::vector<uint32_t>& compact,
                            const EncodeOptions& opt, std::vector<std::string>& notes) {
  AttrSet a;
  const int cbits = check_bits(opt.color_bits, 1, "--color-bits");
  const int nbits = check_bits(opt.normal_bits, 2, "--normal-bits");
  const int ubits = check_bits(opt.uv_bits, 1, "--uv-bits");
  if (!opt.attributes) {
    if (mesh.colors.present() || mesh.normals.present() || mesh.uvs.present())
      notes.push_back("attributes not coded (--no-attributes)");
    return a;
  }
  const bool colors = mesh.colors.present() && (mesh.colors.components == 3 || mesh.colors.components == 4);
  const bool normals = mesh.normals.present() && mesh.normals.components == 3;
  const bool uvs = mesh.uvs.present() && mesh.uvs.components == 2;
  if (mesh.colors.present() && !colors) notes.push_back("colors with " + std::to_string(mesh.colors.components) + " components: dropped");
  if (mesh.normals.present() && !normals) notes.push_back("normals with " + std::to_string(mesh.normals.components) + " components: dropped");
  if (mesh.uvs.present() && !uvs) notes.push_back("texture coordinates with " + std::to_string(mesh.uvs.components) + " components: dropped");
  a.flags = (colors ? kFlagColors | (mesh.colors.components == 4 ? kFlagColorAlpha : 0u) : 0u) | (normals ? kFlagNormals : 0u) |
            (uvs ? kFlagUVs : 0u);
  attr_layout_from_flags(a.flags, &a.L);
  if (!a.present()) return a;
  const size_t V = kept.size(), S = a.L.comps, C = mesh.triangles.size();
  // The corners of the triangles kept (the encoder drops those with a repeated vertex).
  std::vector<char> corner_kept(C, 0);
  for (size_t t = 0; 3 * t + 2 < C; ++t) {
    const uint32_t* p = &mesh.triangles[3 * t];
    if (p[0] != p[1] && p[1] != p[2] && p[0] != p[2] && compact[p[0]] != kUnsetIndex)
      corner_kept[3 * t] = corner_kept[3 * t + 1] = corner_kept[3 * t + 2] = 1;
  }
  // Per channel: the quantized value table (per input vertex, or per OBJ value) and each
  // kept corner's entry.
  std::vector<std::vector<uint16_t>> table(a.L.count);
  std::vector<const Attribute*> src(a.L.count);
  auto entry = [&](uint32_t ci, size_t c) -> size_t {
    return src[ci]->per_corner() ? (size_t)src[ci]->corners[c] : (size_t)mesh.triangles[c];
  };
  for (uint32_t ci = 0; ci < a.L.count; ++ci) {
    AttrChannel& ch = a.L.ch[ci];
    const Attribute& at = ch.kind == kAttrColor ? mesh.colors : ch.kind == kAttrNormal ? mesh.normals : mesh.uvs;
    const char* what = ch.kind == kAttrColor ? "colors" : ch.kind == kAttrNormal ? "normals" : "texture coordinates";
    src[ci] = &at;
    const size_t n = (size_t)at.components;
    if (!at.per_corner() && at.values.size() < n * mesh.vertex_count())
      throw EncodeError(std::string(what) + ": " + std::to_string(at.values.size() / n) + " values for " +
                        std::to_string(mesh.vertex_count()) + " vertices");
    if (at.per_corner() && at.corners.size() != C)
      throw EncodeError(std::string(what) + ": " + std::to_string(at.corners.size()) + " corner indices for " +
                        std::to_string(C) + " triangle corners");
    const size_t entries = at.values.size() / n;
    std::vector<char> used(entries, 0);
    for (size_t c = 0; c < C; ++c) {
      if (!corner_kept[c]) continue;
      const size_t e = entry(ci, c);
      if (e >= entries)
        throw EncodeError(std::string(what) + ": triangle " + std::to_string(c / 3) + " corner " + std::to_string(c % 3) +
                          ": index " + std::to_string(e) + " out of range");
      used[e] = 1;
    }
    ch.bits = (uint32_t)(ch.kind == kAttrColor ? cbits : ch.kind == kAttrNormal ? nbits : ubits);
    const uint32_t M = (1u << ch.bits) - 1;
    std::vector<uint16_t>& qt = table[ci];
    qt.assign(entries * ch.comps, 0);
    const std::vector<float>& f = at.values;
    auto put = [&](size_t e, uint32_t k, double x) {
      long q = std::lround(x);
      qt[e * ch.comps + k] = (uint16_t)std::min<long>(std::max<long>(q, 0), (long)M);
    };
    if (ch.kind == kAttrColor) {
      for (size_t e = 0; e < entries; ++e)
        for (uint32_t k = 0; k < ch.comps; ++k) put(e, k, std::min(1.0, std::max(0.0, (double)f[e * n + k])) * M);
    } else if (ch.kind == kAttrNormal) {
      for (size_t e = 0; e < entries; ++e) {
        double x = f[e * 3], y = f[e * 3 + 1], z = f[e * 3 + 2];
        double l1 = std::fabs(x) + std::fabs(y) + std::fabs(z);
        if (!(l1 > 0) || !std::isfinite(l1)) { x = 0; y = 0; z = 1; l1 = 1; }
        double u = x / l1, w = y / l1;
        if (z < 0) {
          const double nu = (1 - std::fabs(w)) * (u < 0 ? -1 : 1), nw = (1 - std::fabs(u)) * (w < 0 ? -1 : 1);
          u = nu;
          w = nw;
        }
        put(e, 0, (u + 1) / 2 * M);
        put(e, 1, (w + 1) / 2 * M);
      }
    } else {
      for (int k = 0; k < 2; ++k) {
        float mn = INFINITY, mx = -INFINITY;
        for (size_t e = 0; e < entries; ++e) {
          if (!used[e]) continue;
          mn = std::min(mn, f[e * 2 + k]);
          mx = std::max(mx, f[e * 2 + k]);
        }
        if (!std::isfinite(mn) || !std::isfinite(mx))
          throw EncodeError("texture coordinates: a value is not finite");
        const double extent = (double)mx - mn;
        float step = extent > 0 ? (float)(extent / M) : 1.0f;
        step = std::max(step, FLT_MIN);
        while ((double)step * M < extent) step = std::nextafter(step, INFINITY);
        if (!std::isfinite(mn + (float)M * step))
          throw EncodeError("texture coordinates span more than the float range: they cannot be quantized");
        ch.min[k] = mn;
        ch.step[k] = step;
        for (size_t e = 0; e < entries; ++e)
          if (used[e]) put(e, (uint32_t)k, ((double)f[e * 2 + k] - mn) / step);
      }
    }
  }
  // Each kept corner's record; a vertex's wedges are its corners' distinct records, in corner
  // order (its first corner's is wedge 0).
  auto record = [&](size_t c, uint16_t* out) {
    for (uint32_t ci = 0; ci < a.L.count; ++ci) {
      const AttrChannel& ch = a.L.ch[ci];
      const size_t e = entry(ci, c);
      for (uint32_t k = 0; k < ch.comps; ++k) out[ch.offset + k] = table[ci][e * ch.comps + k];
    }
  };
  a.val.assign(V * S, 0);
  a.corner_wedge.assign(C, 0xFF);
  std::vector<char> seen(V, 0);
  std::vector<std::vector<uint16_t>> extra(V);  // S per extra wedge
  std::vector<uint16_t> r(S);
  size_t extras = 0, seam_vertices = 0;
  for (size_t c = 0; c < C; ++c) {
    if (!corner_kept[c]) continue;
    const uint32_t v = compact[mesh.triangles[c]];
    record(c, r.data());
    if (!seen[v]) {
      std::memcpy(&a.val[(size_t)v * S], r.data(), S * sizeof(uint16_t));
      seen[v] = 1;
      a.corner_wedge[c] = 0;
      continue;
    }
    if (std::memcmp(&a.val[(size_t)v * S], r.data(), S * sizeof(uint16_t)) == 0) {
      a.corner_wedge[c] = 0;
      continue;
    }
    std::vector<uint16_t>& ex = extra[v];
    size_t x = 0;
    while (x < ex.size() / S && std::memcmp(&ex[x * S], r.data(), S * sizeof(uint16_t)) != 0) ++x;
    if (x == ex.size() / S) {
      if (x + 1 >= kMaxWedgesPerVertex)
        throw EncodeError("vertex " + std::to_string(kept[v]) + ": more than " + std::to_string(kMaxWedgesPerVertex) +
                          " distinct attribute values at its corners");
      if (x == 0) ++seam_vertices;
      ex.insert(ex.end(), r.begin(), r.end());
      ++extras;
    }
    a.corner_wedge[c] = (uint8_t)(x + 1);
  }
  if (extras) {
    a.flags |= kFlagWedges;
    if (opt.wedge_repeats) a.flags |= kFlagWedgeRepeats;  // header bit 17
    // Header bit 21: only where a level comes after the base (a single-level stream codes every
    // corner once).
    if (opt.wedge_history && opt.progressive) a.flags |= kFlagWedgeHistory;
    // Header bit 18: normals at the finest level with seams too.
    if (normals && !opt.coarse_normals_coded) a.flags |= kFlagNormalsLast | kFlagSeamNormals;
    a.xoff.assign(V + 1, 0);
    for (size_t v = 0; v < V; ++v) {
      a.xoff[v + 1] = a.xoff[v] + (uint32_t)(extra[v].size() / S);
      a.xval.insert(a.xval.end(), extra[v].begin(), extra[v].end());
    }
    notes.push_back("attribute seams: " + std::to_string(seam_vertices) + " vertices carry " + std::to_string(extras) +
                    " more value(s) than one per vertex (wedges; exports duplicate them)");
  } else {
    a.corner_wedge.clear();
    if (normals && !opt.coarse_normals_coded) a.flags |= kFlagNormalsLast;
  }
  for (uint32_t ci = 0; ci < a.L.count; ++ci) {
    const AttrChannel& ch = a.L.ch[ci];
    a.descriptor.push_back((uint8_t)ch.bits);
    if (ch.kind == kAttrUV) {
      put_f32(a.descriptor, ch.min[0]);
      put_f32(a.descriptor, ch.min[1]);
      put_f32(a.descriptor, ch.step[0]);
      put_f32(a.descriptor, ch.step[1]);
    }
  }
  return a;
}

std::vector<uint32_t> wedge_charts(const std::vector<uint32_t>& tris, const std::vector<uint8_t>& wedge, uint32_t V) {
  const uint32_t T = (uint32_t)(tris.size() / 3);
  std::vector<uint32_t> off((size_t)V + 1), list(3 * (size_t)T), chart(T);
  build_incidence(tris.data(), T, V, off.data(), list.data());
  std::iota(chart.begin(), chart.end(), 0u);
  auto find = [&](uint32_t i) {
    while (chart[i] != i) i = chart[i] = chart[chart[i]];
    return i;
  };
  auto wedge_at = [&](uint32_t i, uint32_t v) {
    for (int j = 0; j < 3; ++j)
      if (tris[3 * (size_t)i + j] == v) return wedge[3 * (size_t)i + j];
    return (uint8_t)0;
  };
  for (uint32_t i = 0; i < T; ++i)
    for (int j = 0; j < 3; ++j) {
      const uint32_t u = tris[3 * (size_t)i + j], w = tris[3 * (size_t)i + (j + 1) % 3];
      for (uint32_t e = off[u]; e < off[u + 1]; ++e) {
        const uint32_t i2 = list[e];
        const uint32_t* p2 = &tris[3 * (size_t)i2];
        if (i2 <= i || (p2[0] != w && p2[1] != w && p2[2] != w)) continue;
        if (wedge_at(i, u) != wedge_at(i2, u) || wedge_at(i, w) != wedge_at(i2, w)) continue;
        const uint32_t a = find(i), b = find(i2);
        if (a != b) chart[std::max(a, b)] = std::min(a, b);
      }
    }
  for (uint32_t i = 0; i < T; ++i) chart[i] = find(i);
  return chart;
}

std::vector<std::vector<uint32_t>> vertex_uv_charts(const Mesh& mesh, const AttrSet& a, const std::vector<uint32_t>& compact,
                                                    uint32_t V) {
  const AttrChannel* uv = nullptr;
  for (uint32_t i = 0; i < a.L.count; ++i)
    if (a.L.ch[i].kind == kAttrUV) uv = &a.L.ch[i];
  const uint32_t S = a.L.comps;
  auto rec = [&](uint32_t k, uint32_t x) { return x == 0 ? &a.val[(size_t)k * S] : &a.xval[(size_t)(a.xoff[k] + x - 1) * S]; };
  std::vector<uint32_t> kt;
  std::vector<uint8_t> kw;  // each corner's wedge, or its vertex's first wedge with the same uvs
  for (size_t c = 0; c + 2 < mesh.triangles.size(); c += 3) {
    if (a.corner_wedge[c] == 0xFF) continue;
    for (int j = 0; j < 3; ++j) {
      const uint32_t k = compact[mesh.triangles[c + j]];
      uint8_t x = a.corner_wedge[c + j];
      for (uint8_t y = 0; uv && y < x; ++y)
        if (std::memcmp(rec(k, y) + uv->offset, rec(k, x) + uv->offset, 2 * uv->comps) == 0) {
          x = y;
          break;
        }
      kt.push_back(k);
      kw.push_back(x);
    }
  }
  const std::vector<uint32_t> chart = wedge_charts(kt, kw, V);
  std::vector<std::vector<uint32_t>> out(V);
  for (size_t c = 0; c < kt.size(); ++c) out[kt[c]].push_back(chart[c / 3]);
  for (std::vector<uint32_t>& x : out) {
    std::sort(x.begin(), x.end());
    x.erase(std::unique(x.begin(), x.end()), x.end());
  }
  return out;
}

namespace {

// Chooses the wedge of every corner of a level whose vertex has several (WedgeSource).
struct WedgeChooser {
  const AttrSet& a;
  const WedgeSource& ws;
  std::vector<std::pair<std::array<uint32_t, 3>, uint32_t>> keyed;  // rotated input triangles, sorted
  std::vector<uint32_t> off, list;                                  // the input triangles of each vertex
  std::vector<uint32_t> used;                                       // the level that matched an input triangle
  WedgeChooser(const AttrSet& a_, const WedgeSource& ws_, uint32_t V) : a(a_), ws(ws_) {
    const uint32_t T = (uint32_t)(ws.tris.size() / 3);
    keyed.resize(T);
    for (uint32_t i = 0; i < T; ++i) keyed[i] = {rotated(&ws.tris[3 * (size_t)i]), i};
    std::sort(keyed.begin(), keyed.end());
    off.resize((size_t)V + 1);
    list.resize(3 * (size_t)T);
    build_incidence(ws.tris.data(), T, V, off.data(), list.data());
    used.assign(T, UINT32_MAX);
    chart = wedge_charts(ws.tris, ws.wedge, V);
  }
  std::vector<uint32_t> chart;  // per input triangle, its chart (wedge_charts)
  static std::array<uint32_t, 3> rotated(const uint32_t* p) {
    const int m = (p[1] < p[0] && p[1] < p[2]) ? 1 : (p[2] < p[0] && p[2] < p[1]) ? 2 : 0;
    return {p[m], p[(m + 1) % 3], p[(m + 2) % 3]};
  }
  bool multi(uint32_t v) const { return a.xoff[v + 1] != a.xoff[v]; }
  uint8_t wedge_in(uint32_t i, uint32_t v) const {
    for (int j = 0; j < 3; ++j)
      if (ws.tris[3 * (size_t)i + j] == v) return ws.wedge[3 * (size_t)i + j];
    return 0;
  }
  void centroid(const uint32_t* p, double* c) const {
    for (int k = 0; k < 3; ++k)
      c[k] = ((double)ws.q[3 * (size_t)p[0] + k] + ws.q[3 * (size_t)p[1] + k] + ws.q[3 * (size_t)p[2] + k]) / 3.0;
  }
  void choose(const uint32_t* idx, uint32_t nt, uint32_t level, std::vector<uint8_t>& cw, const uint32_t* loff,
              const uint32_t* llist) {
    cw.assign(3 * (size_t)nt, 0);
    // The wedge attr_code_wedges predicts for corner j of t (kNoWedge: none).
    const AttrStar star = csr_star(idx, loff, llist);
    auto predicted = [&](uint32_t t, int j) -> uint32_t {
      uint32_t wa, wb;
      uint64_t visits = 0;
      attr_edge_wedges(star, cw.data(), t, (uint32_t)j, &wa, &wb, &visits);
      return wa != kNoWedge ? wa : wb;
    };
    for (uint32_t t = 0; t < nt; ++t) {
      const uint32_t* p = idx + 3 * (size_t)t;
      if (!multi(p[0]) && !multi(p[1]) && !multi(p[2])) continue;
      // A triangle of the input: its corners' own wedges.
      const auto key = rotated(p);
      auto it = std::lower_bound(keyed.begin(), keyed.end(), std::make_pair(key, 0u));
      for (; it != keyed.end() && it->first == key; ++it)
        if (used[it->second] != level) break;
      if (it != keyed.end() && it->first == key) {
        used[it->second] = level;
        for (int j = 0; j < 3; ++j) cw[3 * (size_t)t + j] = wedge_in(it->second, p[j]);
        continue;
      }
      // Else one chart for the whole triangle where its corners allow it (a triangle whose
      // corners took wedges of different charts would stretch the texture across the atlas):
      // the chart that most corners have among the input triangles around them, ties to the
      // higher sum of their best scores; in it each corner the input triangle of that chart
      // that scores best. A corner without that chart: its own best triangle.
      double ct[3];
      centroid(p, ct);
      cand.clear();
      for (int j = 0; j < 3; ++j) {
        const uint32_t v = p[j], na = p[(j + 1) % 3], nb = p[(j + 2) % 3];
        double d[3], dl = 0;
        for (int k = 0; k < 3; ++k) {
          d[k] = ct[k] - ws.q[3 * (size_t)v + k];
          dl += d[k] * d[k];
        }
        for (uint32_t e = off[v]; e < off[v + 1]; ++e) {
          const uint32_t i = list[e];
          const uint32_t* ip = &ws.tris[3 * (size_t)i];
          double ci[3], cl = 0, dot = 0;
          centroid(ip, ci);
          for (int k = 0; k < 3; ++k) {
            ci[k] -= ws.q[3 * (size_t)v + k];
            cl += ci[k] * ci[k];
            dot += ci[k] * d[k];
          }
          double score = (dl > 0 && cl > 0) ? dot / std::sqrt(dl * cl) : 0.0;
          for (int k = 0; k < 3; ++k)
            if (ip[k] == na || ip[k] == nb) score += 4.0;
          cand.push_back({chart[i], j, score, wedge_in(i, v)});
        }
      }
      // Per corner its best candidate overall, and per (chart, corner) the best one.
      std::sort(cand.begin(), cand.end(), [](const Cand& x, const Cand& y) {
        return x.chart != y.chart ? x.chart < y.chart : x.corner != y.corner ? x.corner < y.corner : x.score > y.score;
      });
      const Cand* own[3] = {nullptr, nullptr, nullptr};
      for (const Cand& c : cand)
        if (!own[c.corner] || c.score > own[c.corner]->score) own[c.corner] = &c;
      size_t best_at = cand.size();
      int best_n = 0;
      double best_s = -INFINITY;
      for (size_t b = 0; b < cand.size();) {
        size_t e = b;
        int n = 0;
        double sum = 0;
        while (e < cand.size() && cand[e].chart == cand[b].chart) {
          if (e == b || cand[e].corner != cand[e - 1].corner) ++n, sum += cand[e].score;  // (first: the best)
          ++e;
        }
        if (n > best_n || (n == best_n && sum > best_s)) best_n = n, best_s = sum, best_at = b;
        b = e;
      }
      for (int j = 0; j < 3; ++j) {
        if (!multi(p[j])) continue;
        const Cand* pick = nullptr;
        for (size_t e = best_at; e < cand.size() && cand[e].chart == cand[best_at].chart; ++e)
          if (cand[e].corner == j) {
            pick = &cand[e];
            break;
          }
        if (pick) {
          cw[3 * (size_t)t + j] = pick->wedge;
          continue;
        }
        // Not in that chart: the triangle spans charts whatever this corner takes, so the wedge
        // the code predicts (the neighbour's across an edge: one chart with it), else its own
        // best triangle's.
        const uint32_t w = predicted(t, j);
        cw[3 * (size_t)t + j] = w != kNoWedge ? (uint8_t)w : own[j] ? own[j]->wedge : 0;
      }
    }
  }
  struct Cand {
    uint32_t chart;
    int corner;
    double score;
    uint8_t wedge;
  };
  std::vector<Cand> cand;
};

}  // namespace

std::vector<std::vector<uint8_t>> code_attribute_levels(const std::vector<uint8_t>& stream, const AttrSet& a,
                                                        int predictor, std::vector<std::vector<uint8_t>>* bytes,
                                                        const WedgeSource* wsrc, uint32_t* max_predictor,
                                                        NormalParts* parts) {
  if (max_predictor) *max_predictor = 0;
  if (parts) {
    parts->sections.clear();
    parts->bytes.clear();
    parts->counts.clear();
  }
  strata_header h;
  size_t need = 0, wsz = 0;
  if (strata_peek_header(stream.data(), stream.size(), &h, &need) != STRATA_OK ||
      strata_decoder_workspace_size(&h, &wsz) != STRATA_OK)
    throw EncodeError("internal error: attributes: the stream header does not parse");
  std::unique_ptr<uint8_t, decltype(&std::free)> ws(
      (uint8_t*)std::aligned_alloc(STRATA_WORKSPACE_ALIGN, (wsz + 15) & ~(size_t)15), &std::free);
  strata_decoder* d = nullptr;
  if (strata_decoder_init(ws.get(), wsz, &h, &d) != STRATA_OK) throw EncodeError("internal error: attributes: decoder init");
  const uint32_t V = h.vertex_count, T = h.triangle_count;
  std::vector<float> pos(3 * (size_t)V);
  std::vector<uint16_t> q(3 * (size_t)V);
  std::vector<uint32_t> idx(3 * (size_t)T), off((size_t)V + 1), list(3 * (size_t)T);
  AttrModels md;
  md.init();
  WedgeModels wm;
  wm.init();
  const bool seams = a.wedges();
  if (seams && (!wsrc || a.xoff.size() != (size_t)V + 1)) throw EncodeError("internal error: attributes: no wedge source");
  std::unique_ptr<WedgeChooser> chooser(seams ? new WedgeChooser(a, *wsrc, V) : nullptr);
  std::vector<uint8_t> cw;
  // Header bit 21: the decoder's wedge history (attr.h), which the encoder stores into once a
  // level's section is final (the trials code the same level over and over).
  const bool history = seams && (a.flags & kFlagWedgeHistory);
  std::vector<uint8_t> hcw(history ? 3 * (size_t)T : 0, kWedgeUncoded), htag(history ? 3 * (size_t)T : 0, 0);
  uint32_t level = 0;
  std::vector<std::vector<uint8_t>> sections;
  const uint64_t work_limit = attr_work_limit(V, T);
  uint32_t prev = 0;
  size_t at = 0;
  for (;;) {
    strata_status s = strata_decoder_step(d);
    if (s == STRATA_END) break;
    if (s == STRATA_NEED_INPUT) {
      size_t used = 0;
      s = strata_decoder_feed(d, stream.data() + at, stream.size() - at, &used);
      if (strata_is_error(s) || (used == 0 && at == stream.size()))
        throw EncodeError("internal error: attributes: the stream does not decode");
      at += used;
      continue;
    }
    if (s != STRATA_LEVEL_READY) throw EncodeError(std::string("internal error: attributes: ") + strata_status_name(s));
    strata_mesh_view view{};
    view.positions = pos.data();
    view.vertex_capacity = V;
    view.indices = idx.data();
    view.index_size = 4;
    view.triangle_capacity = T;
    if (strata_decoder_export(d, &view, q.data()) != STRATA_OK) throw EncodeError("internal error: attributes: export");
    const uint32_t nv = view.vertex_count, nt = view.triangle_count;
    build_incidence(idx.data(), nt, nv, off.data(), list.data());
    const AttrStar star = csr_star(idx.data(), off.data(), list.data());
    if (seams) chooser->choose(idx.data(), nt, level, cw, off.data(), list.data());
    // kFlagNormalsLast: the levels before the last code only the normals' orientation, the last
    // one every vertex's normal (or, in normals packets, the parts after it).
    const bool last_level = level + 1 == h.level_count;
    const uint32_t level_nmode =
        !(a.flags & kFlagNormalsLast) ? kNormalsCoded : last_level ? kNormalsAll : kNormalsPreview;
    ++level;
    // One section (or a trial of one channel): with seams the wedges' code, else attr_code. The
    // normals packets' sections: from the cursor K, n vertices (kNormalsOnly).
    auto code = [&](ConnEncCoder& c, const AttrLayout& lay, AttrModels& am, WedgeModels& wmod, uint32_t* pp,
                    uint64_t* work, uint32_t mode, AttrCursor* K = nullptr, uint32_t n = 0) {
      WedgeView W{const_cast<uint16_t*>(a.val.data()), seams ? const_cast<uint16_t*>(a.xval.data()) : nullptr,
                  seams ? const_cast<uint32_t*>(a.xoff.data()) : nullptr, seams ? cw.data() : nullptr, a.L.comps,
                  seams && (a.flags & kFlagWedgeRepeats) ? &wmod.rep : nullptr};
      if (history) {
        W.hcw = hcw.data();
        W.htag = htag.data();
      }
      if (K) {
        bool done = false;
        uint32_t part_end = kNone;
        uint64_t budget = kUnlimited;
        return attr_code_normal_part(c, star, q.data(), lay, am, W, nv, pp, work, work_limit, *K, n, &done, &part_end,
                                     &budget);
      }
      if (!seams)
        return attr_code(c, star, q.data(), lay, am, const_cast<uint16_t*>(a.val.data()), prev, nv, pp, work, work_limit, mode);
      return attr_code_wedges(c, star, nt, q.data(), lay, am, wmod, W, a.xoff[V], prev, nv, pp, work, work_limit, mode);
    };
    // Per channel, the predictor that codes this level's vertices in the fewest bits (nmode: how
    // the section codes the normals; kNormalsOnly: the normals packets, from vertex 0).
    // Returns the chosen predictors' cost in bits.
    auto choose = [&](uint32_t nmode, uint32_t* preds) {
      double total = 0;
      const uint32_t coded_first = nmode >= kNormalsAll ? 0 : prev;  // the values coded start here (at most)
      for (uint32_t ci = 0; ci < a.L.count; ++ci) {
        AttrLayout one = a.L;
        one.count = 1;
        one.ch[0] = a.L.ch[ci];
        double best = INFINITY;
        const uint32_t kind = a.L.ch[ci].kind;
        if (nmode == kNormalsOnly && kind != kAttrNormal) continue;
        // A preview's orientation: the one whose predictions are nearer the input's normals.
        const bool preview = nmode == kNormalsPreview && kind == kAttrNormal;
        for (uint32_t p = 0; p < kAttrPredCount; ++p) {
          const bool normal_only = attr_pred_geometric(p);
          // (6 and 7 differ from 2 and 3 only with seams, and not in a preview)
          if ((p == kAttrPredNormalStar || p == kAttrPredNormalStarNeg) && (preview || (!seams && predictor < 0))) continue;
          if (normal_only && kind != kAttrNormal) continue;
          if ((p == kAttrPredTexture || p == kAttrPredFit) && kind != kAttrUV) continue;
          if (preview && !normal_only) continue;
          // A fixed predictor that does not apply to the channel (the normal ones elsewhere than
          // on normals, the texture and fit ones elsewhere than on uvs): the mean there.
          const bool fits =
              predictor < 0 || (attr_pred_geometric((uint32_t)predictor) ? kind == kAttrNormal
                                : predictor == (int)kAttrPredTexture || predictor == (int)kAttrPredFit ? kind == kAttrUV
                                                                                                       : true);
          if (predictor >= 0 && !preview && p != (fits ? (uint32_t)predictor : (uint32_t)kAttrPredMean)) continue;
          AttrModels trial = md;
          WedgeModels wtrial = wm;
          std::vector<uint8_t> buf(64 + 4 * (size_t)(nv - coded_first) * a.L.comps);
          ConnEncCoder c;
          c.rc.init(buf.data(), buf.size());
          c.rc.cost_acc = &c.cost;
          uint64_t work = 0;
          uint32_t pp[1] = {p};
          // (a normals packets' trial: one run of every vertex, as a packet codes it)
          AttrCursor K;
          K.init();
          const uint32_t mode = preview ? kNormalsCoded : nmode;
          if (code(c, one, trial, wtrial, pp, &work, mode, nmode == kNormalsOnly ? &K : nullptr, nv) != STRATA_OK) continue;
          if (c.cost < best) {
            best = c.cost;
            preds[ci] = p;
          }
        }
        if (best < INFINITY) total += best;
      }
      return total;
    };
    // One section, range coded (sec) and its byte form (into bytes): the models go on.
    auto section = [&](const uint32_t* preds, uint32_t nmode, size_t cap, std::vector<uint8_t>* form_out,
                       AttrCursor* K = nullptr, uint32_t n = 0) {
      std::vector<uint8_t> sec;
      for (;;) {
        sec.assign(cap, 0);
        ConnEncCoder c;
        c.rc.init(sec.data(), sec.size());
        ByteForm form;
        if (form_out) form.attach(c);
        AttrModels m2 = md;
        WedgeModels w2 = wm;
        AttrCursor K2;
        if (K) K2 = *K;
        uint32_t pp[kAttrKinds] = {preds[0], preds[1], preds[2]};
        uint64_t work = 0;
        const strata_status cs = code(c, a.L, m2, w2, pp, &work, nmode, K ? &K2 : nullptr, n);
        if (cs == STRATA_E_LIMIT) throw EncodeError("the mesh's attribute seams need more work per level than a decoder allows");
        if (cs != STRATA_OK) throw EncodeError(std::string("internal error: attributes: ") + strata_status_name(cs));
        const size_t got = c.rc.finish();
        if (c.rc.overflow) {
          cap = got + got / 4 + 1024;
          continue;
        }
        sec.resize(got);
        md = m2;
        wm = w2;
        if (K) *K = K2;
        if (max_predictor)
          for (uint32_t ci = 0; ci < a.L.count; ++ci) *max_predictor = std::max(*max_predictor, preds[ci]);
        if (form_out) *form_out = form.take();
        return sec;
      }
    };
    const size_t cap = 64 + 4 * (size_t)(nv - (level_nmode == kNormalsAll ? 0 : prev)) * a.L.comps + (seams ? 3 * (size_t)nt : 0);
    uint32_t preds[kAttrKinds] = {0, 0, 0};
    choose(level_nmode, preds);
    const AttrModels md_before = md;
    const WedgeModels wm_before = wm;
    std::vector<uint8_t> form;
    std::vector<uint8_t> sec = section(preds, level_nmode, cap, bytes ? &form : nullptr);
    // Normals packets (2.12): the finest level's packet over the budget, the normals in parts.
    if (level_nmode == kNormalsAll && parts && parts->budget &&
        parts->finest_bytes + kMaxLevelPrefixBytes + sec.size() > parts->budget) {
      md = md_before;
      wm = wm_before;
      choose(kNormalsPreview, preds);
      sec = section(preds, kNormalsPreview, cap, bytes ? &form : nullptr);
      uint32_t npred[kAttrKinds] = {preds[0], preds[1], preds[2]};
      const double all_bytes = choose(kNormalsOnly, npred) / 8;  // the whole run in one packet
      const AttrModels md_parts = md;
      const WedgeModels wm_parts = wm;
      // Parts of an equal share of the vertices, each within the budget (a smaller share when
      // one is not).
      AttrCursor K;
      const size_t budget = parts->budget;
      bool fits = false;
      for (double share = 0.9; !fits && share > 1e-3; share *= 0.8) {
        const uint32_t per =
            (uint32_t)std::max<double>(1.0, std::floor((double)nv * share * (double)budget / std::max(all_bytes, 1.0)));
        md = md_parts;
        wm = wm_parts;
        K.init();
        parts->sections.clear();
        parts->bytes.clear();
        parts->counts.clear();
        fits = true;
        for (uint32_t at = 0; at < nv && fits; at += parts->counts.back()) {
          const uint32_t n = std::min(per, nv - at);
          std::vector<uint8_t> pf;
          parts->sections.push_back(section(npred, kNormalsOnly, 64 + 4 * (size_t)n * a.L.comps + (seams ? 8 * (size_t)n : 0),
                                            bytes ? &pf : nullptr, &K, n));
          parts->bytes.push_back(std::move(pf));
          parts->counts.push_back(n);
          fits = parts->sections.back().size() <= budget || n == 1;
        }
        if (K.v != nv && fits) throw EncodeError("internal error: the normals packets do not end");
      }
      if (!fits) throw EncodeError("internal error: no normals parts fit the packet budget");
    }
    if (bytes) bytes->push_back(std::move(form));
    sections.push_back(std::move(sec));
    if (history) {  // what the decoder's history holds after this level
      const WedgeView H{nullptr, nullptr, nullptr, nullptr, 0, nullptr, hcw.data(), htag.data()};
      for (size_t c = 0; c < 3 * (size_t)nt; ++c)
        if (chooser->multi(idx[c])) wedge_history_store(H, c, idx[c], cw[c]);
    }
    prev = nv;
  }
  if (prev != V || sections.size() != h.level_count) throw EncodeError("internal error: attributes: the levels do not reach the input");
  return sections;
}

}  // namespace strata
