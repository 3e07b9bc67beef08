// Vertex attributes (colors, normals, texture coordinates) through every level: each level's
// attributes are the finest level's values of the vertices it has (a vertex's attributes
// never change once it exists), the finest level is within half a step of the input, the
// geomorph parents are the previous level's values, streaming equals one-shot, and the
// mesh files carry them through the command line's reader and writer.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "meshgen.hpp"
#include "roundtrip_util.hpp"
#include "strata/decoder.h"
#include "strata/encoder.hpp"

namespace {

struct Case {
  std::string name;
  strata::Mesh mesh;
};

std::vector<Case> cases() {
  std::vector<Case> v;
  {
    strata::Mesh m = meshgen::sphere(24, 32);
    v.push_back({"sphere 24x32, RGB + normals + uvs", meshgen::with_attributes(m)});
  }
  {
    strata::Mesh m = meshgen::spheres_joined(3);
    v.push_back({"three joined spheres, RGBA", meshgen::with_attributes(m, true, false, false, true)});
  }
  {
    strata::Mesh m = meshgen::genus3();
    v.push_back({"genus 3, normals only", meshgen::with_attributes(m, false, true, false)});
  }
  {
    strata::Mesh m = meshgen::moebius();
    v.push_back({"moebius, uvs only", meshgen::with_attributes(m, false, false, true)});
  }
  {
    strata::Mesh m = meshgen::soup(120, 300, 7);
    v.push_back({"soup, all", meshgen::with_attributes(m, true, true, true, true)});
  }
  return v;
}

// Largest difference between the decoded attribute of each input vertex and the input.
double worst_diff(const strata::Attribute& in, const std::vector<float>& out, size_t per_out,
                  const strata::EncodeStats& st) {
  double worst = 0;
  for (size_t i = 0; i < st.new_index.size(); ++i) {
    const uint32_t n = st.new_index[i];
    if (n == UINT32_MAX) continue;
    for (int k = 0; k < in.components; ++k)
      worst = std::max(worst, std::abs((double)out[(size_t)n * per_out + k] - in.values[i * in.components + k]));
  }
  return worst;
}

// Smallest cosine between decoded and input normals.
double worst_cos(const strata::Attribute& in, const std::vector<float>& out, const strata::EncodeStats& st) {
  double worst = 1;
  for (size_t i = 0; i < st.new_index.size(); ++i) {
    const uint32_t n = st.new_index[i];
    if (n == UINT32_MAX) continue;
    double d = 0;
    for (int k = 0; k < 3; ++k) d += (double)out[3 * (size_t)n + k] * in.values[3 * i + k];
    worst = std::min(worst, d);
  }
  return worst;
}

void check_levels(const std::vector<uint8_t>& s, const testutil::Decoded& fin) {
  const size_t cc = (fin.h.flags & STRATA_FLAG_COLOR_ALPHA) ? 4 : 3;
  std::vector<float> prev_c, prev_n, prev_u;
  for (uint32_t k = 0; k < fin.h.level_count; ++k) {
    INFO("level " << k);
    testutil::Decoded d = testutil::decode(s, s.size(), k);
    REQUIRE(d.status == STRATA_OK);
    const size_t nv = d.positions.size() / 3;
    // Stable numbering: the attributes of every vertex a level has are its finest values.
    auto same_prefix = [&](const std::vector<float>& a, const std::vector<float>& f, size_t per) {
      REQUIRE(a.size() == per * nv);
      CHECK(std::equal(a.begin(), a.end(), f.begin()));
    };
    if (!fin.colors.empty()) same_prefix(d.colors, fin.colors, cc);
    if (!fin.normals.empty()) same_prefix(d.normals, fin.normals, 3);
    if (!fin.uvs.empty()) same_prefix(d.uvs, fin.uvs, 2);
    // Parents: the older vertices keep their values; a new vertex starts between its parents.
    auto parents = [&](const std::vector<float>& own, const std::vector<float>& par, size_t per, bool normal) {
      REQUIRE(par.size() == own.size());
      const size_t fresh = k == 0 ? nv : d.first_new;
      for (size_t i = 0; i < per * std::min(fresh, nv); ++i) CHECK(par[i] == own[i]);
      for (size_t v = fresh; v < nv; ++v) {
        double len2 = 0;
        for (size_t j = 0; j < per; ++j) {
          const float x = par[per * v + j];
          CHECK(std::isfinite(x));
          if (!normal) CHECK((x >= -1e-6f && x <= 1 + 1e-6f));  // colors and these uvs lie in [0, 1]
          len2 += (double)x * x;
        }
        if (normal) CHECK(std::abs(len2 - 1) < 1e-3);
      }
    };
    if (!d.colors.empty()) parents(d.colors, d.parent_colors, cc, false);
    if (!d.normals.empty()) parents(d.normals, d.parent_normals, 3, true);
    if (!d.uvs.empty()) parents(d.uvs, d.parent_uvs, 2, false);
  }
}

// The streaming decoder, one byte at a time, ends with the one-shot attributes.
void check_streaming(const std::vector<uint8_t>& s, const testutil::Decoded& fin) {
  strata_header h;
  size_t need = 0, wsz = 0;
  REQUIRE(strata_peek_header(s.data(), s.size(), &h, &need) == STRATA_OK);
  REQUIRE(strata_decoder_workspace_size(&h, &wsz) == STRATA_OK);
  testutil::AlignedBuf ws(wsz);
  strata_decoder* d = nullptr;
  REQUIRE(strata_decoder_init(ws.p, wsz, &h, &d) == STRATA_OK);
  size_t at = 0;
  strata_status st;
  while ((st = strata_decoder_step(d)) != STRATA_END) {
    REQUIRE(!strata_is_error(st));
    if (st == STRATA_NEED_INPUT) {
      size_t used = 0;
      REQUIRE(at < s.size());
      REQUIRE(!strata_is_error(strata_decoder_feed(d, s.data() + at, 1, &used)));
      at += used;
    }
  }
  std::vector<float> pos(3 * (size_t)h.vertex_count), col(4 * (size_t)h.vertex_count), nor(3 * (size_t)h.vertex_count),
      uv(2 * (size_t)h.vertex_count);
  std::vector<uint32_t> idx(3 * (size_t)h.triangle_count);
  strata_mesh_view v{};
  v.positions = pos.data();
  v.vertex_capacity = h.vertex_count;
  v.indices = idx.data();
  v.index_size = 4;
  v.triangle_capacity = h.triangle_count;
  v.colors = col.data();
  v.normals = nor.data();
  v.uvs = uv.data();
  REQUIRE(strata_decoder_export(d, &v, nullptr) == STRATA_OK);
  if (!fin.colors.empty()) CHECK(std::equal(fin.colors.begin(), fin.colors.end(), col.begin()));
  if (!fin.normals.empty()) CHECK(std::equal(fin.normals.begin(), fin.normals.end(), nor.begin()));
  if (!fin.uvs.empty()) CHECK(std::equal(fin.uvs.begin(), fin.uvs.end(), uv.begin()));
}

}  // namespace

