// Progressive levels: every level is a valid mesh with the input's topology, levels grow,
// vertex numbering is stable, the finest level is the input, and a stream cut after a level
// decodes to exactly that level.
#include <catch2/catch.hpp>

#include <array>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <map>
#include <numeric>
#include <set>

#include "decode_util.hpp"
#include "small_mesh.hpp"
#include "contract.h"
#include "levels.h"
#include "meshgen.hpp"
#include "strata/decoder.h"
#include "strata/encoder.hpp"

namespace {

using Level = testutil::Decoded;

Level decode_level(const std::vector<uint8_t>& s, size_t size, uint32_t max_level, bool partial) {
  return testutil::decode(s, size, max_level, partial);
}

struct Topology {
  long components = 0, euler = 0, boundary_loops = 0;
  bool oriented = true;  // every edge with two triangles is used in opposite directions
  bool operator==(const Topology& o) const {
    return components == o.components && euler == o.euler && boundary_loops == o.boundary_loops && oriented == o.oriented;
  }
};

long find(std::vector<long>& p, long x) {
  while (p[x] != x) x = p[x] = p[p[x]];
  return x;
}

Topology topology(const std::vector<uint32_t>& idx) {
  Topology t;
  std::map<std::pair<uint32_t, uint32_t>, std::vector<int>> edges;  // undirected -> directions
  std::set<uint32_t> verts;
  for (size_t i = 0; i < idx.size(); i += 3)
    for (int j = 0; j < 3; ++j) {
      uint32_t a = idx[i + j], b = idx[i + (j + 1) % 3];
      verts.insert(a);
      edges[{std::min(a, b), std::max(a, b)}].push_back(a < b ? 1 : -1);
    }
  t.euler = (long)verts.size() - (long)edges.size() + (long)(idx.size() / 3);
  uint32_t n = verts.empty() ? 0 : *verts.rbegin() + 1;
  std::vector<long> p(n), pb(n);
  std::iota(p.begin(), p.end(), 0);
  std::iota(pb.begin(), pb.end(), 0);
  std::set<uint32_t> bverts;
  for (auto& e : edges) {
    p[find(p, e.first.first)] = find(p, e.first.second);
    if (e.second.size() == 1) {
      pb[find(pb, e.first.first)] = find(pb, e.first.second);
      bverts.insert(e.first.first);
      bverts.insert(e.first.second);
    }
    if (e.second.size() == 2 && e.second[0] == e.second[1]) t.oriented = false;
  }
  std::set<long> roots, broots;
  for (uint32_t v : verts) roots.insert(find(p, v));
  for (uint32_t v : bverts) broots.insert(find(pb, v));
  t.components = (long)roots.size();
  t.boundary_loops = (long)broots.size();
  return t;
}

void check_levels_with(const strata::Mesh& m, const strata::EncodeOptions& opt) {
  strata::EncodeStats st;
  std::vector<uint8_t> s = strata::encode(m, opt, &st);
  // Contraction (unless topology is preserved) leaves a base of at most base_triangles, and the
  // levels after the contraction levels are the topology-preserving ones.
  const uint32_t CL = (uint32_t)st.contraction_levels;
  if (opt.preserve_topology) CHECK(CL == 0);
  else CHECK(st.base_triangles <= std::max<size_t>(opt.base_triangles, 1));
  if (CL) CHECK(st.levels[CL].triangles == st.preserving_base_triangles);
  CHECK(st.topology_level <= CL);
  std::vector<uint32_t> input;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    uint32_t a = m.triangles[3 * t], b = m.triangles[3 * t + 1], c = m.triangles[3 * t + 2];
    if (a != b && b != c && a != c) { input.push_back(a); input.push_back(b); input.push_back(c); }
  }
  const Topology want = topology(input);
  std::vector<strata_level_info> lv(st.levels.size() + 1);
  uint32_t nlev = 0;
  REQUIRE(strata_stream_levels(s.data(), s.size(), lv.data(), (uint32_t)lv.size(), &nlev) == STRATA_OK);
  REQUIRE(nlev == st.levels.size());
  Level prev;
  for (uint32_t k = 0; k < nlev; ++k) {
    INFO("level " << k << " of " << nlev);
    Level L = decode_level(s, s.size(), k, false);
    REQUIRE(L.status == STRATA_OK);
    REQUIRE(L.res.level == k);
    CHECK(L.indices.size() / 3 == lv[k].triangle_count);
    CHECK(L.positions.size() / 3 == lv[k].vertex_count);
    CHECK(lv[k].triangle_count == st.levels[k].triangles);
    CHECK(lv[k].end_offset == st.levels[k].bytes);
    // A valid mesh: indices in range, no repeated index, every vertex used.
    std::vector<uint8_t> used(L.positions.size() / 3, 0);
    for (size_t i = 0; i < L.indices.size(); i += 3) {
      REQUIRE(L.indices[i] < used.size());
      REQUIRE(L.indices[i + 1] < used.size());
      REQUIRE(L.indices[i + 2] < used.size());
      REQUIRE(L.indices[i] != L.indices[i + 1]);
      REQUIRE(L.indices[i + 1] != L.indices[i + 2]);
      REQUIRE(L.indices[i] != L.indices[i + 2]);
      used[L.indices[i]] = used[L.indices[i + 1]] = used[L.indices[i + 2]] = 1;
    }
    CHECK(std::count(used.begin(), used.end(), 0) == 0);
    // The input's topology on every level from the coarsest topology-preserving one on
    // (intra- and inter-layer levels never change it; contraction levels may).
    if (k >= st.topology_level) CHECK(topology(L.indices) == want);
    CHECK(lv[k].changes_topology == (st.levels[k].changes_topology ? 1u : 0u));
    if (k > st.topology_level) CHECK(lv[k].changes_topology == 0);
    if (k > 0) {
      // Levels grow, and the earlier vertices keep their index and position (a contraction
      // level also moves survivors back: from first_new_vertex on, which the export reports).
      CHECK(L.indices.size() > prev.indices.size());
      CHECK(L.positions.size() > prev.positions.size());
      const size_t same = k > CL ? prev.q.size() : 3 * (size_t)L.first_new;
      REQUIRE(same <= prev.q.size());
      CHECK(std::equal(prev.q.begin(), prev.q.begin() + same, L.q.begin()));
      if (k > CL) CHECK(L.first_new == prev.positions.size() / 3);
    }
    // A stream cut right after this level's packet decodes to this level.
    Level cut = decode_level(s, lv[k].end_offset, STRATA_ALL_LEVELS, true);
    REQUIRE(cut.status == STRATA_OK);
    CHECK(cut.res.level == k);
    CHECK(cut.indices == L.indices);
    CHECK(cut.q == L.q);
    // One byte less stops at the level before (or fails: no base mesh yet).
    Level shorter = decode_level(s, lv[k].end_offset - 1, STRATA_ALL_LEVELS, true);
    if (k == 0) CHECK(shorter.status == STRATA_E_TRUNCATED);
    else {
      REQUIRE(shorter.status == STRATA_OK);
      CHECK(shorter.res.level == k - 1);
    }
    prev = std::move(L);
  }
  CHECK(prev.indices.size() / 3 == st.triangles);
}

