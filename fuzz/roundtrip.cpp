// fuzz_roundtrip: bytes -> a small triangle set (roundtrip_input.h) -> strata::encode ->
// strata_decode (C API, exact-size buffers) -> exact comparison.
//
// Checks (abort on violation):
// - encode throws strata::EncodeError only when no triangle has three distinct indices or
//   the bounding box reaches the edge of the float range (then its grid is not finite), and
//   always when no triangle has three distinct indices;
// - encoding twice gives the same bytes;
// - EncodeStats::new_index maps the referenced input vertices one-to-one onto [0, V) and
//   the unreferenced ones to UINT32_MAX; the header counts are V and the kept triangles;
// - the decoded multiset of oriented triangles (each rotated so that its smallest index is
//   first) is the input's, without its degenerate triangles, mapped through new_index;
// - every decoded position is finite and within half a quantization step of its input
//   position, plus 1e-6 relative slack for the float evaluation of min + q * step;
// - every level (strata_decode_ex, max_level = i) has the counts and the stream bytes that
//   EncodeStats::levels states, level 0 the base counts, and valid indices;
// - a stream with a packet over 256 bytes, encoded again with max_packet_bytes 256, passes the
//   checks above with every packet within the bound, or is refused with a message that names
//   the bound.
// fuzz_roundtrip_seams (STRATA_FUZZ_SEAMS): the same meshes with per-corner uvs, one chart per
// triangle from its corner_hi (roundtrip_input.h), seams where a vertex's triangles differ,
// and per-corner face normals (hard edges everywhere) when corner_hi[1] is odd. Checks, after
// the encode ones above: the finest level's output vertices map onto the stream vertices and
// its triangles onto the input's, each decoded triangle carrying an unused input triangle's
// corner values (uvs within 1e-3, normals within 0.02); on every level the wedges of a vertex
// share its position and every corner carries one of its vertex's input uvs.
#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <vector>

#include "fuzz_check.h"
#include "roundtrip_input.h"
#include "strata/decoder.h"
#include "strata/encoder.hpp"

namespace {

using Tri = std::array<uint32_t, 3>;

Tri canonical(uint32_t a, uint32_t b, uint32_t c) {
  if (b < a && b < c) return {b, c, a};
  if (c < a && c < b) return {c, a, b};
  return {a, b, c};
}

// Is the bounding box of the used vertices at (or within 0.1% of) the edge of the float
// range, so that its grid cannot be represented?
bool beyond_float_range(const strata::Mesh& m, const std::vector<bool>& used) {
  double mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < used.size(); ++i)
    if (used[i])
      for (int k = 0; k < 3; ++k) {
        mn[k] = std::min(mn[k], (double)m.positions[3 * i + k]);
        mx[k] = std::max(mx[k], (double)m.positions[3 * i + k]);
      }
  const double extent = std::max({mx[0] - mn[0], mx[1] - mn[1], mx[2] - mn[2]});
  const double edge = 0.999 * (double)FLT_MAX;
  for (int k = 0; k < 3; ++k)
    if (extent > edge || std::fabs(mn[k] + extent) > edge) return true;
  return false;
}

struct Free {
  void operator()(void* p) const { std::free(p); }
};

constexpr size_t kPacketBound = 256;  // the smallest --max-packet-bytes

#ifdef STRATA_FUZZ_SEAMS
// The rotation r with canonical(p[0], p[1], p[2]) == (p[r], p[r + 1], p[r + 2]).
int rotation(const uint32_t* p) { return (p[1] < p[0] && p[1] < p[2]) ? 1 : (p[2] < p[0] && p[2] < p[1]) ? 2 : 0; }

double squash(double v) { return std::isfinite(v) ? 0.5 + 0.5 * v / (1.0 + std::fabs(v)) : 0.5; }

