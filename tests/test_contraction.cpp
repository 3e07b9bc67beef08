// The topology non-preserving phase: triangle contraction down to --base-triangles on meshes
// whose topology stops the layering rounds (many components, many handles, soups), every case
// of the inverse (type I, II, III triangles, isolated vertices, vanished components, holes),
// and the finest level still exact.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <array>
#include <set>
#include <vector>

#include "contract.h"
#include "meshgen.hpp"
#include "roundtrip_util.hpp"
#include "small_mesh.hpp"
#include "strata/decoder.h"
#include "strata/encoder.hpp"

namespace {

strata::EncodeStats contract_and_check(
    const strata::Mesh& m, uint32_t base_triangles = 32,
    strata::EncodeOptions::ContractionOrder order = strata::EncodeOptions::ContractionOrder::quadric) {
  strata::EncodeOptions opt;
  opt.base_triangles = base_triangles;
  opt.contraction_order = order;
  strata::EncodeStats st;
  std::vector<uint8_t> s = testutil::check_round_trip(m, opt, &st);
  // At most base_triangles, except that the mesh is never emptied: when every contraction left
  // would remove all that remains (a pair of opposite triangles, a tetrahedron), it stops.
  CHECK(st.base_triangles <= std::max<uint32_t>(base_triangles, 4));
  REQUIRE(st.preserving_base_triangles > base_triangles);  // the phase has work to do
  CHECK(st.contractions > 0);
  // The header says which levels change topology, and the level list agrees.
  testutil::Decoded d = testutil::decode(s, s.size(), 0);
  REQUIRE(d.status == STRATA_OK);
  CHECK((d.h.flags & STRATA_FLAG_CONTRACTION) != 0);
  CHECK(d.h.contraction_levels == st.contraction_levels);
  CHECK(d.indices.size() / 3 == st.base_triangles);
  std::vector<strata_level_info> lv(d.h.level_count);
  uint32_t n = 0;
  REQUIRE(strata_stream_levels(s.data(), s.size(), lv.data(), (uint32_t)lv.size(), &n) == STRATA_OK);
  REQUIRE(n == d.h.level_count);
  for (uint32_t k = 1; k < n; ++k)
    CHECK(lv[k].kind == (k <= d.h.contraction_levels ? STRATA_LEVEL_CONTRACTION : STRATA_LEVEL_REFINE));
  CHECK(lv[st.contraction_levels].triangle_count == st.preserving_base_triangles);
  return st;
}

strata::Mesh necklace(int n) {
  strata::Mesh m;
  for (int i = 0; i < n; ++i) meshgen::append(m, meshgen::sphere(6, 8, 0.5), 1.1 * i, 0, 0);
  return m;
}

}  // namespace

TEST_CASE("contraction: a necklace of 16 spheres reaches the base size", "[contraction]") {
  contract_and_check(necklace(16));
  // A closed component ends as two triangles at least: sixteen of them cannot all stay in 8,
  // so whole spheres vanish, their last vertices isolated.
  strata::EncodeStats st = contract_and_check(necklace(16), 8);
  CHECK(st.contraction_vanished > 0);
  CHECK(st.contraction_type1 > 0);
  CHECK(st.contraction_type2 > 0);
}

TEST_CASE("contraction: tetrahedra vanish through isolated vertices", "[contraction]") {
  // Contracting a face of a tetrahedron degenerates the other three (type II): its fourth
  // vertex and the survivor are left isolated, and the component is gone.
  strata::Mesh m;
  for (int i = 0; i < 10; ++i) {
    const uint32_t a = meshgen::add_vertex(m, 2.0 * i, 0, 0), b = meshgen::add_vertex(m, 2.0 * i + 1, 0, 0),
                   c = meshgen::add_vertex(m, 2.0 * i, 1, 0), d = meshgen::add_vertex(m, 2.0 * i, 0, 1);
    meshgen::add_tri(m, a, c, b);
    meshgen::add_tri(m, a, b, d);
    meshgen::add_tri(m, b, c, d);
    meshgen::add_tri(m, c, a, d);
  }
  strata::EncodeStats st = contract_and_check(m, 4);
  CHECK(st.contraction_isolated > 0);
  CHECK(st.contraction_vanished > 0);
}