// Every mesh twice: with the contraction phase (the default) and with --preserve-topology.
void check_levels(const strata::Mesh& m) {
  {
    INFO("default options (contraction)");
    check_levels_with(m, strata::EncodeOptions{});
  }
  {
    INFO("preserve_topology");
    strata::EncodeOptions o;
    o.preserve_topology = true;
    check_levels_with(m, o);
  }
}

}  // namespace

TEST_CASE("levels of a closed sphere", "[levels]") {
  strata::EncodeStats st;
  strata::Mesh m = meshgen::sphere(24, 32);
  strata::encode(m, strata::EncodeOptions{}, &st);
  CHECK(st.levels.size() >= 3);                     // the simplification does reduce it
  CHECK(st.base_triangles < m.triangle_count() / 2);
  check_levels(m);
}

TEST_CASE("levels of an open grid with holes", "[levels]") {
  check_levels(meshgen::grid_with_holes(24, {{3, 3}, {10, 12}, {15, 4}, {5, 16}, {20, 20}}));
}

TEST_CASE("levels of a genus-3 surface", "[levels]") { check_levels(meshgen::genus3()); }

TEST_CASE("levels of a Moebius strip", "[levels]") { check_levels(meshgen::moebius(80, 6)); }

TEST_CASE("levels of several components, fins and joined spheres", "[levels]") {
  strata::Mesh m;
  meshgen::append(m, meshgen::sphere(12, 16), 0, 0, 0);
  meshgen::append(m, meshgen::fins(), 4, 0, 0);
  meshgen::append(m, meshgen::spheres_joined(3), 0, 6, 0);
  meshgen::append(m, meshgen::isolated_and_duplicated(6), 0, 0, 8);
  check_levels(m);
}

