// Round trips of generated meshes through encoder and decoder: exact oriented connectivity
// (as a multiset, up to renumbering), positions within half a quantization step; corrupted
// and truncated streams refused with a status.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <random>

#include <set>

#include "checksum.h"
#include "format.h"
#include "decode_util.hpp"
#include "roundtrip_util.hpp"
#include "meshgen.hpp"
#include "strata/decoder.h"
#include "strata/encoder.hpp"

namespace {

using testutil::AlignedBuf;
using testutil::decode;
using testutil::Decoded;
using testutil::encode_both_ways;
using testutil::FeaturePair;

// Recomputes every packet checksum (for corruption tests that target the payload decoders).
void reseal(std::vector<uint8_t>& f) {
  size_t pos = f[6];  // the header's length
  uint32_t hb = 0, n = 0;
  while (strata::packet_header_parse(&f[pos], f.size() - pos, 0xFFFFFFFFu, &hb, &n) == STRATA_OK) {
    if (pos + hb + n > f.size()) break;
    uint32_t c = strata::crc32c(&f[pos], hb - 4);
    c = strata::crc32c(&f[pos + hb], n, c);
    strata::store_le32(&f[pos + hb - 4], c);
    pos += hb + n;
  }
}

// Full check of one mesh: returns the stream.
std::vector<uint8_t> check_round_trip(const strata::Mesh& m, int bits = 12) {
  strata::EncodeOptions opt;
  opt.position_bits = bits;
  return testutil::check_round_trip(m, opt);
}

}  // namespace

TEST_CASE("closed sphere round-trips exactly", "[codec]") { check_round_trip(meshgen::sphere(16, 24)); }

TEST_CASE("open grid with holes round-trips exactly", "[codec]") {
  check_round_trip(meshgen::grid_with_holes(20, {{3, 3}, {10, 12}, {15, 4}, {5, 16}}));
}

TEST_CASE("several components round-trip exactly", "[codec]") {
  strata::Mesh m;
  meshgen::append(m, meshgen::sphere(8, 10), 0, 0, 0);
  meshgen::append(m, meshgen::grid_with_holes(6, {{2, 2}}), 5, 0, 0);
  meshgen::append(m, meshgen::sphere(5, 6), 0, 7, 0);
  meshgen::append(m, meshgen::one_triangle(), 0, 0, 9);
  check_round_trip(m);
}

TEST_CASE("torus of genus 3 round-trips exactly", "[codec]") {
  strata::Mesh m = meshgen::genus3();
  // Euler characteristic 2 - 2g = -4 confirms the generator.
  std::set<std::pair<uint32_t, uint32_t>> edges;
  for (size_t t = 0; t < m.triangle_count(); ++t)
    for (int j = 0; j < 3; ++j) {
      uint32_t a = m.triangles[3 * t + j], b = m.triangles[3 * t + (j + 1) % 3];
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  REQUIRE((long)m.vertex_count() - (long)edges.size() + (long)m.triangle_count() == -4);
  check_round_trip(m);
}

TEST_CASE("edges shared by 3 and 4 triangles round-trip exactly", "[codec]") { check_round_trip(meshgen::fins()); }

TEST_CASE("spheres joined at single vertices round-trip exactly", "[codec]") {
  check_round_trip(meshgen::spheres_joined(4));
}

TEST_CASE("Moebius strip round-trips exactly with its windings", "[codec]") { check_round_trip(meshgen::moebius()); }

TEST_CASE("one triangle round-trips exactly", "[codec]") { check_round_trip(meshgen::one_triangle()); }

TEST_CASE("isolated and duplicated triangles round-trip exactly", "[codec]") {
  check_round_trip(meshgen::isolated_and_duplicated());
}

TEST_CASE("triangle soups round-trip exactly", "[codec]") {
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    INFO("seed " << seed);
    check_round_trip(meshgen::soup(8 + (int)seed * 3, 20 + (int)seed * 25, seed));
  }
}

TEST_CASE("every quantization from 8 to 16 bits keeps half a step", "[codec]") {
  strata::Mesh m = meshgen::sphere(10, 12);
  for (int bits = 8; bits <= 16; ++bits) {
    INFO("bits " << bits);
    check_round_trip(m, bits);
  }
}