TEST_CASE("contraction: a genus-20 surface reaches the base size", "[contraction]") {
  std::vector<std::array<int, 3>> holes;
  for (int i = 0; i < 20; ++i) holes.push_back({1 + 2 * i, 1, 0});
  // Twenty handles in 32 triangles: tunnels close. In the paper's order some close through
  // contracted holes (three edges, no triangle), the case the record's hole bit is for; the
  // quadric order reaches the base without them on this surface.
  strata::EncodeStats st = contract_and_check(meshgen::voxel_surface(41, 3, 1, holes), 32,
                                              strata::EncodeOptions::ContractionOrder::paper);
  CHECK(st.contraction_holes > 0);
  CHECK(st.topology_level >= 1);
  strata::EncodeStats sq = contract_and_check(meshgen::voxel_surface(41, 3, 1, holes));
  CHECK(sq.topology_level >= 1);
}

TEST_CASE("contraction: a 500-triangle soup reaches the base size", "[contraction]") {
  contract_and_check(meshgen::soup(200, 500, 7));
}

TEST_CASE("contraction: duplicated and reversed triangles are type III", "[contraction]") {
  // Every triangle of a sphere twice, every third one also reversed: each contraction meets t's
  // copies.
  strata::Mesh s = meshgen::sphere(8, 10), m = s;
  for (size_t t = 0; t < s.triangle_count(); ++t) {
    meshgen::add_tri(m, s.triangles[3 * t], s.triangles[3 * t + 1], s.triangles[3 * t + 2]);
    if (t % 3 == 0) meshgen::add_tri(m, s.triangles[3 * t + 2], s.triangles[3 * t + 1], s.triangles[3 * t]);
  }
  strata::EncodeStats st = contract_and_check(m);
  CHECK(st.contraction_type3 > 0);
}

TEST_CASE("contraction: --base-triangles is the bound, --preserve-topology skips the phase", "[contraction]") {
  const strata::Mesh m = necklace(16);
  for (uint32_t n : {1u, 8u, 64u}) {
    INFO("base triangles " << n);
    contract_and_check(m, n);
  }
  strata::EncodeOptions opt;
  opt.preserve_topology = true;
  strata::EncodeStats st;
  testutil::check_round_trip(m, opt, &st);
  CHECK(st.contractions == 0);
  CHECK(st.contraction_levels == 0);
  CHECK(st.base_triangles == st.preserving_base_triangles);
  CHECK(st.base_triangles > 32);  // four spheres keep their layering base
}

// The shared inverse on a hand-made record: a triangular hole (t is not a triangle of the mesh)
// with a type III copy, type II triangles of each class of third vertex, type I corners going
// to each vertex of t, and an isolated vertex; coded by the encoder's coder, read back by the
// decoder's, both giving the expected mesh.
namespace {

struct HandOracle {
  strata::ContractRecord rec{};
  uint8_t t3[1] = {1};
  uint16_t iso_pos[3] = {50, 60, 70};
  std::vector<std::array<uint32_t, 4>> t2;  // cls, idx, edge, rev
  std::vector<uint32_t> t1_by_slot;         // slot -> 0, 1, 2
  uint32_t count() { return 1; }
  void record(uint32_t, strata::ContractRecord* r) { *r = rec; }
  void type2(uint32_t, uint32_t j, uint32_t* cls, uint32_t* idx, uint32_t* e, int* rev) {
    *cls = t2[j][0];
    *idx = t2[j][1];
    *e = t2[j][2];
    *rev = (int)t2[j][3];
  }
  uint32_t type1(uint32_t, uint32_t t) { return t1_by_slot[t]; }
  bool ring(uint32_t, const strata::ContractRing&, uint32_t*, uint8_t*, uint32_t*, uint32_t*, uint32_t*, uint32_t*) {
    return false;
  }
  void expanded(uint32_t, uint32_t, uint32_t) {}
};

using testutil::SmallMesh;

}  // namespace