TEST_CASE("levels of triangle soups", "[levels]") {
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    INFO("seed " << seed);
    check_levels(meshgen::soup(30, 120, seed));
  }
}

TEST_CASE("a single-rate stream has one level", "[levels]") {
  strata::EncodeOptions o;
  o.progressive = false;
  strata::EncodeStats st;
  strata::encode(meshgen::sphere(16, 24), o, &st);
  CHECK(st.levels.size() == 1);
  CHECK(st.base_triangles == st.triangles);
}

TEST_CASE("geomorph parents: old vertices keep their place, new ones start on the coarse mesh", "[levels]") {
  strata::Mesh m = meshgen::sphere(24, 32);
  strata::EncodeOptions lo;
  lo.layering_stop = 0;  // layering levels only (contraction levels move survivors: their own test)
  std::vector<uint8_t> s = strata::encode(m, lo);
  strata_header h;
  size_t need = 0, ws = 0;
  REQUIRE(strata_peek_header(s.data(), s.size(), &h, &need) == STRATA_OK);
  REQUIRE(strata_workspace_size(&h, &ws) == STRATA_OK);
  REQUIRE(h.level_count >= 3);
  void* mem = std::aligned_alloc(STRATA_WORKSPACE_ALIGN, (ws + 15) & ~(size_t)15);
  std::vector<float> prev_pos;
  std::vector<uint32_t> prev_idx;
  size_t all_at_vertices = 0;
  for (uint32_t k = 0; k < h.level_count; ++k) {
    INFO("level " << k);
    std::vector<float> pos(3 * (size_t)h.vertex_count), par(3 * (size_t)h.vertex_count);
    std::vector<uint32_t> idx(3 * (size_t)h.triangle_count);
    strata_mesh_view v{};
    v.positions = pos.data();
    v.vertex_capacity = h.vertex_count;
    v.indices = idx.data();
    v.index_size = 4;
    v.triangle_capacity = h.triangle_count;
    v.parent_positions = par.data();
    strata_decode_options o{k, 0};
    REQUIRE(strata_decode_ex(s.data(), s.size(), mem, ws, &o, &v, nullptr, nullptr) == STRATA_OK);
    if (k == 0) {
      CHECK(v.first_new_vertex == v.vertex_count);
    } else {
      CHECK(v.first_new_vertex == prev_pos.size() / 3);
      // Old vertices: parent = position. New ones: on the coarse mesh, so inside the bounding
      // box of the previous level; one the level inserted into a coarse edge (the common case)
      // starts exactly at a vertex of the previous level (at most two neighbours on each side:
      // it takes that vertex's place) or at the edge's midpoint.
      for (uint32_t i = 0; i < v.first_new_vertex; ++i)
        for (int c = 0; c < 3; ++c) REQUIRE(par[3 * (size_t)i + c] == pos[3 * (size_t)i + c]);
      float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
      for (size_t i = 0; i < prev_pos.size(); ++i) {
        lo[i % 3] = std::min(lo[i % 3], prev_pos[i]);
        hi[i % 3] = std::max(hi[i % 3], prev_pos[i]);
      }
      std::set<std::pair<uint32_t, uint32_t>> prev_edges;
      for (size_t t = 0; t < prev_idx.size(); t += 3)
        for (int j = 0; j < 3; ++j) {
          uint32_t a = prev_idx[t + j], b = prev_idx[t + (j + 1) % 3];
          prev_edges.insert({std::min(a, b), std::max(a, b)});
        }
      std::set<std::array<float, 3>> prev_points;
      for (size_t i = 0; i < prev_pos.size(); i += 3) prev_points.insert({prev_pos[i], prev_pos[i + 1], prev_pos[i + 2]});
      size_t on_edges = 0, at_vertices = 0;
      for (uint32_t i = v.first_new_vertex; i < v.vertex_count; ++i) {
        if (prev_points.count({par[3 * (size_t)i], par[3 * (size_t)i + 1], par[3 * (size_t)i + 2]})) {
          ++at_vertices;
          continue;
        }
        for (int c = 0; c < 3; ++c) {
          CHECK(par[3 * (size_t)i + c] >= lo[c] - 1e-6f);
          CHECK(par[3 * (size_t)i + c] <= hi[c] + 1e-6f);
        }
        for (const auto& e : prev_edges) {
          bool mid = true;
          for (int c = 0; c < 3 && mid; ++c)
            mid = par[3 * (size_t)i + c] == 0.5f * (prev_pos[3 * (size_t)e.first + c] + prev_pos[3 * (size_t)e.second + c]);
          if (mid) { ++on_edges; break; }
        }
      }
      INFO(at_vertices << " start at a vertex, " << on_edges << " at an edge's midpoint");
      CHECK(2 * (on_edges + at_vertices) >= v.vertex_count - v.first_new_vertex);
      all_at_vertices += at_vertices;
    }
    prev_pos.assign(pos.begin(), pos.begin() + 3 * (size_t)v.vertex_count);
    prev_idx.assign(idx.begin(), idx.begin() + 3 * (size_t)v.triangle_count);
  }
  CHECK(all_at_vertices > 0);
  std::free(mem);
}