TEST_CASE("attributes come through every level, exact to their grid", "[attributes]") {
  for (const Case& c : cases()) {
    for (int mode = 0; mode < 3; ++mode) {
      INFO(c.name << ", " << (mode == 0 ? "progressive" : mode == 1 ? "--preserve-topology" : "single-rate"));
      strata::EncodeOptions opt;
      opt.preserve_topology = mode == 1;
      opt.progressive = mode != 2;
      strata::EncodeStats st;
      const std::vector<uint8_t> s = testutil::check_round_trip(c.mesh, opt, &st);
      testutil::Decoded fin = testutil::decode(s);
      REQUIRE(fin.status == STRATA_OK);
      CHECK(st.attribute_bytes > 0);
      CHECK(st.notes.empty());
      const strata::Mesh& m = c.mesh;
      // Within half a step of the grid: colors on 2^8 - 1 steps, uvs on (extent / (2^12 - 1)).
      if (m.colors.present()) {
        REQUIRE((fin.h.flags & STRATA_FLAG_COLORS) != 0);
        CHECK(((fin.h.flags & STRATA_FLAG_COLOR_ALPHA) != 0) == (m.colors.components == 4));
        CHECK(worst_diff(m.colors, fin.colors, (size_t)m.colors.components, st) <= 0.5 / 255 + 1e-6);
      }
      if (m.uvs.present()) {
        REQUIRE((fin.h.flags & STRATA_FLAG_UVS) != 0);
        double ext = 0;
        for (int k = 0; k < 2; ++k) {
          float lo = 1e30f, hi = -1e30f;
          for (size_t i = k; i < m.uvs.values.size(); i += 2) lo = std::min(lo, m.uvs.values[i]), hi = std::max(hi, m.uvs.values[i]);
          ext = std::max(ext, (double)hi - lo);
        }
        CHECK(worst_diff(m.uvs, fin.uvs, 2, st) <= 0.5 * ext / 4095 * (1 + 1e-4) + 1e-6);
      }
      if (m.normals.present()) {
        REQUIRE((fin.h.flags & STRATA_FLAG_NORMALS) != 0);
        // 10-bit octahedral: about 0.2 degrees at worst.
        CHECK(worst_cos(m.normals, fin.normals, st) >= std::cos(0.5 * 3.14159265358979 / 180));
      }
      check_levels(s, fin);
      check_streaming(s, fin);
      // The levels report their attribute sections, and they add up.
      size_t sum = 0;
      for (const auto& ls : st.levels) sum += ls.attribute_bytes;
      CHECK(sum == st.attribute_bytes);
      std::vector<strata_level_info> li(fin.h.level_count);
      uint32_t n = 0;
      REQUIRE(strata_stream_levels(s.data(), s.size(), li.data(), (uint32_t)li.size(), &n) == STRATA_OK);
      size_t listed = 0;
      for (const auto& l : li) listed += l.attribute_bytes;
      CHECK(listed == st.attribute_bytes);
    }
  }
}