TEST_CASE("contraction: a predicted vertex's star of more than kMaxRing corners takes the neighbours' mean and the whole plane", "[contraction]") {
  // contract_predict walks a star's parallelograms only up to kMaxRing corners (each walks a
  // neighbour's corner list); a larger star gives the mean of its corners' next vertices and
  // the plane of its first kMaxPlaneTriangles triangles, each corner counted once in m.work.
  // A fan of n triangles (0, i, i + 1) around vertex 0, rim on a tilted circle; the star just
  // at and just above the bound, and well above it.
  for (uint32_t n : {strata::kMaxRing, strata::kMaxRing + 1, 3 * strata::kMaxRing}) {
    INFO("star of " << n << " corners");
    std::vector<uint32_t> tris;
    for (uint32_t i = 1; i <= n; ++i) tris.insert(tris.end(), {0, i, i + 1});
    SmallMesh sm(n + 2, n, tris, n + 2);
    for (uint32_t v = 0; v < n + 2; ++v) {
      const double a = 6.283185307179586 * v / n;
      sm.q[3 * v] = (uint16_t)(2000 + std::lround(900 * std::cos(a)));
      sm.q[3 * v + 1] = (uint16_t)(2000 + std::lround(900 * std::sin(a)));
      sm.q[3 * v + 2] = (uint16_t)(1000 + (v * 37) % 500);
    }
    const uint32_t ids[3] = {0, 1, 2};
    const int32_t p[3] = {0, 0, 0};
    int32_t pred[3];
    int64_t sx[3] = {9, 9, 9}, sd[3] = {9, 9, 9};
    sm.m.work = 0;
    strata::contract_predict(sm.m, ids, 0, 6, n + 2, p, 4095, pred, sx, sd);
    // The expected sums: the corners' next vertices (the rim but its last), the plane of all.
    int64_t us[3] = {0, 0, 0}, ex[3] = {0, 0, 0}, ed[3] = {0, 0, 0};
    for (uint32_t i = 1; i <= n; ++i) {
      for (int k = 0; k < 3; ++k) us[k] += sm.q[3 * i + k];
      strata::plane_add(&sm.q[3 * i], &sm.q[3 * (i + 1)], ex, ed);
    }
    for (int k = 0; k < 3; ++k) {
      CHECK(sx[k] == ex[k]);
      CHECK(sd[k] == ed[k]);
      // (no triangle lies across a rim edge: no parallelogram, at or below the bound either)
      CHECK(pred[k] == (int32_t)((2 * us[k] + n) / (2 * (int64_t)n)));
    }
    // At the bound: the parallelogram walk (each corner, then its next vertex's list);
    // above it: the corners once.
    if (n > strata::kMaxRing) CHECK(sm.m.work == n);
    else CHECK(sm.m.work > n);
  }
}