TEST_CASE("geomorph parents: a returning contour's vertex starts at the middle chord of its gap", "[levels][inter]") {
  // A band of 5 + 5 vertices around a tube: chords chi_2i = (a_i, b_i), chi_2i+1 = (a_i+1, b_i).
  // A contour of 3 vertices comes back between A and B, constrained by every choice of three
  // chords k1 < k2 < k3; c_j's gap runs from its chord k_j to the next (the last one on past
  // chi_9 to k1). Each c_j must start at the midpoint of its gap's middle chord, the last gap's
  // too when its middle lies before k1.
  const uint32_t NA = 5, NB = 5, N = NA + NB;
  size_t wrapped = 0;
  for (uint32_t k1 = 0; k1 < N; ++k1)
    for (uint32_t k2 = k1 + 1; k2 < N; ++k2)
      for (uint32_t k3 = k2 + 1; k3 < N; ++k3) {
        INFO("chords " << k1 << ", " << k2 << ", " << k3);
        std::vector<uint32_t> tris;
        for (uint32_t i = 0; i < NA; ++i) {
          const uint32_t a0 = i, a1 = (i + 1) % NA, b0 = NA + i, b1 = NA + (i + 1) % NB;
          tris.insert(tris.end(), {a0, a1, b0, a1, b1, b0});
        }
        testutil::SmallMesh sm(N + 3, N + 6, tris, N);
        sm.with_parents();
        for (uint32_t i = 0; i < NA; ++i) {
          sm.cnext[i] = (i + 1) % NA;
          sm.layer[NA + i] = 2;
          sm.cnext[NA + i] = NA + (i + 1) % NB;
        }
        strata::DynMesh& m = sm.m;
        const std::vector<uint32_t>& parent = sm.parent;
        const uint32_t run[2] = {k2 - k1, k3 - k2};
        const strata::InterDetail d{0, 3, k1, run, 1, 0};
        REQUIRE(strata::inter_apply(m, d, nullptr, N) == STRATA_OK);
        const uint32_t ks[3] = {k1, k2, k3};
        for (uint32_t j = 0; j < 3; ++j) {
          const uint32_t len = j < 2 ? ks[j + 1] - ks[j] : k1 + N - k3, mid = (ks[j] + len / 2) % N;
          const uint32_t x = (mid / 2 + mid % 2) % NA, y = NA + mid / 2;  // chi_mid
          CHECK(parent[2 * (size_t)(N + j)] == x);
          CHECK(parent[2 * (size_t)(N + j) + 1] == y);
          wrapped += j == 2 && mid < k1;
        }
      }
  CHECK(wrapped > 0);  // the last gap's middle before k1 was among the cases
}