TEST_CASE("separate bit budgets (bits-coarse): the coarse levels on a finer grid than the layering levels' vertices", "[codec][bits]") {
  // The paper's Section 5 budget: 12 bits for the base and the contraction levels, 10 for the
  // vertices the topology-preserving levels add.
  for (const strata::Mesh& m : {meshgen::sphere(24, 32), meshgen::genus3()}) {
  strata::EncodeOptions o10, o12, both;
  o10.position_bits = 10;
  o12.position_bits = 12;
  both.position_bits = 10;
  both.coarse_bits = 12;
  strata::EncodeStats st;
  const std::vector<uint8_t> s = strata::encode(m, both, &st);
  const size_t n10 = strata::encode(m, o10).size(), n12 = strata::encode(m, o12).size();
  INFO(n10 << " bytes at 10 bits, " << s.size() << " with --bits-coarse 12, " << n12 << " at 12 bits");
  // Dearer than 12 bits everywhere it is not; near 10 bits (on the sphere below it: the
  // precise coarse vertices predict the fine ones better, as the paper argues).
  CHECK(s.size() < n12);
  CHECK(s.size() < n10 + n10 / 5);
  const testutil::Decoded d = testutil::decode(s);
  REQUIRE(d.status == STRATA_OK);
  CHECK((d.h.flags & STRATA_FLAG_REFINE_BITS));
  CHECK(d.h.position_bits == 12);
  CHECK(d.h.refine_bits == 10);
  CHECK(d.h.version_minor == testutil::minor_for(d.h.flags, 2));
  // The vertices of the topology-preserving base (the last contraction level's) are within
  // half a 12-bit step; the layering levels' within half a 10-bit step plus half a 12-bit one
  // (the grid, then the coarser residual).
  const testutil::Decoded tp = testutil::decode(s, s.size(), st.contraction_levels);
  REQUIRE(tp.status == STRATA_OK);
  const size_t coarse = tp.positions.size() / 3;
  REQUIRE(coarse < d.positions.size() / 3);
  const double step = d.h.position_step;
  double worst_coarse = 0, worst_fine = 0;
  for (size_t i = 0; i < m.vertex_count(); ++i) {
    const uint32_t n = st.new_index[i];
    double e = 0;
    for (int k = 0; k < 3; ++k) e = std::max(e, std::abs((double)d.positions[3 * (size_t)n + k] - m.positions[3 * i + k]));
    (n < coarse ? worst_coarse : worst_fine) = std::max(n < coarse ? worst_coarse : worst_fine, e);
  }
  CHECK(worst_coarse <= 0.5 * step * (1 + 1e-4) + 1e-6);
  CHECK(worst_fine <= (0.5 * 4 + 0.5) * step * (1 + 1e-4) + 1e-6);
  CHECK(worst_fine > 0.5 * step);  // the layering levels' vertices really are on the coarser steps
  // Every level decodes, and the triangles are the input's.
  for (uint32_t k = 0; k < d.h.level_count; ++k) CHECK(testutil::decode(s, s.size(), k).status == STRATA_OK);
  std::vector<testutil::Tri> want, got;
  for (size_t t = 0; t < m.triangle_count(); ++t)
    want.push_back(testutil::canonical(st.new_index[m.triangles[3 * t]], st.new_index[m.triangles[3 * t + 1]],
                                       st.new_index[m.triangles[3 * t + 2]]));
  for (size_t t = 0; t < d.indices.size() / 3; ++t)
    got.push_back(testutil::canonical(d.indices[3 * t], d.indices[3 * t + 1], d.indices[3 * t + 2]));
  std::sort(want.begin(), want.end());
  std::sort(got.begin(), got.end());
  CHECK(got == want);
  // The same bits for both phases is the plain stream; fewer coarse bits are refused.
  strata::EncodeOptions same = o12;
  same.coarse_bits = 12;
  CHECK(strata::encode(m, same) == strata::encode(m, o12));
  strata::EncodeOptions bad = o12;
  bad.coarse_bits = 10;
  CHECK_THROWS_WITH(strata::encode(m, bad), Catch::Contains("--bits-coarse"));
  }
}