TEST_CASE("contraction: the inverse rebuilds a hole, type II/III triangles and isolated vertices", "[contraction]") {
  // Without vertex placement (the barycentre), and with it at each of t's three vertices.
  for (int variant = 0; variant < 4; ++variant) {
    const uint32_t placement = variant > 0, at = variant > 0 ? (uint32_t)variant - 1 : 0;
    INFO("vertex placement " << placement << ", at " << at);
    // Coarse mesh: survivor 0 with a fan of three triangles over 1, 2, 3; vertex 4 elsewhere.
    const std::vector<uint32_t> coarse = {0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 4};
    HandOracle o;
    o.rec.exists = 1;
    o.rec.s = 0;
    o.rec.hole = 1;
    o.rec.n3 = 1;
    o.rec.t3_orient = o.t3;
    o.rec.n_iso = 1;
    o.rec.n2 = 3;
    o.rec.at = at;
    const uint16_t pos[3][3] = {{90, 100, 110}, {120, 80, 95}, {85, 125, 100}};
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) o.rec.pos[j][k] = pos[j][k];
    o.rec.iso_pos = o.iso_pos;
    // New vertices: v1 = 5, v2 = 6, isolated = 7. Type II: (0, 5, x = slot 1 of 0's list),
    // (6, 5, 7) reversed on edge (v1, v2) with the isolated vertex, (6, 0, 4) on edge (v2, s)
    // with any vertex.
    o.t2 = {{0, 1, 0, 0}, {1, 0, 1, 1}, {2, 4, 2, 0}};
    o.t1_by_slot = {0, 1, 2, 0};  // slot 0 stays at 0, slot 1 goes to v1, slot 2 to v2
    SmallMesh enc(8, 12, coarse, 5), dec(8, 12, coarse, 5);
    // The survivor's coarse position: the barycentre, or with vertex placement t's vertex `at`.
    enc.m.vertex_placement = dec.m.vertex_placement = placement;
    for (int k = 0; k < 3; ++k)
      enc.q[k] = dec.q[k] = placement ? pos[at][k] : (uint16_t)((pos[0][k] + pos[1][k] + pos[2][k] + 1) / 3);
    // The slot the type II record names: the second "other vertex" in 0's corner list.
    uint32_t slot_x;
    {
      const uint32_t c = enc.m.vfirst[0], t = c / 3, j = c % 3;
      slot_x = enc.tri[3 * t + (j + 2) % 3];
    }
    const uint16_t enc0[3] = {enc.q[0], enc.q[1], enc.q[2]};
    std::vector<uint8_t> cb(256), gb(256);
    strata::ConnEncCoder cc, gc;
    cc.rc.init(cb.data(), cb.size());
    gc.rc.init(gb.data(), gb.size());
    strata::ContractModels me;
    me.init();
    REQUIRE(strata::contract_level_code(cc, gc, o, enc.m, me, 12, nullptr) == STRATA_OK);
    cb.resize(cc.rc.finish());
    gb.resize(gc.rc.finish());
    strata::ConnDecCoder cd, gd;
    cd.rc.init(cb.data(), cb.size());
    gd.rc.init(gb.data(), gb.size());
    strata::ContractModels md;
    md.init();
    strata::NullContractOracle none;
    uint32_t first_changed = 8;
    REQUIRE(strata::contract_level_code(cd, gd, none, dec.m, md, 12, &first_changed) == STRATA_OK);
    CHECK(first_changed == 0);
    CHECK(dec.m.vcount == 8);
    CHECK(dec.sorted() == enc.sorted());
    CHECK(dec.q == enc.q);
    // Expected: the hole stays open (no (0, 5, 6)), its type III copy reversed (0, 6, 5).
    std::vector<std::array<uint32_t, 3>> want;
    auto add = [&](uint32_t a, uint32_t b, uint32_t c) { want.push_back(testutil::canonical(a, b, c)); };
    add(0, 6, 5);
    add(0, 5, slot_x);
    add(6, 5, 7);
    add(6, 0, 4);
    add(1, 3, 4);
    // Type I: slot 0 keeps 0, slot 1 meets v1 = 5, slot 2 meets v2 = 6 (slots in the coarse order).
    {
      const uint32_t tris[3][3] = {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}};
      for (uint32_t t = 0; t < 3; ++t) {
        const uint32_t to = o.t1_by_slot[t] == 0 ? 0 : o.t1_by_slot[t] == 1 ? 5 : 6;
        add(to, tris[t][1], tris[t][2]);
      }
    }
    std::sort(want.begin(), want.end());
    CHECK(dec.sorted() == want);
    // Positions: the partners and the isolated vertex as recorded, the survivor recovered from the
    // barycentre (or, with vertex placement, the one at p taken from it).
    for (int k = 0; k < 3; ++k) {
      CHECK(dec.q[k] == pos[0][k]);
      CHECK(dec.q[3 * 5 + k] == pos[1][k]);
      CHECK(dec.q[3 * 6 + k] == pos[2][k]);
      CHECK(dec.q[3 * 7 + k] == o.iso_pos[k]);
    }
    // A truncated record is refused, never read past.
    strata::ConnDecCoder cd2, gd2;
    cd2.rc.init(cb.data(), cb.size() / 2);
    gd2.rc.init(gb.data(), gb.size());
    SmallMesh dec2(8, 12, coarse, 5);
    dec2.m.vertex_placement = placement;
    for (int k = 0; k < 3; ++k) dec2.q[k] = enc0[k];
    strata::ContractModels md2;
    md2.init();
    strata_status s2 = strata::contract_level_code(cd2, gd2, none, dec2.m, md2, 12, nullptr);
    CHECK((s2 != STRATA_OK || cd2.rc.overran() || dec2.sorted() != want));
  }
}

