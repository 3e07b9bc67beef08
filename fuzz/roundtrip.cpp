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
//   EncodeStats::levels states, level 0 the base counts, and valid indices.
#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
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

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz_roundtrip::Input in = fuzz_roundtrip::parse(data, size);
  const strata::Mesh& m = in.mesh;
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
  return 0;
}