TEST_CASE("degenerate triangles and unreferenced vertices are dropped and reported", "[codec]") {
  strata::Mesh m = meshgen::sphere(6, 8);
  meshgen::add_vertex(m, 5, 5, 5);  // unreferenced
  meshgen::add_tri(m, 0, 0, 1);     // repeated index
  strata::EncodeStats st;
  strata::encode(m, strata::EncodeOptions{}, &st);
  CHECK(st.dropped_degenerate == 1);
  CHECK(st.dropped_unreferenced == 1);
  CHECK(st.notes.size() == 2);
  CHECK(st.new_index.back() == UINT32_MAX);
  check_round_trip(m);
}

TEST_CASE("the encoder refuses what it cannot code", "[codec]") {
  strata::Mesh empty;
  CHECK_THROWS_AS(strata::encode(empty, strata::EncodeOptions{}), strata::EncodeError);
  strata::Mesh m = meshgen::one_triangle();
  strata::EncodeOptions o;
  o.position_bits = 17;
  CHECK_THROWS_AS(strata::encode(m, o), strata::EncodeError);
  m.positions[0] = NAN;
  CHECK_THROWS_AS(strata::encode(m, strata::EncodeOptions{}), strata::EncodeError);
  strata::Mesh bad = meshgen::one_triangle();
  bad.triangles[2] = 7;
  CHECK_THROWS_AS(strata::encode(bad, strata::EncodeOptions{}), strata::EncodeError);
}

TEST_CASE("truncated streams are refused with a status", "[codec][robustness]") {
  std::vector<uint8_t> s = check_round_trip(meshgen::fins());
  for (size_t n = 0; n < s.size(); ++n) {
    std::vector<uint8_t> cut(s.begin(), s.begin() + n);  // exact-size buffer
    Decoded d = decode(cut);
    INFO("prefix " << n);
    if (n < s[6]) CHECK(d.status == STRATA_NEED_INPUT);  // from strata_peek_header: byte 6 is its length
    else CHECK(d.status == STRATA_E_TRUNCATED);
  }
}

TEST_CASE("bit flips are refused with a status, never a crash", "[codec][robustness]") {
  std::vector<uint8_t> s = check_round_trip(meshgen::sphere(6, 8));
  for (size_t i = 0; i < s.size(); ++i)
    for (int b = 0; b < 8; ++b) {
      std::vector<uint8_t> f = s;
      f[i] ^= (uint8_t)(1u << b);
      Decoded d = decode(f);
      INFO("byte " << i << " bit " << b);
      // The CRCs cover every byte: no flipped stream is accepted.
      CHECK(strata_is_error(d.status));
    }
}

TEST_CASE("random corruption with valid checksums never crashes the decoder", "[codec][robustness]") {
  // Re-seal the packet checksums after corrupting payloads, so the entropy decoder and the
  // traversal see hostile data (the checksum test above covers the seal itself).
  // A progressive stream with intra- and inter-layer levels: every refinement sees hostile data.
  strata::Mesh m;
  meshgen::append(m, meshgen::genus3());
  meshgen::append(m, meshgen::sphere(16, 20), 10, 0, 0);
  meshgen::append(m, meshgen::fins(), 0, 10, 0);
  std::vector<uint8_t> s = check_round_trip(m);
  std::mt19937 rng(7);
  int errors = 0, accepted = 0;
  uint32_t first_packet_header = 0, n0 = 0;
  REQUIRE(strata::packet_header_parse(&s[s[6]], s.size() - s[6], 0xFFFFFFFFu, &first_packet_header, &n0) == STRATA_OK);
  const size_t start = s[6] + first_packet_header;  // past the header and the first packet's header
  for (int iter = 0; iter < 3000; ++iter) {
    std::vector<uint8_t> f = s;
    int flips = 1 + (int)(rng() % 8);
    for (int k = 0; k < flips; ++k) {
      size_t i = start + rng() % (f.size() - start);
      f[i] ^= (uint8_t)(1u << (rng() % 8));
    }
    reseal(f);
    Decoded d = decode(f);
    if (strata_is_error(d.status)) {
      ++errors;
      continue;
    }
    // A corruption that decodes still gives indices that are all in range.
    ++accepted;
    for (size_t i = 0; i < d.indices.size(); i += 3) {
      REQUIRE(d.indices[i] < d.h.vertex_count);
      REQUIRE(d.indices[i + 1] < d.h.vertex_count);
      REQUIRE(d.indices[i + 2] < d.h.vertex_count);
    }
  }
  INFO(accepted << " corruptions decoded to a mesh");
  CHECK(errors > 2000);  // nearly every corruption is caught by the range-coded structure
}