TEST_CASE("contraction: topology-keeping contractions come first", "[contraction]") {
  // A closed genus-0 surface contracts to the base without changing its topology: every level
  // is a sphere (a contraction removes two vertices, so 8 triangles are always within reach).
  strata::EncodeStats st = contract_and_check(meshgen::voxel_surface(6, 5, 4, {}), 8);
  CHECK(st.preserving_contractions == st.contractions);
  CHECK(st.topology_level == 0);
  for (const auto& l : st.levels) CHECK(!l.changes_topology);
  // Sixteen spheres in eight triangles must lose components: only the coarsest levels change
  // the topology, and the level where they stop has the input's.
  strata::EncodeStats st2 = contract_and_check(necklace(16), 8);
  CHECK(st2.preserving_contractions < st2.contractions);
  CHECK(st2.topology_level >= 1);
  for (size_t k = 1; k < st2.levels.size(); ++k) CHECK(st2.levels[k].changes_topology == (k <= st2.topology_level));
}

TEST_CASE("contraction order: the paper's and the quadric order both round-trip", "[contraction]") {
  strata::Mesh m = meshgen::genus3();
  meshgen::append(m, meshgen::sphere(24, 32), 10, 0, 0);
  strata::EncodeOptions quadric, paper;
  paper.contraction_order = strata::EncodeOptions::ContractionOrder::paper;
  strata::EncodeStats sq, sp;
  const std::vector<uint8_t> a = testutil::check_round_trip(m, quadric, &sq);
  const std::vector<uint8_t> b = testutil::check_round_trip(m, paper, &sp);
  CHECK(sq.contractions > 0);
  CHECK(sp.contractions > 0);
  CHECK(sq.base_triangles <= 32);
  CHECK(sp.base_triangles <= 32);
  CHECK(a != b);  // the orders differ, so the streams do
}

TEST_CASE("contraction placement: survivors at a vertex keep input positions on every level, centroids do not", "[contraction]") {
  strata::Mesh m = meshgen::genus3();
  meshgen::append(m, meshgen::sphere(24, 32), 10, 0, 0);
  for (int placement = 0; placement < 2; ++placement) {
    INFO((placement ? "centroid" : "vertex"));
    strata::EncodeOptions o;
    o.contraction_placement = placement ? strata::EncodeOptions::ContractionPlacement::centroid
                                        : strata::EncodeOptions::ContractionPlacement::vertex;
    strata::EncodeStats st;
    const std::vector<uint8_t> s = testutil::check_round_trip(m, o, &st);
    REQUIRE(st.contraction_levels > 0);
    const testutil::Decoded fin = testutil::decode(s);
    REQUIRE(fin.status == STRATA_OK);
    CHECK(((fin.h.flags & STRATA_FLAG_VERTEX_PLACEMENT) != 0) == (placement == 0));
    std::set<std::array<uint16_t, 3>> input;
    for (size_t v = 0; v < fin.q.size() / 3; ++v) input.insert({fin.q[3 * v], fin.q[3 * v + 1], fin.q[3 * v + 2]});
    size_t off_input = 0, seen = 0, off_base = 0, base = 0;
    for (uint32_t level = 0; level <= st.contraction_levels; ++level) {
      const testutil::Decoded d = testutil::decode(s, s.size(), level);
      REQUIRE(d.status == STRATA_OK);
      for (size_t v = 0; v < d.q.size() / 3; ++v, ++seen) {
        const bool off = !input.count({d.q[3 * v], d.q[3 * v + 1], d.q[3 * v + 2]});
        off_input += off;
        if (level == 0) {
          off_base += off;
          ++base;
        }
      }
    }
    INFO(off_input << " of " << seen << " coarse vertices are not at an input position; " << off_base << " of the base's "
                   << base);
    if (placement == 0) CHECK(off_input == 0);
    else CHECK(off_base * 4 >= base);  // a quarter of the base at least: survivors at centroids
  }
}