TEST_CASE("geomorph parents through contraction levels: every vertex starts at its place in the level before", "[levels]") {
  // A genus-3 surface contracts through topology-changing levels: survivors move, new
  // vertices come out of them. Each vertex's geomorph start must be its position in the
  // previous level (older vertices), or a position of the previous level (new ones: the
  // point they expand from, or the midpoint of an edge for layering levels).
  for (const strata::Mesh& m : {meshgen::genus3(), meshgen::voxel_surface(9, 5, 2, {{1, 1, 0}, {3, 3, 1}, {6, 2, 0}})}) {
    strata::EncodeStats st;
    const std::vector<uint8_t> s = strata::encode(m, strata::EncodeOptions{}, &st);
    REQUIRE(st.contraction_levels > 0);
    std::vector<float> prev;
    size_t moved = 0;
    for (uint32_t k = 0; k < st.levels.size(); ++k) {
      INFO("level " << k);
      const testutil::Decoded d = testutil::decode(s, s.size(), k);
      REQUIRE(d.status == STRATA_OK);
      const std::vector<float>& par = d.parent_positions;
      if (k > 0) {
        const size_t old = prev.size() / 3;
        for (size_t i = 0; i < old; ++i) {
          for (int c = 0; c < 3; ++c) REQUIRE(par[3 * i + c] == prev[3 * i + c]);
          moved += !std::equal(&prev[3 * i], &prev[3 * i] + 3, &d.positions[3 * i]);
        }
        std::set<std::array<float, 3>> prev_points;
        for (size_t i = 0; i < old; ++i) prev_points.insert({prev[3 * i], prev[3 * i + 1], prev[3 * i + 2]});
        for (size_t i = old; i < par.size() / 3; ++i) {
          const std::array<float, 3> p = {par[3 * i], par[3 * i + 1], par[3 * i + 2]};
          if (k <= st.contraction_levels) CHECK(prev_points.count(p) == 1);  // out of the point it expands from
        }
      }
      prev = d.positions;
    }
    CHECK(moved > 0);  // the contraction levels did move survivors
  }
}

TEST_CASE("no output depends on what the workspace held before the decode", "[levels][robustness]") {
  // The base vertices have no geomorph parents; an export once read their parent words unset,
  // so a workspace holding a contraction survivor's mark for the exported level (left there by
  // an earlier decode) moved a base vertex's geomorph start. Every level of several streams is
  // decoded into workspaces filled with such marks, zeros, ones and a byte pattern, and every
  // output must come out the same.
  strata::Mesh attr = meshgen::sphere(16, 24);
  meshgen::with_attributes(attr);
  strata::Mesh seams = meshgen::sphere(12, 16);
  meshgen::with_seams(seams);
  std::vector<std::vector<uint8_t>> streams;
  for (const strata::Mesh& m : {attr, seams, meshgen::genus3(), meshgen::grid_with_holes(16, {{4, 4}, {9, 10}})})
    streams.push_back(strata::encode(m, strata::EncodeOptions{}));
  if (strata::encoder_has_zstd()) {
    strata::EncodeOptions z;
    z.entropy = strata::EncodeOptions::Entropy::zstd;
    streams.push_back(strata::encode(attr, z));
  }
  for (size_t si = 0; si < streams.size(); ++si) {
    const std::vector<uint8_t>& s = streams[si];
    const testutil::Decoded all = testutil::decode(s);
    REQUIRE(all.status == STRATA_OK);
    for (uint32_t k = 0; k < all.h.level_count; ++k) {
      INFO("stream " << si << ", level " << k);
      const uint32_t fills[] = {0u, 0xFFFFFFFFu, 0xA5A5A5A5u, 0x80000000u | k << 16 | 0x0123u, 0x80000000u | k << 16};
      const testutil::Decoded a = testutil::decode(s, s.size(), k, false, &fills[0]);
      for (uint32_t f : fills) {
        INFO("fill " << std::hex << f);
        testutil::same_decode(a, testutil::decode(s, s.size(), k, false, &f));
      }
    }
  }
}