void add_seams(strata::Mesh& m, const std::vector<uint8_t>& hi) {
  const size_t C = m.triangles.size();
  m.uvs = {};
  m.uvs.components = 2;
  m.uvs.corners.resize(C);
  const bool normals = hi.size() > 1 && (hi[1] & 1);
  if (normals) {
    m.normals = {};
    m.normals.components = 3;
    m.normals.corners.resize(C);
  }
  static const int kAxes[4][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 2}};
  for (size_t t = 0; 3 * t < C; ++t) {
    const int chart = hi[3 * t] % 4;
    const float* a = &m.positions[3 * (size_t)m.triangles[3 * t]];
    const float* b = &m.positions[3 * (size_t)m.triangles[3 * t + 1]];
    const float* c = &m.positions[3 * (size_t)m.triangles[3 * t + 2]];
    double e[3], f[3];
    for (int k = 0; k < 3; ++k) e[k] = (double)b[k] - a[k], f[k] = (double)c[k] - a[k];
    double n[3] = {e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]};
    const double nl = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(nl > 0) || !std::isfinite(nl)) n[0] = n[1] = 0, n[2] = 1;
    else for (double& x : n) x /= nl;
    for (int j = 0; j < 3; ++j) {
      const float* x = &m.positions[3 * (size_t)m.triangles[3 * t + j]];
      m.uvs.corners[3 * t + j] = (uint32_t)(m.uvs.values.size() / 2);
      m.uvs.values.push_back((float)(0.25 * chart + 0.2 * squash(x[kAxes[chart][0]])));
      m.uvs.values.push_back((float)(0.5 * squash(x[kAxes[chart][1]])));
      if (normals) {
        m.normals.corners[3 * t + j] = (uint32_t)(m.normals.values.size() / 3);
        for (int k = 0; k < 3; ++k) m.normals.values.push_back((float)n[k]);
      }
    }
  }
}

bool near(const float* a, const float* b, int n, double tol) {
  for (int k = 0; k < n; ++k)
    if (!(std::fabs((double)a[k] - b[k]) <= tol)) return false;
  return true;
}