namespace {

// A level's triangles as a set (each rotated to start at its smallest index, winding kept).
std::vector<std::array<uint32_t, 3>> triangle_set(const std::vector<uint32_t>& idx) {
  std::vector<std::array<uint32_t, 3>> t;
  for (size_t i = 0; i + 2 < idx.size(); i += 3) {
    const uint32_t a = idx[i], b = idx[i + 1], c = idx[i + 2];
    if (a < b && a < c) t.push_back({a, b, c});
    else if (b < c) t.push_back({b, c, a});
    else t.push_back({c, a, b});
  }
  std::sort(t.begin(), t.end());
  return t;
}

}  // namespace

TEST_CASE("ring records (format 2.8) and star records (2.9): the same levels as 2.7's records, most closed-surface records rings, fewer bits", "[contraction]") {
  // (Without batches, so that the streams hold the same contractions in the same order.)
  struct Case {
    const char* name;
    strata::Mesh m;
    double layering_stop;
    double rings;  // at least this share of the records are ring records (2.8)
    bool boundary;  // a boundary or a non-orientable surface: not every record is one
    double fans;    // with star records (2.9), at least this share of the records are ring records
    bool stars;     // some of them are star records (open fans, or stars of several parts)
  };
  strata::Mesh genus = meshgen::genus3();
  meshgen::append(genus, meshgen::sphere(24, 32), 10, 0, 0);
  // The closed sphere's contractions keep its topology: all but the last few are rings. The
  // other closed meshes contract to a few triangles, through stars that are no cycles
  // (tetrahedra, isolated vertices) once their spheres and handles are small. With a
  // boundary, the survivors on it have an open fan: star records.
  // The genus-3 mesh's handles, contracted, leave survivors whose star has several parts.
  const Case cases[] = {{"sphere 40 x 56, contraction from a quarter of the vertices", meshgen::sphere(40, 56), 0.25, 0.9, false, 0.9, false},
                        {"necklace of 16 spheres", necklace(16), 0, 0.5, false, 0.5, false},
                        {"genus 3 and a sphere", genus, 0, 0.25, false, 0.5, true},
                        {"grid with holes", meshgen::grid_with_holes(16, {{4, 4}, {10, 9}}), 0.25, 0, true, 0.6, true},
                        {"moebius strip", meshgen::moebius(), 0, 0, true, 0.05, true}};
  for (const Case& c : cases) {
    INFO(c.name);
    // 0: 2.7's records, 1: 2.8's ring records, 2: 2.9's star records too (the default)
    std::vector<uint8_t> s[3];
    strata::EncodeStats st[3];
    for (int on = 0; on < 3; ++on) {
      strata::EncodeOptions o;
      o.layering_stop = c.layering_stop;
      o.compact_contraction = on != 0;
      o.star_records = on == 2;
      o.primed_base = false;  // (2.9's other feature: the streams differ only in their records)
      o.contraction_batch = 0;
      s[on] = testutil::check_round_trip(c.m, o, &st[on]);
    }
    REQUIRE(st[1].contractions > 0);
    // The same contractions in the same levels: every level has the same triangles and
    // positions (ring records only append the triangles in another order).
    for (int on = 1; on < 3; ++on) {
      REQUIRE(st[0].contractions == st[on].contractions);
      REQUIRE(st[0].levels.size() == st[on].levels.size());
      for (uint32_t k = 0; k < st[on].levels.size(); ++k) {
        const testutil::Decoded a = testutil::decode(s[0], s[0].size(), k), b = testutil::decode(s[on], s[on].size(), k);
        REQUIRE(a.status == STRATA_OK);
        REQUIRE(b.status == STRATA_OK);
        CHECK(triangle_set(a.indices) == triangle_set(b.indices));
        CHECK(a.q == b.q);
      }
    }
    const testutil::Decoded d0 = testutil::decode(s[0]), d1 = testutil::decode(s[1]), d2 = testutil::decode(s[2]);
    CHECK(!(d0.h.flags & STRATA_FLAG_COMPACT_CONTRACTION));
    CHECK(d0.h.version_minor == 7);
    CHECK((d1.h.flags & STRATA_FLAG_COMPACT_CONTRACTION));
    CHECK(!(d1.h.flags & STRATA_FLAG_STAR_RECORDS));
    CHECK(d1.h.version_minor == 8);
    CHECK(st[0].contraction_ring_records == 0);
    CHECK(st[1].contraction_star_records == 0);
    INFO(st[1].contraction_ring_records << " ring records of " << st[1].contractions << "; connectivity "
                                        << st[0].contraction_bits << " -> " << st[1].contraction_bits << " bits; with star records "
                                        << st[2].contraction_ring_records << " (" << st[2].contraction_star_records
                                        << " over a fan or parts), " << st[2].contraction_bits << " bits");
    CHECK((double)st[1].contraction_ring_records >= c.rings * (double)st[1].contractions);
    if (c.boundary) CHECK(st[1].contraction_ring_records < st[1].contractions);
    // A ring record costs less than the general one it replaces (about half); without batches
    // the survivors' gaps cost about a bit more than their indices.
    CHECK(st[1].contraction_bits <= st[0].contraction_bits - 8.0 * (double)st[1].contraction_ring_records +
                                        2.0 * (double)st[1].contractions);
    // Star records: a 2.9 stream only where a survivor's star was an open fan or had several
    // parts (else the 2.8 stream, byte for byte); on the boundary grid they replace most
    // general records, each for fewer bits.
    CHECK((double)st[2].contraction_ring_records >= c.fans * (double)st[2].contractions);
    if (d2.h.flags & STRATA_FLAG_STAR_RECORDS) {
      CHECK(d2.h.version_minor == 9);
      CHECK(st[2].contraction_ring_records == st[1].contraction_ring_records + st[2].contraction_star_records);
      // (the Moebius strip's fans are mostly refused, wound alike: there the star bits cost)
      if (st[2].contraction_star_records >= 0.25 * st[2].contractions)
        CHECK(st[2].contraction_bits <= st[1].contraction_bits - 6.0 * (double)st[2].contraction_star_records);
      else
        CHECK(st[2].contraction_bits <= st[1].contraction_bits + 1.0 * (double)st[2].contractions);
    } else {
      CHECK(s[2] == s[1]);
    }
    if (c.stars) CHECK(st[2].contraction_star_records > 0);
  }
}