TEST_CASE("output and workspace sizes are checked exactly", "[codec][robustness]") {
  std::vector<uint8_t> s = check_round_trip(meshgen::sphere(6, 8));
  strata_header h;
  size_t need = 0, ws = 0;
  REQUIRE(strata_peek_header(s.data(), s.size(), &h, &need) == STRATA_OK);
  REQUIRE(strata_workspace_size(&h, &ws) == STRATA_OK);
  std::vector<float> pos(3 * (size_t)h.vertex_count);
  std::vector<uint16_t> idx(3 * (size_t)h.triangle_count);
  strata_mesh_view v{};
  v.positions = pos.data();
  v.vertex_capacity = h.vertex_count;
  v.indices = idx.data();
  v.index_size = 2;
  v.triangle_capacity = h.triangle_count;
  AlignedBuf buf(ws);
  CHECK(strata_decode(s.data(), s.size(), buf.p, ws - 1, &v) == STRATA_E_WORKSPACE);
  CHECK(strata_decode(s.data(), s.size(), (uint8_t*)buf.p + 1, ws - 1, &v) == STRATA_E_WORKSPACE);
  v.triangle_capacity = h.triangle_count - 1;
  CHECK(strata_decode(s.data(), s.size(), buf.p, ws, &v) == STRATA_E_OUTPUT);
  CHECK(v.triangle_count == h.triangle_count);
  v.triangle_capacity = h.triangle_count;
  CHECK(strata_decode(s.data(), s.size(), buf.p, ws, &v) == STRATA_OK);  // 16-bit indices
  CHECK(v.vertex_count == h.vertex_count);
  std::vector<uint8_t> longer = s;
  longer.push_back(0);
  CHECK(decode(longer).status == STRATA_E_CORRUPT);
  std::vector<uint8_t> bad_magic = s;
  bad_magic[0] = 'X';
  CHECK(decode(bad_magic).status == STRATA_E_MAGIC);
  std::vector<uint8_t> future = s;
  future[4] = 9;
  CHECK(decode(future).status == STRATA_E_VERSION);
}