void check_seams(const strata::Mesh& m, const std::vector<uint8_t>& stream, const strata::EncodeStats& st) {
  const bool normals = m.normals.components == 3;
  strata_header h;
  size_t need = 0, ws_size = 0;
  FUZZ_CHECK(strata_peek_header(stream.data(), stream.size(), &h, &need) == STRATA_OK);
  FUZZ_CHECK(strata_workspace_size(&h, &ws_size) == STRATA_OK);
  const uint32_t V = h.vertex_count, W = h.output_vertex_count, T = h.triangle_count;
  FUZZ_CHECK(W >= V);
  std::unique_ptr<void, Free> ws(std::malloc(ws_size));
  FUZZ_CHECK(ws);
  // Per stream vertex its input corners' uvs; per input triangle (by its stream vertices,
  // canonical) the input triangles with it.
  std::vector<std::vector<const float*>> vertex_uvs(V);
  std::map<Tri, std::vector<size_t>> input;
  for (size_t t = 0; 3 * t < m.triangles.size(); ++t) {
    const uint32_t* p = &m.triangles[3 * t];
    if (p[0] == p[1] || p[1] == p[2] || p[0] == p[2]) continue;
    const uint32_t sv[3] = {st.new_index[p[0]], st.new_index[p[1]], st.new_index[p[2]]};
    for (int j = 0; j < 3; ++j) vertex_uvs[sv[j]].push_back(&m.uvs.values[2 * (size_t)m.uvs.corners[3 * t + j]]);
    input[canonical(sv[0], sv[1], sv[2])].push_back(t);
  }
  std::vector<float> pos(3 * (size_t)W), uv(2 * (size_t)W), nrm(3 * (size_t)W);
  std::vector<uint32_t> idx(3 * (size_t)T), src(W);
  for (uint32_t lv = 0; lv < h.level_count; ++lv) {
    strata_mesh_view v = {};
    v.positions = pos.data();
    v.vertex_capacity = W;
    v.indices = idx.data();
    v.index_size = 4;
    v.triangle_capacity = T;
    v.uvs = uv.data();
    v.normals = normals ? nrm.data() : nullptr;
    v.source_vertices = src.data();
    strata_decode_options o = {lv, 0};
    strata_decode_result r = {};
    FUZZ_CHECK(strata_decode_ex(stream.data(), stream.size(), ws.get(), ws_size, &o, &v, nullptr, &r) == STRATA_OK);
    const bool last = lv + 1 == h.level_count;
    FUZZ_CHECK(v.vertex_count <= W && v.triangle_count <= T);
    if (last) FUZZ_CHECK(v.vertex_count == W && v.triangle_count == T);
    std::vector<uint32_t> first(V, UINT32_MAX);
    for (uint32_t o2 = 0; o2 < v.vertex_count; ++o2) {
      FUZZ_CHECK(src[o2] < V);
      if (o2 > 0) FUZZ_CHECK(src[o2] >= src[o2 - 1]);  // a vertex's wedges are consecutive
      if (first[src[o2]] == UINT32_MAX) first[src[o2]] = o2;
      FUZZ_CHECK(near(&pos[3 * (size_t)o2], &pos[3 * (size_t)first[src[o2]]], 3, 0.0));
      FUZZ_CHECK(std::isfinite(uv[2 * (size_t)o2]) && std::isfinite(uv[2 * (size_t)o2 + 1]));
    }
    for (uint32_t c = 0; c < 3 * v.triangle_count; ++c) {
      FUZZ_CHECK(idx[c] < v.vertex_count);
      bool any = false;
      for (const float* u : vertex_uvs[src[idx[c]]]) any = any || near(u, &uv[2 * (size_t)idx[c]], 2, 1e-3);
      FUZZ_CHECK(any);
    }
    if (!last) continue;
    // The finest level: each decoded triangle is an unused input triangle with its corners'
    // values.
    std::map<Tri, std::vector<size_t>> left = input;
    for (uint32_t t = 0; t < T; ++t) {
      const uint32_t* o2 = &idx[3 * (size_t)t];
      const uint32_t sv[3] = {src[o2[0]], src[o2[1]], src[o2[2]]};
      auto it = left.find(canonical(sv[0], sv[1], sv[2]));
      FUZZ_CHECK(it != left.end() && !it->second.empty());
      const int rd = rotation(sv);
      bool found = false;
      for (size_t k = 0; k < it->second.size() && !found; ++k) {
        const size_t ti = it->second[k];
        uint32_t isv[3];
        for (int j = 0; j < 3; ++j) isv[j] = st.new_index[m.triangles[3 * ti + j]];
        const int ri = rotation(isv);
        bool ok = true;
        for (int j = 0; j < 3 && ok; ++j) {
          const size_t ci = 3 * ti + (ri + j) % 3;
          const uint32_t od = o2[(rd + j) % 3];
          ok = near(&m.uvs.values[2 * (size_t)m.uvs.corners[ci]], &uv[2 * (size_t)od], 2, 1e-3) &&
               (!normals || near(&m.normals.values[3 * (size_t)m.normals.corners[ci]], &nrm[3 * (size_t)od], 3, 0.02));
        }
        if (ok) {
          found = true;
          it->second.erase(it->second.begin() + (long)k);
        }
      }
      FUZZ_CHECK(found);
    }
  }
}
#endif