TEST_CASE("plane residuals: hostile residuals at the full models' range decode to clamped positions", "[levels][plane]") {
  // With full 32-bit models (the encoder's mirror; 2.2 to 2.11 decoders of streams with separate
  // bit budgets, bit 7) and clamped positions, a residual may be near 2^31: the plane's offset
  // and the residual plus offset must stay defined (64-bit) and the positions on the grid.
  const int32_t hostile[3][3] = {{0x7FFFFFFF, -0x7FFFFFFF, 0x7FFFFFFF},
                                 {-0x7FFFFFFF, -0x7FFFFFFF, 0x7FFFFFFF},
                                 {0x7FFFFFFF, 0x7FFFFFFF, -0x7FFFFFFF}};
  const int64_t normals[3][3] = {{1, 2, 3}, {-5, 1, 1}, {2, -7, 1}};
  for (int t = 0; t < 3; ++t) {
    INFO("case " << t);
    strata::SintModel enc_m[3][4], dec_m[3][4];
    for (auto* set : {&enc_m, &dec_m})
      for (auto& slot : *set)
        for (auto& md : slot) md.init();
    std::vector<uint8_t> buf(256);
    strata::ConnEncCoder enc;
    enc.rc.init(buf.data(), buf.size());
    for (int k = 0; k < 3; ++k) {
      int32_t v = hostile[t][k];
      enc.s(enc_m[k][0], v);  // every slot's first use is at magnitude class 0
    }
    buf.resize(enc.rc.finish());
    strata::ConnDecCoder dec;
    dec.rc.init(buf.data(), buf.size());
    uint16_t q[3] = {0, 0, 0};
    strata::DynMesh m{};
    m.q = q;
    m.refine_shift = 2;
    const int32_t pred[3] = {100, 2000, 4000};
    const uint16_t unused[3] = {0, 0, 0};
    int prev_mag[3] = {0, 0, 0};
    decltype(&dec_m[0][0]) const slots[3] = {dec_m[0], dec_m[1], dec_m[2]};
    REQUIRE(strata::level_plane_code(dec, m, slots, prev_mag, 0, pred, unused, 4095, normals[t]));
    const strata::PlaneFrame f = strata::plane_frame(normals[t]);
    // Slots 0 and 1 are the axes n leans on least: their residuals are the hostile values, so
    // the positions clamp to the grid's ends by the sign; the third is on the grid too.
    CHECK(q[f.axis[0]] == (hostile[t][0] > 0 ? 4095 : 0));
    CHECK(q[f.axis[1]] == (hostile[t][1] > 0 ? 4095 : 0));
    CHECK(q[f.axis[2]] <= 4095);
  }
}