TEST_CASE("contraction batches: the same finest mesh, shorter survivor gaps, the coarse levels as close", "[contraction]") {
  // A sphere contracted from a quarter of its vertices: long contraction levels.
  const strata::Mesh m = meshgen::sphere(40, 56);
  std::vector<uint8_t> s[2];
  strata::EncodeStats st[2];
  for (int on = 0; on < 2; ++on) {
    strata::EncodeOptions o;
    o.layering_stop = 0.25;
    o.contraction_batch = on ? 0.01 : 0;
    s[on] = testutil::check_round_trip(m, o, &st[on]);  // (exact finest level either way)
    REQUIRE(st[on].contractions > 200);
  }
  // The survivors' gaps: several bits less per record.
  const double per[2] = {st[0].contraction_bits / (double)st[0].contractions,
                         st[1].contraction_bits / (double)st[1].contractions};
  INFO("connectivity per contraction: " << per[0] << " -> " << per[1] << " bits");
  CHECK(per[1] < per[0] - 1);
  // The coarse levels are as close to the sphere: the mean distance of their triangles'
  // centroids from it, per level (the levels of both streams hold about as many triangles).
  REQUIRE(st[0].contraction_levels == st[1].contraction_levels);
  for (uint32_t level = 0; level <= st[1].contraction_levels; ++level) {
    double err[2];
    size_t tris[2];
    for (int on = 0; on < 2; ++on) {
      const testutil::Decoded d = testutil::decode(s[on], s[on].size(), level);
      REQUIRE(d.status == STRATA_OK);
      double sum = 0;
      for (size_t t = 0; 3 * t + 2 < d.indices.size(); ++t) {
        double c[3] = {0, 0, 0};
        for (int j = 0; j < 3; ++j)
          for (int k = 0; k < 3; ++k) c[k] += d.positions[3 * (size_t)d.indices[3 * t + j] + k] / 3;
        sum += 1.0 - std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
      }
      tris[on] = d.indices.size() / 3;
      err[on] = sum / (double)tris[on];
    }
    INFO("level " << level << ": " << tris[0] << " triangles, " << err[0] << "; with batches " << tris[1] << ", " << err[1]);
    CHECK(err[1] <= 1.25 * err[0] * (double)tris[0] / (double)tris[1]);
  }
}
