// Test helper: decode a stream (or a prefix of it) into vectors, through strata_decode_ex.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <vector>

#include "strata/decoder.h"

namespace testutil {

// The minor version the encoder writes for a stream with these header flags, when 2.0 to 2.3
// (`older`) has everything else it uses: 2.13 with wedge history, 2.12 with normals packets, 2.11 with layering parts, 2.10 with seam normals, 2.9 with star records, a primed base or wedge repeats, 2.8 with ring records, 2.7 with primed residuals, 2.6 with count contexts,
// 2.5 with compact inter-layer records, 2.4 with plane residuals or vertex placement.
inline uint32_t minor_for(uint32_t flags, uint32_t older) {
  if (flags & STRATA_FLAG_WEDGE_HISTORY) return 13;
  if (flags & STRATA_FLAG_NORMAL_PARTS) return 12;
  if (flags & STRATA_FLAG_LAYERING_PARTS) return 11;
  if (flags & STRATA_FLAG_SEAM_NORMALS) return 10;
  if (flags & (STRATA_FLAG_STAR_RECORDS | STRATA_FLAG_PRIMED_BASE | STRATA_FLAG_WEDGE_REPEATS)) return 9;
  if (flags & STRATA_FLAG_COMPACT_CONTRACTION) return 8;
  if (flags & STRATA_FLAG_PRIMED_RESIDUALS) return 7;
  if (flags & STRATA_FLAG_COUNT_CONTEXTS) return 6;
  if (flags & STRATA_FLAG_COMPACT_INTER) return 5;
  if (flags & (STRATA_FLAG_PLANE_RESIDUALS | STRATA_FLAG_VERTEX_PLACEMENT)) return 4;
  return older;
}

// The same, with the attribute predictors a stream uses (EncodeStats::attribute_max_predictor):
// 4 is 2.2's, 5 2.9's, 6 to 8 2.10's.
inline uint32_t minor_for(uint32_t flags, uint32_t older, uint32_t max_attr_pred) {
  const uint32_t m = minor_for(flags, older);
  const uint32_t p = max_attr_pred >= 6 ? 10 : max_attr_pred == 5 ? 9 : max_attr_pred == 4 ? 2 : 0;
  return m > p ? m : p;
}

struct AlignedBuf {
  void* p = nullptr;
  explicit AlignedBuf(size_t n) { p = std::aligned_alloc(STRATA_WORKSPACE_ALIGN, ((n ? n : 1) + 15) & ~(size_t)15); }
  ~AlignedBuf() { std::free(p); }
  AlignedBuf(const AlignedBuf&) = delete;
  AlignedBuf& operator=(const AlignedBuf&) = delete;
};

struct Decoded {
  strata_status status = STRATA_E_ARG;  // of peek_header, workspace_size or the decode
  strata_header h{};
  strata_decode_result res{};
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  std::vector<uint16_t> q;  // quantized positions
  uint32_t first_new = 0;   // the view's first_new_vertex
  std::vector<float> colors, normals, uvs;  // when the stream has them
  std::vector<float> parent_colors, parent_normals, parent_uvs;
  std::vector<float> parent_positions;  // the geomorph starts
  std::vector<uint32_t> sources;  // per output vertex, its stream vertex (seams duplicate vertices)
};

// Decodes data[0, size) up to max_level; with partial, a cut stream gives its last level.
// The output vectors are cut to the decoded counts. fill: when not null, every 32-bit word of
// the workspace holds *fill before the decode (what a caller's buffer held must not matter).
inline Decoded decode(const std::vector<uint8_t>& data, size_t size, uint32_t max_level = STRATA_ALL_LEVELS,
                      bool partial = false, const uint32_t* fill = nullptr) {
  Decoded d;
  size_t need = 0, ws = 0;
  d.status = strata_peek_header(data.data(), size, &d.h, &need);
  if (d.status != STRATA_OK) return d;
  d.status = strata_workspace_size(&d.h, &ws);
  if (d.status != STRATA_OK) return d;
  AlignedBuf buf(ws);
  if (fill)
    for (size_t i = 0; i < ws / 4; ++i) static_cast<uint32_t*>(buf.p)[i] = *fill;
  d.positions.resize(3 * (size_t)d.h.output_vertex_count);
  d.indices.resize(3 * (size_t)d.h.triangle_count);
  d.q.resize(3 * (size_t)d.h.output_vertex_count);
  strata_mesh_view v{};
  v.positions = d.positions.data();
  v.vertex_capacity = d.h.output_vertex_count;
  v.indices = d.indices.data();
  v.index_size = 4;
  v.triangle_capacity = d.h.triangle_count;
  d.sources.resize(d.h.output_vertex_count);
  v.source_vertices = d.sources.data();
  d.parent_positions.assign(3 * (size_t)d.h.output_vertex_count, -9.0f);
  v.parent_positions = d.parent_positions.data();
  const size_t cc = (d.h.flags & STRATA_FLAG_COLOR_ALPHA) ? 4 : 3, V = d.h.output_vertex_count;
  auto want = [&](uint32_t flag, size_t per, std::vector<float>& a, std::vector<float>& pa, float** pv, float** ppv) {
    if (!(d.h.flags & flag)) return;
    a.assign(per * V, -9.0f);
    pa.assign(per * V, -9.0f);
    *pv = a.data();
    *ppv = pa.data();
  };
  want(STRATA_FLAG_COLORS, cc, d.colors, d.parent_colors, &v.colors, &v.parent_colors);
  want(STRATA_FLAG_NORMALS, 3, d.normals, d.parent_normals, &v.normals, &v.parent_normals);
  want(STRATA_FLAG_UVS, 2, d.uvs, d.parent_uvs, &v.uvs, &v.parent_uvs);
  strata_decode_options o{max_level, partial ? 1u : 0u};
  d.status = strata_decode_ex(data.data(), size, buf.p, ws, &o, &v, d.q.data(), &d.res);
  d.first_new = v.first_new_vertex;
  d.positions.resize(3 * (size_t)v.vertex_count);
  d.indices.resize(3 * (size_t)v.triangle_count);
  d.q.resize(3 * (size_t)v.vertex_count);
  d.sources.resize(v.vertex_count);
  d.parent_positions.resize(3 * (size_t)v.vertex_count);
  for (auto* a : {&d.colors, &d.parent_colors}) if (!a->empty()) a->resize(cc * v.vertex_count);
  for (auto* a : {&d.normals, &d.parent_normals}) if (!a->empty()) a->resize(3 * (size_t)v.vertex_count);
  for (auto* a : {&d.uvs, &d.parent_uvs}) if (!a->empty()) a->resize(2 * (size_t)v.vertex_count);
  return d;
}

inline Decoded decode(const std::vector<uint8_t>& data) { return decode(data, data.size()); }

// Two decodes that must agree on every output (both OK, the same level, mesh, attributes,
// geomorph starts and wedge sources).
inline void same_decode(const Decoded& a, const Decoded& b) {
  REQUIRE(a.status == STRATA_OK);
  REQUIRE(b.status == STRATA_OK);
  CHECK(a.res.level == b.res.level);
  CHECK(a.indices == b.indices);
  CHECK(a.q == b.q);
  CHECK(a.positions == b.positions);
  CHECK(a.first_new == b.first_new);
  CHECK(a.parent_positions == b.parent_positions);
  CHECK(a.colors == b.colors);
  CHECK(a.normals == b.normals);
  CHECK(a.uvs == b.uvs);
  CHECK(a.parent_colors == b.parent_colors);
  CHECK(a.parent_normals == b.parent_normals);
  CHECK(a.parent_uvs == b.parent_uvs);
  CHECK(a.sources == b.sources);
}

}  // namespace testutil