TEST_CASE("plane residuals (format 2.4): on, off and auto give the same exact levels, they cost less on a surface", "[codec][plane]") {
  // (Level packets and the base geometry: the single-rate case has only the latter.)
  // A sphere whose vertices are jittered along the surface and pushed back onto it: the
  // predictions then miss within the surface, as on scanned meshes, not across it.
  strata::Mesh jit = meshgen::sphere(40, 56);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.02, 0.02);
  for (size_t v = 0; v < jit.positions.size() / 3; ++v) {
    double p[3];
    for (int k = 0; k < 3; ++k) p[k] = jit.positions[3 * v + k] + u(rng);
    const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (int k = 0; k < 3; ++k) jit.positions[3 * v + k] = (float)(p[k] / n);
  }
  struct Case {
    const char* name;
    strata::Mesh m;
    int bits, coarse;
    bool surface;  // the plane residuals must save 3%
    bool single;   // single-rate: only the base geometry has them
  };
  const Case cases[] = {{"jittered sphere, 12 bits", jit, 12, 0, true, false},
                        {"jittered sphere, 16 bits", jit, 16, 0, true, false},
                        {"jittered sphere, 10 bits, --bits-coarse 12", jit, 10, 12, true, false},
                        {"jittered sphere, single-rate", jit, 12, 0, true, true},
                        {"Moebius strip (stars wound both ways)", meshgen::moebius(80, 6), 12, 0, false, false},
                        {"genus 3", meshgen::genus3(), 12, 0, false, false}};
  for (const Case& c : cases) {
    INFO(c.name);
    std::vector<uint8_t> s[3];  // off, on, auto
    Decoded d[3];
    for (int mode = 0; mode < 3; ++mode) {
      strata::EncodeOptions o;
      o.position_bits = c.bits;
      o.coarse_bits = c.coarse;
      o.progressive = !c.single;
      o.plane_residuals = mode == 2 ? -1 : mode;
      // One predictor: with --bits-coarse the positions depend on it (rounded to the coarse
      // step around the prediction), and auto may pick another one per mode.
      o.intra_predictor = 0;
      o.layering_stop = 0;  // the layering levels down to their stall: the planes are theirs
      // (check_round_trip's bound is the grid's half step; --bits-coarse has its own test)
      s[mode] = c.coarse ? strata::encode(c.m, o) : testutil::check_round_trip(c.m, o);
      d[mode] = decode(s[mode]);
      REQUIRE(d[mode].status == STRATA_OK);
      REQUIRE((d[mode].h.level_count > 1) == !c.single);
      CHECK(((d[mode].h.flags & STRATA_FLAG_PLANE_RESIDUALS) != 0) == (mode != 0));
      CHECK(d[mode].h.version_minor == testutil::minor_for(d[mode].h.flags, 0));
      if (mode != 0) CHECK(d[mode].h.version_minor >= 4);
    }
    // The same levels: the residuals are coded differently, the positions are the same.
    for (int mode = 1; mode < 3; ++mode) {
      CHECK(d[mode].indices == d[0].indices);
      CHECK(d[mode].q == d[0].q);
    }
    // Auto tries every packet the forced mode writes, and keeps the smallest.
    CHECK(s[2].size() <= s[1].size());
    if (c.surface) CHECK(s[1].size() * 100 < s[0].size() * 97);
  }
}

namespace {

// Irregular meshes (a regular sphere's counts are nearly all 1), with boundaries and without.
struct NamedMesh {
  const char* name;
  strata::Mesh m;
};
std::vector<NamedMesh> irregular_meshes() {
  strata::Mesh split = meshgen::sphere(40, 56);  // every fifth triangle split at its centre
  std::vector<uint32_t> tris;
  for (size_t t = 0; t < split.triangle_count(); ++t) {
    const uint32_t* v = &split.triangles[3 * t];
    if (t % 5 != 2) {
      tris.insert(tris.end(), v, v + 3);
      continue;
    }
    double p[3];
    for (int k = 0; k < 3; ++k)
      p[k] = (split.positions[3 * v[0] + k] + split.positions[3 * v[1] + k] + split.positions[3 * v[2] + k]) / 3;
    const uint32_t x = meshgen::add_vertex(split, p[0], p[1], p[2]);
    tris.insert(tris.end(), {v[0], v[1], x, v[1], v[2], x, v[2], v[0], x});
  }
  split.triangles = tris;
  std::vector<NamedMesh> out;
  out.push_back({"sphere with split triangles", split});
  out.push_back({"bumpy torus", strata::load_mesh(std::string(STRATA_TEST_DATA_DIR) + "/example/bumpy_torus.off")});
  out.push_back({"grid with holes", meshgen::grid_with_holes(32, {{5, 5}, {20, 12}, {12, 24}})});
  out.push_back({"Moebius strip", meshgen::moebius(120, 8)});
  return out;
}

}  // namespace