TEST_CASE("primed models: train_uint and train_sint leave a model as coding the value does", "[levels][inter][counts]") {
  // The compact inter-layer records' models start primed (format 2.5): the decoder trains them
  // without a coder; the result must be the state coding the same values leaves.
  const int32_t values[] = {0, 1, -1, 2, 3, -7, 40, 0, 1000, -65535, 5, 0, 0, 1};
  strata::SintModel coded, trained;
  coded.init();
  trained.init();
  std::vector<uint8_t> buf(1024);
  strata::RangeEncoder rc;
  rc.init(buf.data(), buf.size());
  for (int32_t v : values) {
    strata::put_sint(rc, coded, v);
    strata::train_sint(trained, v);
    CHECK(std::memcmp(&coded, &trained, sizeof coded) == 0);
  }
  strata::UintModelN<7> cu, tu;
  cu.init();
  tu.init();
  for (uint32_t v : {0u, 1u, 2u, 5u, 62u, 126u, 127u, 3u}) {  // 127 does not fit: neither changes
    strata::put_uint(rc, cu, v);
    strata::train_uint(tu, v);
    CHECK(std::memcmp(&cu, &tu, sizeof cu) == 0);
  }
  // A primed state differs from the fresh one only in the compact records' models (bit 11)
  // and in the count contexts' models (bit 12, format 2.6).
  strata::LevelState fresh, primed, counts;
  fresh.init(0);
  primed.init(strata::kFlagCompactInter);
  counts.init(strata::kFlagCountContexts);
  CHECK(std::memcmp(&fresh.intra, &primed.intra, sizeof fresh.intra) == 0);
  CHECK(std::memcmp(&fresh.inter.run, &primed.inter.run, sizeof fresh.inter.run) == 0);
  CHECK(std::memcmp(&fresh.inter.n_rel, &primed.inter.n_rel, sizeof fresh.inter.n_rel) != 0);
  CHECK(std::memcmp(&fresh.inter.run_rel, &primed.inter.run_rel, sizeof fresh.inter.run_rel) != 0);
  CHECK(std::memcmp(&fresh.inter, &counts.inter, sizeof fresh.inter) == 0);
  CHECK(std::memcmp(&fresh.intra.n_prev, &counts.intra.n_prev, sizeof fresh.intra.n_prev) == 0);
  CHECK(std::memcmp(&fresh.intra.res, &counts.intra.res, sizeof fresh.intra.res) == 0);
  CHECK(std::memcmp(&fresh.intra.n_prev_sides, &counts.intra.n_prev_sides, sizeof fresh.intra.n_prev_sides) != 0);
  CHECK(std::memcmp(&fresh.intra.n_next_sides, &counts.intra.n_next_sides, sizeof fresh.intra.n_next_sides) != 0);
  // Primed residuals (bit 13) touch the intra-layer residual models only; a residual typical of
  // its context (1 across the plane at scale 5, 300 along it at scale 7 after a large one) costs
  // less there than in a fresh model.
  strata::LevelState res;
  res.init(strata::kFlagPrimedResiduals);
  CHECK(std::memcmp(&fresh.inter, &res.inter, sizeof fresh.inter) == 0);
  CHECK(std::memcmp(&fresh.intra.n_prev_sides, &res.intra.n_prev_sides, sizeof fresh.intra.n_prev_sides) == 0);
  CHECK(std::memcmp(&fresh.intra.res, &res.intra.res, sizeof fresh.intra.res) != 0);
  {
    std::vector<uint8_t> b(64);
    strata::RangeEncoder r;
    r.init(b.data(), b.size());
    double cf = 0, cp = 0;
    r.cost_acc = &cf;
    strata::SintModel f = fresh.intra.res[2][5][1], q = res.intra.res[2][5][1];
    strata::put_sint(r, f, 1);
    r.cost_acc = &cp;
    strata::put_sint(r, q, 1);
    CHECK(cp < cf);
    strata::SintModel f2 = fresh.intra.res[0][7][3], q2 = res.intra.res[0][7][3];
    cf = cp = 0;
    r.cost_acc = &cf;
    strata::put_sint(r, f2, 300);
    r.cost_acc = &cp;
    strata::put_sint(r, q2, 300);
    CHECK(cp < cf);
  }
  // The contraction levels' residual models (bit 13 too): only res changes.
  {
    strata::ContractModels cf, cp;
    cf.init();
    cp.init();
    cp.prime_residuals();
    CHECK(std::memcmp(&cf.res, &cp.res, sizeof cf.res) != 0);
    CHECK(std::memcmp(&cf.p_res, &cp.p_res, sizeof cf.p_res) == 0);
    CHECK(std::memcmp(&cf.n3, &cp.n3, sizeof cf.n3) == 0);
  }
  // Primed to a count of 1 where w has at most one neighbour on the side, 2 above that.
  std::vector<uint8_t> b1(64), b2(64);
  strata::RangeEncoder r1, r2;
  r1.init(b1.data(), b1.size());
  r2.init(b2.data(), b2.size());
  double c1 = 0, c2 = 0;
  r1.cost_acc = &c1;
  r2.cost_acc = &c2;
  strata::UintModelN<7> m1 = counts.intra.n_prev_sides[2][1], m2 = counts.intra.n_prev_sides[2][1];
  strata::put_uint(r1, m1, 1);
  strata::put_uint(r2, m2, 2);
  CHECK(c1 < 0.5);
  CHECK(c2 > 2);
}