// The checks of one stream of m (the header's list above, after determinism).
void check_stream(const fuzz_roundtrip::Input& in, const strata::Mesh& m, const std::vector<Tri>& kept,
                  const std::vector<bool>& used, const strata::EncodeStats& st, const std::vector<uint8_t>& stream) {
  const size_t nv = m.vertex_count(), nt = m.triangle_count();
  // The vertex map.
  const uint32_t V = (uint32_t)std::count(used.begin(), used.end(), true), T = (uint32_t)kept.size();
  FUZZ_CHECK(st.vertices == V && st.triangles == T);
  FUZZ_CHECK(st.dropped_degenerate == nt - T && st.dropped_unreferenced == nv - V);
  FUZZ_CHECK(st.new_index.size() == nv);
  std::vector<bool> hit(V, false);
  for (size_t i = 0; i < nv; ++i) {
    const uint32_t n = st.new_index[i];
    if (!used[i]) {
      FUZZ_CHECK(n == UINT32_MAX);
      continue;
    }
    FUZZ_CHECK(n < V && !hit[n]);
    hit[n] = true;
  }
#ifdef STRATA_FUZZ_SEAMS
  check_seams(m, stream, st);
  return;
#endif

  // Decode with the C API, as an engine would, into exact-size buffers.
  strata_header h;
  size_t need = 0, ws_size = 0;
  FUZZ_CHECK(strata_peek_header(stream.data(), stream.size(), &h, &need) == STRATA_OK);
  FUZZ_CHECK(h.vertex_count == V && h.triangle_count == T && h.stream_bytes == stream.size());
  FUZZ_CHECK(h.position_bits == (uint32_t)in.position_bits);
  FUZZ_CHECK(h.level_count == st.levels.size() && h.level_count >= 1);
  FUZZ_CHECK(h.base_vertex_count == st.base_vertices && h.base_triangle_count == st.base_triangles);
  // No rounds and no contraction (a base of at most base_triangles, or --preserve-topology):
  // one level. (Without rounds a larger base is still contracted into levels.)
  if (!in.progressive || (in.max_rounds == 0 && st.contractions == 0)) FUZZ_CHECK(h.level_count == 1);
  FUZZ_CHECK(strata_workspace_size(&h, &ws_size) == STRATA_OK);
  std::unique_ptr<void, Free> ws(std::malloc(ws_size));
  std::unique_ptr<float, Free> pos((float*)std::malloc(sizeof(float) * 3 * V));
  std::unique_ptr<uint32_t, Free> idx((uint32_t*)std::malloc(sizeof(uint32_t) * 3 * T));
  FUZZ_CHECK(ws && pos && idx);
  FUZZ_CHECK(((uintptr_t)ws.get() & (STRATA_WORKSPACE_ALIGN - 1)) == 0);
  strata_mesh_view out = {};
  out.positions = pos.get();
  out.vertex_capacity = V;
  out.indices = idx.get();
  out.index_size = 4;
  out.triangle_capacity = T;
  FUZZ_CHECK(strata_decode(stream.data(), stream.size(), ws.get(), ws_size, &out) == STRATA_OK);
  FUZZ_CHECK(out.vertex_count == V && out.triangle_count == T);

  // Connectivity: exactly the input's oriented triangles.
  std::vector<Tri> expect, got;
  for (const Tri& t : kept) expect.push_back(canonical(st.new_index[t[0]], st.new_index[t[1]], st.new_index[t[2]]));
  for (uint32_t t = 0; t < T; ++t) {
    const uint32_t* p = idx.get() + 3 * (size_t)t;
    FUZZ_CHECK(p[0] < V && p[1] < V && p[2] < V);
    got.push_back(canonical(p[0], p[1], p[2]));
  }
  std::sort(expect.begin(), expect.end());
  std::sort(got.begin(), got.end());
  FUZZ_CHECK(got == expect);

  // Every level: the counts and bytes the encoder reported.
  for (uint32_t lv = 0; lv < h.level_count; ++lv) {
    const strata::LevelStats& ls = st.levels[lv];
    std::vector<float> lp(3 * ls.vertices);
    std::vector<uint32_t> li(3 * ls.triangles);
    strata_mesh_view lvw = {};
    lvw.positions = lp.data();
    lvw.vertex_capacity = (uint32_t)ls.vertices;
    lvw.indices = li.data();
    lvw.index_size = 4;
    lvw.triangle_capacity = (uint32_t)ls.triangles;
    strata_decode_options o = {lv, 0};
    strata_decode_result r = {};
    FUZZ_CHECK(strata_decode_ex(stream.data(), stream.size(), ws.get(), ws_size, &o, &lvw, nullptr, &r) == STRATA_OK);
    FUZZ_CHECK(r.level == lv && r.level_count == h.level_count && r.bytes_used == ls.bytes);
    FUZZ_CHECK(lvw.vertex_count == ls.vertices && lvw.triangle_count == ls.triangles);
    if (lv == 0) FUZZ_CHECK(ls.vertices == st.base_vertices && ls.triangles == st.base_triangles);
    for (uint32_t x : li) FUZZ_CHECK(x < ls.vertices);
    for (float f : lp) FUZZ_CHECK(std::isfinite(f));
  }
  FUZZ_CHECK(st.levels.back().vertices == V && st.levels.back().triangles == T && st.levels.back().bytes == stream.size());

  // Geometry: within half a step.
  const double step = h.position_step, grid = step * (double)((1u << h.position_bits) - 1);
  for (size_t i = 0; i < nv; ++i) {
    if (!used[i]) continue;
    const uint32_t n = st.new_index[i];
    for (int k = 0; k < 3; ++k) {
      const double p = m.positions[3 * i + k], d = pos.get()[3 * (size_t)n + k];
      FUZZ_CHECK(std::isfinite(d));
      const double slack = 1e-6 * (std::fabs(p) + std::fabs((double)h.position_min[k]) + grid) + 4e-45;
      if (!(std::fabs(d - p) <= 0.5 * step + slack)) {
        std::fprintf(stderr, "vertex %zu axis %d: input %.9g decoded %.9g step %.9g min %.9g\n", i, k, p, d, step,
                     (double)h.position_min[k]);
        FUZZ_CHECK(std::fabs(d - p) <= 0.5 * step + slack);
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz_roundtrip::Input in = fuzz_roundtrip::parse(data, size);
#ifdef STRATA_FUZZ_SEAMS
  strata::Mesh seamed = in.mesh;
  add_seams(seamed, in.corner_hi);
  const strata::Mesh& m = seamed;
#else
  const strata::Mesh& m = in.mesh;
#endif
  const size_t nv = m.vertex_count(), nt = m.triangle_count();

  std::vector<Tri> kept;
  std::vector<bool> used(nv, false);
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t a = m.triangles[3 * t], b = m.triangles[3 * t + 1], c = m.triangles[3 * t + 2];
    if (a == b || b == c || a == c) continue;
    kept.push_back({a, b, c});
    used[a] = used[b] = used[c] = true;
  }

  strata::EncodeOptions opt;
  opt.position_bits = in.position_bits;
  opt.verify = in.verify;
  opt.progressive = in.progressive;
  opt.max_rounds = in.max_rounds;
  opt.preserve_topology = in.preserve_topology;
  opt.base_triangles = in.base_triangles;
  strata::EncodeStats st;
  std::vector<uint8_t> stream;
  try {
    stream = strata::encode(m, opt, &st);
  } catch (const strata::EncodeError&) {
    // The two documented refusals: no triangle left, or a bounding box whose grid points
    // min + q * step cannot all be finite floats. Any other refusal is a bug.
    FUZZ_CHECK(kept.empty() || beyond_float_range(m, used));
    return 0;
  }
  FUZZ_CHECK(!kept.empty());
  {
    strata::EncodeStats st2;
    FUZZ_CHECK(strata::encode(m, opt, &st2) == stream);  // deterministic
  }

  check_stream(in, m, kept, used, st, stream);
  // A packet bound: the stream again with every packet at most kPacketBound bytes, which passes
  // the same checks, or a refusal that names the bound (a packet no cut makes smaller).
  if (st.max_packet_bytes > kPacketBound) {
    strata::EncodeOptions bo = opt;
    bo.max_packet_bytes = kPacketBound;
    strata::EncodeStats sb;
    std::vector<uint8_t> bounded;
    try {
      bounded = strata::encode(m, bo, &sb);
    } catch (const strata::EncodeError& e) {
      FUZZ_CHECK(std::strstr(e.what(), "--max-packet-bytes 256: ") != nullptr);
      return 0;
    }
    FUZZ_CHECK(sb.max_packet_bytes <= kPacketBound && sb.triangles == st.triangles);
    check_stream(in, m, kept, used, sb, bounded);
  }
  return 0;
}