TEST_CASE("compact inter-layer records (format 2.5): the same levels as 2.4's records, in fewer bits", "[codec][inter]") {
  // Meshes whose rounds remove whole contours; with and without the contraction phase.
  const NamedMesh cases[] = {{"sphere 40 x 56", meshgen::sphere(40, 56)},
                             {"sphere 24 x 32", meshgen::sphere(24, 32)},
                             {"three spheres joined", meshgen::spheres_joined(3)},
                             {"voxel box", meshgen::voxel_surface(6, 6, 6, {})}};
  for (const NamedMesh& c : cases)
    for (int keep = 0; keep < 2; ++keep) {
      INFO(c.name << (keep ? ", --preserve-topology" : ""));
      // 2.5's count contexts, 2.6's residual models and 2.8's ring records: the versions below are 2.4 and 2.5.
      const FeaturePair f = encode_both_ways(c.m, keep != 0, [](strata::EncodeOptions& o, bool on) {
        o.compact_inter = on;
        o.count_contexts = false;
        o.primed_residuals = false;
        o.compact_contraction = false;
        o.primed_base = false;
        o.layering_stop = 0;  // the layering rounds down to their stall: the inter-layer ones too
      });
      size_t records = 0;
      double bits[2] = {0, 0};
      for (int on = 0; on < 2; ++on)
        for (const strata::LevelStats& l : f.st[on].levels) {
          bits[on] += l.inter_bits;
          if (on) records += l.inter_records;
        }
      REQUIRE(records > 0);
      CHECK(bits[1] < bits[0]);
      CHECK(!(f.d[0].h.flags & STRATA_FLAG_COMPACT_INTER));
      CHECK(f.d[0].h.version_minor == 4);
      CHECK((f.d[1].h.flags & STRATA_FLAG_COMPACT_INTER));
      CHECK(f.d[1].h.version_minor == 5);
    }
}

TEST_CASE("count contexts (format 2.6): the same levels as 2.5's contexts, in fewer bits", "[codec][levels]") {
  for (const NamedMesh& c : irregular_meshes())
    for (int keep = 0; keep < 2; ++keep) {
      INFO(c.name << (keep ? ", --preserve-topology" : ""));
      // 2.6's residual models and 2.8's ring records: the versions below are 2.5 and 2.6.
      const FeaturePair f = encode_both_ways(c.m, keep != 0, [](strata::EncodeOptions& o, bool on) {
        o.count_contexts = on;
        o.primed_residuals = false;
        o.compact_contraction = false;
        o.primed_base = false;
      });
      // The same rounds: the same records, coded in other contexts.
      REQUIRE(f.st[0].levels.size() == f.st[1].levels.size());
      double bits[2] = {0, 0};
      size_t removed = 0;
      for (int on = 0; on < 2; ++on)
        for (const strata::LevelStats& l : f.st[on].levels) {
          bits[on] += l.intra_bits;
          if (on) removed += l.intra_removed;
        }
      REQUIRE(removed > 100);
      CHECK(bits[1] < bits[0]);
      CHECK(!(f.d[0].h.flags & STRATA_FLAG_COUNT_CONTEXTS));
      CHECK(f.d[0].h.version_minor == 5);
      CHECK((f.d[1].h.flags & STRATA_FLAG_COUNT_CONTEXTS));
      CHECK(f.d[1].h.version_minor == 6);
    }
}

TEST_CASE("primed residuals (format 2.7): the same levels as 2.6's models, in fewer bytes", "[codec][levels]") {
  for (const NamedMesh& c : irregular_meshes())
    for (int keep = 0; keep < 2; ++keep) {
      INFO(c.name << (keep ? ", --preserve-topology" : ""));
      const FeaturePair f =
          encode_both_ways(c.m, keep != 0, [](strata::EncodeOptions& o, bool on) {
            o.primed_residuals = on;
            o.compact_contraction = false;
            o.primed_base = false;
          });
      // The same rounds and records; the geometry sections are smaller primed (the packets'
      // predictor choices may differ).
      REQUIRE(f.st[0].levels.size() == f.st[1].levels.size());
      size_t geom[2] = {0, 0};
      for (int on = 0; on < 2; ++on)
        for (const strata::LevelStats& l : f.st[on].levels) geom[on] += l.geometry_bytes;
      CHECK(geom[1] < geom[0]);
      CHECK(f.s[1].size() < f.s[0].size());
      CHECK(!(f.d[0].h.flags & STRATA_FLAG_PRIMED_RESIDUALS));
      CHECK(f.d[0].h.version_minor == 6);
      CHECK((f.d[1].h.flags & STRATA_FLAG_PRIMED_RESIDUALS));
      CHECK(f.d[1].h.version_minor == 7);
    }
}