TEST_CASE("attribute grids follow the bit options", "[attributes]") {
  strata::Mesh m = meshgen::sphere(16, 24);
  meshgen::with_attributes(m);
  size_t last = 0;
  for (int bits : {4, 8, 12}) {
    INFO(bits << " bits");
    strata::EncodeOptions opt;
    opt.color_bits = bits;
    opt.normal_bits = bits;
    opt.uv_bits = bits;
    strata::EncodeStats st;
    const std::vector<uint8_t> s = testutil::check_round_trip(m, opt, &st);
    testutil::Decoded fin = testutil::decode(s);
    REQUIRE(fin.status == STRATA_OK);
    const double M = (1 << bits) - 1;
    CHECK(worst_diff(m.colors, fin.colors, 3, st) <= 0.5 / M + 1e-6);
    CHECK(st.attribute_bytes > last);  // finer grids cost more
    last = st.attribute_bytes;
  }
  strata::EncodeOptions off;
  off.attributes = false;
  strata::EncodeStats st;
  const std::vector<uint8_t> s = strata::encode(m, off, &st);
  testutil::Decoded d = testutil::decode(s);
  REQUIRE(d.status == STRATA_OK);
  CHECK((d.h.flags & (STRATA_FLAG_COLORS | STRATA_FLAG_NORMALS | STRATA_FLAG_UVS)) == 0);
  CHECK(d.colors.empty());
  CHECK(st.notes.size() == 1);
  strata::EncodeOptions bad;
  bad.normal_bits = 1;
  CHECK_THROWS_AS(strata::encode(m, bad), strata::EncodeError);
}

TEST_CASE("per-corner attributes: one value per vertex, seams counted in a note", "[attributes]") {
  strata::Mesh m = meshgen::sphere(8, 12);
  meshgen::with_attributes(m, false, true, false);
  // The same normals, given per corner (as OBJ's vn indices do): no seam.
  strata::Mesh pc = m;
  pc.normals.corners = pc.triangles;
  strata::EncodeStats st;
  testutil::check_round_trip(pc, strata::EncodeOptions{}, &st);
  CHECK(st.notes.empty());
  // A seam: the corners of the first triangle get a normal of their own.
  pc.normals.values.insert(pc.normals.values.end(), {0.0f, 0.0f, -1.0f});
  const uint32_t extra = (uint32_t)(pc.normals.values.size() / 3 - 1);
  for (int j = 0; j < 3; ++j) pc.normals.corners[j] = extra;
  testutil::check_round_trip(pc, strata::EncodeOptions{}, &st);
  REQUIRE(st.notes.size() == 1);
  CHECK(st.notes[0].find("seams are not coded") != std::string::npos);
  // A corner index out of range is refused, naming the triangle.
  pc.normals.corners[4] = 1000000;
  CHECK_THROWS_WITH(strata::encode(pc, strata::EncodeOptions{}), Catch::Contains("triangle 1 corner 1"));
}

TEST_CASE("attributes are predicted: smooth attributes cost well below their raw bits", "[attributes]") {
  strata::Mesh m = meshgen::sphere(48, 64);
  meshgen::with_attributes(m);
  strata::EncodeStats st;
  testutil::check_round_trip(m, strata::EncodeOptions{}, &st);
  // Raw: 3 x 8 (colors) + 2 x 10 (normals) + 2 x 12 (uvs) = 68 bits per vertex.
  const double bpv = 8.0 * st.attribute_bytes / st.vertices;
  INFO(bpv << " bits per vertex");
  CHECK(bpv < 68.0 / 2);
}
