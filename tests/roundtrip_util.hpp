// Test helper: the exact round-trip check every codec test uses.
#pragma once

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "decode_util.hpp"
#include "strata/encoder.hpp"

namespace testutil {

using Tri = std::array<uint32_t, 3>;
inline Tri canonical(uint32_t a, uint32_t b, uint32_t c) {
  if (b < a && b < c) return {b, c, a};
  if (c < a && c < b) return {c, a, b};
  return {a, b, c};
}

// Full check of one mesh with the given options: the stream decodes to the input's oriented
// triangles (as a multiset, renumbered by EncodeStats::new_index) and to its positions within
// half a step. Returns the stream (and the stats in *stats_out).
inline std::vector<uint8_t> check_round_trip(const strata::Mesh& m, const strata::EncodeOptions& opt,
                                             strata::EncodeStats* stats_out = nullptr) {
  strata::EncodeStats st;
  std::vector<uint8_t> s = strata::encode(m, opt, &st);
  Decoded d = decode(s);
  REQUIRE(d.status == STRATA_OK);
  // Expected: the input's oriented triangles without degenerate ones, renumbered.
  std::vector<Tri> want, got;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    uint32_t a = m.triangles[3 * t], b = m.triangles[3 * t + 1], c = m.triangles[3 * t + 2];
    if (a == b || b == c || a == c) continue;
    want.push_back(canonical(st.new_index[a], st.new_index[b], st.new_index[c]));
  }
  // With seams the output vertices are wedges: their stream vertices are what the input names.
  const std::vector<uint32_t>& src = d.sources;
  for (size_t t = 0; t < d.indices.size() / 3; ++t)
    got.push_back(canonical(src[d.indices[3 * t]], src[d.indices[3 * t + 1]], src[d.indices[3 * t + 2]]));
  std::sort(want.begin(), want.end());
  std::sort(got.begin(), got.end());
  REQUIRE(got.size() == want.size());
  REQUIRE(got == want);
  // Positions within half a step (plus float rounding of min + q * step).
  const double step = d.h.position_step;
  std::vector<uint32_t> out_of(d.h.vertex_count, UINT32_MAX);  // a stream vertex's first output vertex
  for (size_t o = src.size(); o-- > 0;) out_of[src[o]] = (uint32_t)o;
  double worst = 0;
  for (size_t i = 0; i < m.vertex_count(); ++i) {
    uint32_t n = st.new_index[i];
    if (n == UINT32_MAX) continue;
    REQUIRE(out_of[n] != UINT32_MAX);
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, std::abs((double)d.positions[3 * (size_t)out_of[n] + k] - m.positions[3 * i + k]));
  }
  // Output vertices of one stream vertex share its position exactly.
  for (size_t o = 0; o < src.size(); ++o)
    for (int k = 0; k < 3; ++k) REQUIRE(d.positions[3 * o + k] == d.positions[3 * (size_t)out_of[src[o]] + k]);
  CHECK(worst <= 0.5 * step * (1 + 1e-4) + 1e-6);
  CHECK(d.h.vertex_count == st.vertices);
  CHECK(d.h.workspace_bytes == st.workspace_bytes);
  if (stats_out) *stats_out = std::move(st);
  return s;
}

// A format feature's two streams of one mesh: encoded without it (0) and with it (1), both
// round trips checked, every level of the two decoding alike (same_decode: the mesh, its
// attributes, geomorph starts and wedge sources).
struct FeaturePair {
  std::vector<uint8_t> s[2];
  strata::EncodeStats st[2];
  Decoded d[2];  // the finest levels
};
template <class Set>
FeaturePair encode_both_ways(const strata::Mesh& m, bool preserve_topology, Set set) {
  FeaturePair f;
  for (int on = 0; on < 2; ++on) {
    strata::EncodeOptions o;
    o.preserve_topology = preserve_topology;
    set(o, on != 0);
    f.s[on] = testutil::check_round_trip(m, o, &f.st[on]);
    f.d[on] = decode(f.s[on]);
    REQUIRE(f.d[on].status == STRATA_OK);
  }
  REQUIRE(f.d[0].h.level_count == f.d[1].h.level_count);
  for (uint32_t k = 0; k < f.d[1].h.level_count; ++k) {
    same_decode(decode(f.s[0], f.s[0].size(), k), decode(f.s[1], f.s[1].size(), k));
  }
  return f;
}

}  // namespace testutil