TEST_CASE("primed base geometry (format 2.9): the same levels, a contracted base a sixth smaller, no base larger", "[codec][levels]") {
  for (const NamedMesh& c : irregular_meshes())
    for (int mode = 0; mode < 3; ++mode) {  // contracted (the default), --preserve-topology, single-rate
      INFO(c.name << (mode == 1 ? ", --preserve-topology" : mode == 2 ? ", single-rate" : ""));
      const FeaturePair f = encode_both_ways(c.m, mode == 1, [mode](strata::EncodeOptions& o, bool on) {
        o.primed_base = on;
        o.progressive = mode != 2;
      });
      // The base geometry packet: its section starts with the prime field (4 bits), and the
      // encoder keeps the unprimed models when they code it smaller.
      const size_t g0 = f.st[0].levels[0].geometry_bytes, g1 = f.st[1].levels[0].geometry_bytes;
      INFO("base geometry " << g0 << " -> " << g1 << " bytes, " << f.st[1].levels[0].vertices << " vertices");
      CHECK(g1 <= g0 + 1);
      if (mode == 0) CHECK((double)g1 <= 0.84 * (double)g0);  // 20 to 30 vertices over the whole grid
      CHECK(!(f.d[0].h.flags & STRATA_FLAG_PRIMED_BASE));
      CHECK((f.d[1].h.flags & STRATA_FLAG_PRIMED_BASE));
      CHECK(f.d[1].h.version_minor == 9);
    }
}

TEST_CASE("split rounds (level_growth): more levels, the same finest mesh, each fine level growing the mesh less", "[codec][levels]") {
  for (const NamedMesh& c : irregular_meshes())
    for (int keep = 0; keep < 2; ++keep) {
      INFO(c.name << (keep ? ", preserve topology" : ""));
      std::vector<uint8_t> s[2];
      Decoded d[2];
      for (int split = 0; split < 2; ++split) {
        strata::EncodeOptions o;
        o.preserve_topology = keep != 0;
        o.split_rounds = split != 0;
        if (!split) o.level_growth = 1.5;  // the grouping before the split
        s[split] = testutil::check_round_trip(c.m, o);
        d[split] = decode(s[split]);
        REQUIRE(d[split].status == STRATA_OK);
      }
      // The same refinements, so the same finest mesh, numbered alike.
      CHECK(d[1].indices == d[0].indices);
      CHECK(d[1].q == d[0].q);
      const uint32_t L0 = d[0].h.level_count, L1 = d[1].h.level_count;
      CHECK(L1 >= L0);
      // The finest round (about doubling the mesh) now makes levels that grow it by about
      // sqrt(2) each, on meshes large enough for parts of 64 records.
      auto tris = [&](int k, uint32_t level) { return decode(s[k], s[k].size(), level).indices.size() / 3; };
      const double g0 = (double)tris(0, L0 - 1) / (double)tris(0, L0 - 2);
      const double g1 = (double)tris(1, L1 - 1) / (double)tris(1, L1 - 2);
      if (c.m.triangle_count() >= 2000) {
        CHECK(L1 > L0);
        CHECK(g0 > 1.7);
        CHECK(g1 < 1.6);
      }
      // Zero-flag passes over the contours cost little (the Moebius strip with
      // --preserve-topology, the most: 2.1%).
      CHECK(s[1].size() * 1000 <= s[0].size() * 1025);
    }
}

TEST_CASE("split rounds: not on a mesh with attribute seams without the wedge history (its levels code every corner's wedge again)", "[codec][levels]") {
  strata::Mesh m = meshgen::sphere(32, 48);
  meshgen::with_seams(m);
  strata::EncodeOptions on, off;
  on.wedge_history = off.wedge_history = false;
  off.split_rounds = false;
  const std::vector<uint8_t> a = testutil::check_round_trip(m, on), b = testutil::check_round_trip(m, off);
  CHECK(a == b);  // the same levels: nothing split
  // With the history (the default) a corner a level leaves alone costs a fraction of a bit:
  // the rounds are split as without seams.
  on.wedge_history = off.wedge_history = true;
  CHECK(decode(testutil::check_round_trip(m, on)).h.level_count > decode(testutil::check_round_trip(m, off)).h.level_count);
  strata::Mesh plain = meshgen::sphere(32, 48);
  CHECK(decode(testutil::check_round_trip(plain, on)).h.level_count > decode(testutil::check_round_trip(plain, off)).h.level_count);
}
