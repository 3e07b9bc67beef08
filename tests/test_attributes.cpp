// Vertex attributes (colors, normals, texture coordinates) through every level: each level's
// attributes are the finest level's values of the vertices it has (a vertex's attributes
// never change once it exists; with STRATA_FLAG_NORMALS_LAST, the default for normals, the
// levels before the last show the normals of their own surface instead), the finest level is
// within half a step of the input, the geomorph parents are the previous level's values,
// streaming equals one-shot, and the mesh files carry them through the command line's reader
// and writer.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <array>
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

// STRATA_FLAG_NORMALS_LAST: a level before the last shows, at each vertex, the normal of its
// star in that level (the sum of its triangles' cross products), octahedral-quantized, one
// orientation for the whole level. Checked against the same sum in doubles over the exported
// level; stars whose cross products nearly cancel are skipped (returns how many were checked).
size_t check_computed_normals(const testutil::Decoded& d) {
  const size_t nv = d.positions.size() / 3;
  std::vector<double> sum(3 * nv, 0.0), mag(nv, 0.0);
  for (size_t t = 0; t < d.indices.size() / 3; ++t)
    for (int j = 0; j < 3; ++j) {
      const uint32_t v = d.indices[3 * t + j], a = d.indices[3 * t + (j + 1) % 3], b = d.indices[3 * t + (j + 2) % 3];
      double e[3], f[3];
      for (int k = 0; k < 3; ++k) {
        e[k] = (double)d.positions[3 * a + k] - d.positions[3 * v + k];
        f[k] = (double)d.positions[3 * b + k] - d.positions[3 * v + k];
      }
      const double c[3] = {e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]};
      for (int k = 0; k < 3; ++k) sum[3 * v + k] += c[k];
      mag[v] += std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    }
  size_t checked = 0, agree = 0, oppose = 0;
  for (size_t v = 0; v < nv; ++v) {
    const double* n = &sum[3 * v];
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0.05 * mag[v])) continue;
    const double dot = (n[0] * d.normals[3 * v] + n[1] * d.normals[3 * v + 1] + n[2] * d.normals[3 * v + 2]) / len;
    ++checked;
    // 10-bit octahedral codes: within about 0.2 degrees.
    if (dot > std::cos(0.5 * 3.14159265358979 / 180)) ++agree;
    if (dot < -std::cos(0.5 * 3.14159265358979 / 180)) ++oppose;
  }
  CHECK((agree == checked || oppose == checked));
  return checked;
}

void check_levels(const std::vector<uint8_t>& s, const testutil::Decoded& fin) {
  const size_t cc = (fin.h.flags & STRATA_FLAG_COLOR_ALPHA) ? 4 : 3;
  const bool computed = (fin.h.flags & STRATA_FLAG_NORMALS_LAST) != 0;
  std::vector<float> prev_n;  // the level before's normals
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
    const bool last = k + 1 == fin.h.level_count;
    if (!fin.colors.empty()) same_prefix(d.colors, fin.colors, cc);
    if (!fin.normals.empty() && (!computed || last)) same_prefix(d.normals, fin.normals, 3);
    if (!fin.normals.empty() && computed && !last) CHECK(check_computed_normals(d) > nv / 2);
    // Parents: the older vertices keep their values (computed normals: start at the level
    // before's); a new vertex starts between its parents.
    auto parents = [&](const std::vector<float>& own, const std::vector<float>& par, size_t per, bool normal) {
      REQUIRE(par.size() == own.size());
      const size_t fresh = k == 0 ? nv : d.first_new;
      const std::vector<float>& old = normal && computed && k > 0 ? prev_n : own;
      REQUIRE(old.size() >= per * std::min(fresh, nv));
      for (size_t i = 0; i < per * std::min(fresh, nv); ++i) CHECK(par[i] == old[i]);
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
    prev_n = d.normals;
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
    for (int mode = 0; mode < 4; ++mode) {
      if (mode == 3 && !c.mesh.normals.present()) continue;
      INFO(c.name << ", "
                  << (mode == 0   ? "progressive"
                      : mode == 1 ? "--preserve-topology"
                      : mode == 2 ? "single-rate"
                                  : "--coarse-normals coded"));
      strata::EncodeOptions opt;
      opt.preserve_topology = mode == 1;
      opt.progressive = mode != 2;
      opt.coarse_normals_coded = mode == 3;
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
        CHECK(((fin.h.flags & STRATA_FLAG_NORMALS_LAST) != 0) == (mode != 3));
        // 2.3 for normals at the finest level, unless 2.4's or 2.5's features need more
        const uint32_t want = testutil::minor_for(fin.h.flags, mode != 3 ? 3 : 0, st.attribute_max_predictor);
        CHECK(fin.h.version_minor == want);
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

TEST_CASE("per-corner attributes without a seam stay one value per vertex", "[attributes]") {
  strata::Mesh m = meshgen::sphere(8, 12);
  meshgen::with_attributes(m, false, true, false);
  // The same normals, given per corner (as OBJ's vn indices do): no seam, no wedges.
  strata::Mesh pc = m;
  pc.normals.corners = pc.triangles;
  strata::EncodeStats st;
  const std::vector<uint8_t> s = testutil::check_round_trip(pc, strata::EncodeOptions{}, &st);
  CHECK(st.notes.empty());
  const testutil::Decoded d = testutil::decode(s);
  CHECK(!(d.h.flags & STRATA_FLAG_WEDGES));
  CHECK(d.h.output_vertex_count == d.h.vertex_count);
  CHECK(d.h.version_minor == testutil::minor_for(d.h.flags, 3));  // normals at the finest level (2.3)
  CHECK((d.h.flags & STRATA_FLAG_NORMALS_LAST));
  // A corner index out of range is refused, naming the triangle.
  pc.normals.corners[4] = 1000000;
  CHECK_THROWS_WITH(strata::encode(pc, strata::EncodeOptions{}), Catch::Contains("triangle 1 corner 1"));
}

namespace {

// The input's per-corner values of a seam mesh, per stream vertex (EncodeStats::new_index).
struct CornerValues {
  std::vector<std::vector<std::array<float, 5>>> of;  // uv, normal
  CornerValues(const strata::Mesh& m, const strata::EncodeStats& st) : of(st.vertices) {
    for (size_t c = 0; c < m.triangles.size(); ++c) {
      const uint32_t v = st.new_index[m.triangles[c]];
      const float* u = &m.uvs.values[2 * (size_t)m.uvs.corners[c]];
      const float* n = &m.normals.values[3 * (size_t)m.normals.corners[c]];
      of[v].push_back({u[0], u[1], n[0], n[1], n[2]});
    }
  }
};

// Equal within the quantization: 12-bit uvs over a range of about 1.1, 10-bit normals.
bool close(const std::array<float, 5>& a, const float* uv, const float* n) {
  const double d = (double)a[2] * n[0] + (double)a[3] * n[1] + (double)a[4] * n[2];
  return std::fabs(a[0] - uv[0]) < 4e-4 && std::fabs(a[1] - uv[1]) < 4e-4 && d > 0.999;
}

}  // namespace

TEST_CASE("attribute seams: per-corner uvs and normals (and per-vertex colors) stay sharp and uncracked on every level", "[attributes][seams]") {
  strata::Mesh m = meshgen::sphere(16, 24);
  meshgen::with_seams(m);
  for (int mode = 0; mode < 4; ++mode) {
    const bool preserve = (mode & 1) != 0;
    // Coded: every level codes the input's normals (2.2). Else (the default, format 2.10) the
    // levels before the last show their own surface's normals, one per vertex for all its
    // wedges, and the last codes every wedge's.
    const bool coded = mode < 2;
    INFO((preserve ? "--preserve-topology" : "with contraction") << (coded ? ", coarse normals coded" : ""));
    strata::EncodeOptions opt;
    opt.preserve_topology = preserve;
    opt.coarse_normals_coded = coded;
    strata::EncodeStats st;
    const std::vector<uint8_t> s = testutil::check_round_trip(m, opt, &st);
    REQUIRE(st.notes.size() == 1);
    CHECK(st.notes[0].find("attribute seams") != std::string::npos);
    const CornerValues want(m, st);
    const testutil::Decoded d = testutil::decode(s);
    REQUIRE(d.status == STRATA_OK);
    REQUIRE((d.h.flags & STRATA_FLAG_WEDGES));
    CHECK(((d.h.flags & STRATA_FLAG_SEAM_NORMALS) != 0) == !coded);
    CHECK(((d.h.flags & STRATA_FLAG_NORMALS_LAST) != 0) == !coded);
    CHECK(d.h.version_minor == testutil::minor_for(d.h.flags, 2, st.attribute_max_predictor));
    CHECK((d.h.flags & STRATA_FLAG_WEDGE_HISTORY));
    CHECK(d.h.version_minor == 13);  // (the wedge history, the default with seams)
    // Vertices are duplicated at the seams only: more than one per vertex, far fewer than one
    // per corner (the flat lower half has a wedge per triangle around each of its vertices).
    CHECK(d.h.output_vertex_count > d.h.vertex_count);
    CHECK(d.h.output_vertex_count < 3 * d.h.triangle_count / 2);
    REQUIRE(d.sources.size() == d.h.output_vertex_count);
    // The finest level: every corner has its input corner's values (the triangles as a
    // multiset: each output triangle is matched to an unused input triangle of the same
    // stream vertices and orientation).
    std::map<testutil::Tri, std::vector<size_t>> input;
    for (size_t t = 0; t < m.triangle_count(); ++t)
      input[testutil::canonical(st.new_index[m.triangles[3 * t]], st.new_index[m.triangles[3 * t + 1]],
                                st.new_index[m.triangles[3 * t + 2]])]
          .push_back(t);
    size_t matched = 0;
    for (size_t t = 0; t < d.indices.size() / 3; ++t) {
      const uint32_t* o = &d.indices[3 * t];
      const uint32_t sv[3] = {d.sources[o[0]], d.sources[o[1]], d.sources[o[2]]};
      auto it = input.find(testutil::canonical(sv[0], sv[1], sv[2]));
      REQUIRE(it != input.end());
      REQUIRE(!it->second.empty());
      const size_t it_t = it->second.back();
      it->second.pop_back();
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
          const size_t c = 3 * it_t + i;
          if (st.new_index[m.triangles[c]] != sv[j]) continue;
          const float* u = &m.uvs.values[2 * (size_t)m.uvs.corners[c]];
          const float* n = &m.normals.values[3 * (size_t)m.normals.corners[c]];
          const std::array<float, 5> a = {u[0], u[1], n[0], n[1], n[2]};
          CHECK(close(a, &d.uvs[2 * (size_t)o[j]], &d.normals[3 * (size_t)o[j]]));
          ++matched;
        }
    }
    CHECK(matched == 3 * m.triangle_count());
    // The output vertices of one stream vertex have different values (no needless duplicates).
    // Colors are per vertex: every wedge of a vertex has its color, within the 8-bit step.
    for (size_t o = 0; o < d.sources.size(); ++o) {
      size_t in = 0;
      while (st.new_index[in] != d.sources[o]) ++in;
      for (int k = 0; k < 3; ++k) CHECK(std::fabs(d.colors[3 * o + k] - m.colors.values[3 * in + k]) <= 0.5f / 255 + 1e-6f);
    }
    for (size_t o = 1; o < d.sources.size(); ++o)
      if (d.sources[o] == d.sources[o - 1])
        CHECK((d.uvs[2 * o] != d.uvs[2 * o - 2] || d.uvs[2 * o + 1] != d.uvs[2 * o - 1] ||
               d.normals[3 * o] != d.normals[3 * o - 3] || d.normals[3 * o + 1] != d.normals[3 * o - 2] ||
               d.normals[3 * o + 2] != d.normals[3 * o - 1]));
    // Every level: output vertices of one stream vertex share its position (no crack), and
    // every corner carries one of its vertex's input values (seams stay sharp: nothing is
    // blended across them). Levels grow; the geomorph starts are finite.
    std::vector<uint32_t> fine_first(d.h.vertex_count, UINT32_MAX);
    for (size_t o = d.sources.size(); o-- > 0;) fine_first[d.sources[o]] = (uint32_t)o;
    uint32_t prev_out = 0;
    for (uint32_t k = 0; k < d.h.level_count; ++k) {
      INFO("level " << k);
      const testutil::Decoded l = testutil::decode(s, s.size(), k);
      REQUIRE(l.status == STRATA_OK);
      const uint32_t nout = (uint32_t)l.sources.size();
      CHECK(nout > prev_out);
      prev_out = nout;
      std::vector<uint32_t> first(d.h.vertex_count, UINT32_MAX);
      for (uint32_t o = 0; o < nout; ++o) {
        REQUIRE(l.sources[o] < d.h.vertex_count);
        if (o > 0) REQUIRE(l.sources[o] >= l.sources[o - 1]);  // a vertex's wedges are consecutive
        if (first[l.sources[o]] == UINT32_MAX) first[l.sources[o]] = o;
        for (int q = 0; q < 3; ++q) REQUIRE(l.positions[3 * (size_t)o + q] == l.positions[3 * (size_t)first[l.sources[o]] + q]);
        for (int q = 0; q < 2; ++q) REQUIRE(std::isfinite(l.parent_uvs[2 * (size_t)o + q]));
        // The vertex's color, as the finest level has it.
        const uint32_t fo = fine_first[l.sources[o]];
        for (int q = 0; q < 3; ++q) REQUIRE(l.colors[3 * (size_t)o + q] == d.colors[3 * (size_t)fo + q]);
      }
      // A coarse level's computed normals: unit length, the same for every wedge of a vertex;
      // its corners then carry one of the vertex's input uvs.
      const bool preview = !coded && k + 1 < d.h.level_count;
      size_t bad = 0;
      for (size_t c = 0; c < l.indices.size(); ++c) {
        const uint32_t o = l.indices[c];
        REQUIRE(o < nout);
        const float* n = &l.normals[3 * (size_t)o];
        if (preview) {
          const float* n0 = &l.normals[3 * (size_t)first[l.sources[o]]];
          REQUIRE((n[0] == n0[0] && n[1] == n0[1] && n[2] == n0[2]));
          REQUIRE(std::fabs(n[0] * n[0] + n[1] * n[1] + n[2] * n[2] - 1.0f) < 1e-3f);
        }
        bool any = false;
        for (const auto& a : want.of[l.sources[o]])
          any = any || close(a, &l.uvs[2 * (size_t)o], preview ? &a[2] : n);
        bad += !any;
      }
      CHECK(bad == 0);
    }
  }
}

TEST_CASE("wedge repeats (format 2.9): the same levels, a uv seam across smooth normals costs less", "[attributes][seams]") {
  // with_seams: a uv seam along a meridian, smooth normals above the equator (there a seam
  // vertex's wedges share their normal) and flat ones below.
  strata::Mesh m = meshgen::sphere(24, 32);
  meshgen::with_seams(m);
  for (bool preserve : {false, true}) {
    INFO((preserve ? "--preserve-topology" : "with contraction"));
    const testutil::FeaturePair b = testutil::encode_both_ways(m, preserve, [](strata::EncodeOptions& o, bool on) { o.wedge_repeats = on; });
    const strata::EncodeStats(&st)[2] = b.st;
    const testutil::Decoded &d0 = b.d[0], &d1 = b.d[1];
    CHECK(!(d0.h.flags & STRATA_FLAG_WEDGE_REPEATS));
    CHECK((d1.h.flags & STRATA_FLAG_WEDGE_REPEATS));
    CHECK(d1.h.version_minor == 13);  // (with the wedge history)
    INFO("attribute bytes " << st[0].attribute_bytes << " -> " << st[1].attribute_bytes);
    CHECK((double)st[1].attribute_bytes < 0.95 * (double)st[0].attribute_bytes);
  }
}

TEST_CASE("wedge history (format 2.13): the same levels, the corners a level leaves alone cost less", "[attributes][seams]") {
  strata::Mesh m = meshgen::sphere(24, 32);
  meshgen::with_seams(m);
  for (bool preserve : {false, true}) {
    INFO((preserve ? "--preserve-topology" : "with contraction"));
    const testutil::FeaturePair b = testutil::encode_both_ways(m, preserve, [](strata::EncodeOptions& o, bool on) {
      o.wedge_history = on;
      // (the history's streams split the rounds and take the levels' growth as given; 2.12's
      // neither, so here both alike)
      o.split_rounds = false;
      o.level_growth = 1.5;
    });
    const strata::EncodeStats(&st)[2] = b.st;
    REQUIRE(st[1].levels.size() >= 3);
    const testutil::Decoded &d0 = b.d[0], &d1 = b.d[1];
    CHECK(!(d0.h.flags & STRATA_FLAG_WEDGE_HISTORY));
    CHECK((d1.h.flags & STRATA_FLAG_WEDGE_HISTORY));
    CHECK(d0.h.version_minor == 10);  // (normals at the finest level with seams)
    CHECK(d1.h.version_minor == 13);
    // The workspace holds the history's vertex bytes: one per corner.
    CHECK(d1.h.workspace_bytes >= d0.h.workspace_bytes + 3 * d1.h.triangle_count);
    INFO("attribute bytes " << st[0].attribute_bytes << " -> " << st[1].attribute_bytes);
    CHECK(st[1].attribute_bytes < st[0].attribute_bytes);
  }
  // A single-level stream codes each corner once: no history (nor its version).
  strata::EncodeOptions single;
  single.progressive = false;
  const testutil::Decoded one = testutil::decode(testutil::check_round_trip(m, single));
  REQUIRE(one.status == STRATA_OK);
  CHECK((one.h.flags & STRATA_FLAG_WEDGES));
  CHECK(!(one.h.flags & STRATA_FLAG_WEDGE_HISTORY));
  CHECK(one.h.version_minor < 13);
}

namespace {

// The attribute bytes of m's stream with the attribute predictor fixed (-1: the encoder's
// choice), after a round trip; the version is the oldest that has what the stream uses.
size_t attribute_bytes_with(const strata::Mesh& m, bool progressive, int predictor) {
  strata::EncodeOptions o;
  o.progressive = progressive;
  o.attribute_predictor = predictor;
  strata::EncodeStats st;
  const std::vector<uint8_t> s = testutil::check_round_trip(m, o, &st);
  const testutil::Decoded d = testutil::decode(s);
  REQUIRE(d.status == STRATA_OK);
  CHECK(d.h.version_minor == testutil::minor_for(d.h.flags, 0, st.attribute_max_predictor));
  if (predictor >= 0) CHECK(st.attribute_max_predictor == (uint32_t)predictor);
  return st.attribute_bytes;
}

}  // namespace

TEST_CASE("normals at the finest level with seams (format 2.10): no normal bits before the last level, whole stars across uv seams", "[attributes][seams]") {
  strata::Mesh m = meshgen::sphere(24, 32);
  meshgen::with_seams(m);
  for (bool preserve : {false, true}) {
    INFO((preserve ? "--preserve-topology" : "with contraction"));
    strata::EncodeOptions o;
    o.preserve_topology = preserve;
    strata::EncodeStats last, coded;
    const std::vector<uint8_t> a = testutil::check_round_trip(m, o, &last);
    o.coarse_normals_coded = true;
    const std::vector<uint8_t> b = testutil::check_round_trip(m, o, &coded);
    const testutil::Decoded da = testutil::decode(a), db = testutil::decode(b);
    REQUIRE(da.status == STRATA_OK);
    REQUIRE(db.status == STRATA_OK);
    CHECK((da.h.flags & STRATA_FLAG_SEAM_NORMALS));
    CHECK(!(db.h.flags & STRATA_FLAG_SEAM_NORMALS));
    // The finest level is the same mesh with the same values either way.
    CHECK(da.indices == db.indices);
    CHECK(da.sources == db.sources);
    CHECK(da.normals == db.normals);
    CHECK(da.uvs == db.uvs);
    INFO("attribute bytes: coarse normals coded " << coded.attribute_bytes << ", at the finest level " << last.attribute_bytes);
    CHECK((double)last.attribute_bytes < 0.9 * (double)coded.attribute_bytes);
  }
  // Smooth normals everywhere: only the uv seam (a meridian) splits wedges. Over the whole star
  // a seam vertex's normal is predicted from all its triangles, not the half on its chart.
  for (size_t c = 0; c < m.triangles.size(); ++c) {
    const float* x = &m.positions[3 * (size_t)m.triangles[c]];
    for (int k = 0; k < 3; ++k) m.normals.values[3 * c + k] = x[k];
  }
  size_t bytes[3];
  const int preds[3] = {2, 6, -1};
  for (int i = 0; i < 3; ++i) bytes[i] = attribute_bytes_with(m, true, preds[i]);  // (2.10: seam normals)
  INFO("attribute bytes: wedge stars " << bytes[0] << ", whole stars " << bytes[1] << ", auto " << bytes[2]);
  CHECK(bytes[1] < bytes[0]);
  CHECK(bytes[2] <= std::min(bytes[0], bytes[1]) + 8);
}

// Box-mapped uvs (as bench_seams makes them): each triangle in the chart of its normal's
// dominant axis and sign, its corners the position projected on the other two axes, the six
// charts in the cells of a 3 x 2 atlas. A uv's cell names its chart.
int box_cell(const float* uv) { return (int)std::floor(uv[0] * 3.0f) + 3 * (int)std::floor(uv[1] * 2.0f); }
void box_map(strata::Mesh& m) {
  m.uvs = {};
  m.uvs.components = 2;
  m.uvs.corners.resize(m.triangles.size());
  for (size_t t = 0; 3 * t < m.triangles.size(); ++t) {
    const float* a = &m.positions[3 * (size_t)m.triangles[3 * t]];
    const float* b = &m.positions[3 * (size_t)m.triangles[3 * t + 1]];
    const float* c = &m.positions[3 * (size_t)m.triangles[3 * t + 2]];
    const double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, f[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double n[3] = {e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]};
    int ax = 0;
    for (int k = 1; k < 3; ++k)
      if (std::fabs(n[k]) > std::fabs(n[ax])) ax = k;
    const int cell = 2 * ax + (n[ax] > 0), cx = cell % 3, cy = cell / 3;
    for (int j = 0; j < 3; ++j) {
      const float* x = &m.positions[3 * (size_t)m.triangles[3 * t + j]];
      m.uvs.values.push_back((float)((cx + 0.5 + 0.45 * x[(ax + 1) % 3]) / 3.0));
      m.uvs.values.push_back((float)((cy + 0.5 + 0.45 * x[(ax + 2) % 3]) / 2.0));
      m.uvs.corners[3 * t + j] = (uint32_t)(3 * t + j);
    }
  }
}

// Per stream vertex of d (a finest-level decode), the atlas cells of its wedges.
std::vector<uint32_t> vertex_cells(const testutil::Decoded& d) {
  std::vector<uint32_t> cells(d.h.vertex_count, 0);
  for (size_t o = 0; o < d.sources.size(); ++o) {
    const int c = box_cell(&d.uvs[2 * o]);
    REQUIRE((c >= 0 && c < 6));
    cells[d.sources[o]] |= 1u << c;
  }
  return cells;
}

TEST_CASE("coarse levels keep a box-mapped mesh's charts apart: a triangle takes one chart's uvs whenever its vertices share one", "[attributes][seams]") {
  // Box-mapped spheres. On a coarse level a triangle whose three vertices all have a wedge in
  // some chart must use that chart at every corner (corners from two charts would stretch the
  // texture across the atlas); only where no chart has all three may its corners differ. In
  // the levels the contraction phase makes, the contraction order (seam_contraction, the
  // default) leaves at most two thirds of the such triangles that the order of a mesh without
  // seams leaves (59% and 3% of them on these spheres) and fewer than one in eight.
  for (const auto& rs : {std::array<int, 2>{24, 32}, std::array<int, 2>{40, 56}}) {
    strata::Mesh m = meshgen::sphere(rs[0], rs[1]);
    box_map(m);
    for (bool preserve : {false, true}) {
      INFO("sphere " << rs[0] << " x " << rs[1] << (preserve ? ", --preserve-topology" : ", with contraction"));
      size_t split[2] = {0, 0}, coarse[2] = {0, 0};
      for (int aware = 0; aware < 2; ++aware) {
        if (preserve && aware == 0) continue;
        INFO((aware ? "seam contraction" : "seam contraction off"));
        strata::EncodeOptions o;
        o.preserve_topology = preserve;
        o.seam_contraction = aware == 1;
        strata::EncodeStats st;
        const std::vector<uint8_t> s = testutil::check_round_trip(m, o, &st);
        const testutil::Decoded d = testutil::decode(s);
        REQUIRE(d.status == STRATA_OK);
        REQUIRE((d.h.flags & STRATA_FLAG_WEDGES));
        REQUIRE(st.contraction_levels + 1 < d.h.level_count);
        const std::vector<uint32_t> cells = vertex_cells(d);
        for (uint32_t k = 0; k + 1 < d.h.level_count; ++k) {
          INFO("level " << k);
          const testutil::Decoded l = testutil::decode(s, s.size(), k);
          REQUIRE(l.status == STRATA_OK);
          const bool contraction = k < st.contraction_levels;  // (the counts: the levels the contraction phase made)
          for (size_t t = 0; 3 * t < l.indices.size(); ++t) {
            const uint32_t* c = &l.indices[3 * t];
            coarse[aware] += contraction;
            if (!(cells[l.sources[c[0]]] & cells[l.sources[c[1]]] & cells[l.sources[c[2]]])) {
              split[aware] += contraction;
              continue;
            }
            const int c0 = box_cell(&l.uvs[2 * (size_t)c[0]]);
            CHECK(box_cell(&l.uvs[2 * (size_t)c[1]]) == c0);
            CHECK(box_cell(&l.uvs[2 * (size_t)c[2]]) == c0);
          }
        }
      }
      INFO("contraction levels' triangles without a chart all three vertices share: " << split[1] << " of "
           << coarse[1] << "; seam contraction off: " << split[0] << " of " << coarse[0]);
      if (preserve) continue;  // (no contraction levels)
      REQUIRE(coarse[1] > 0);
      CHECK(coarse[0] == coarse[1]);  // (the contraction levels double: the same counts)
      CHECK(split[1] < coarse[1] / 8);
      CHECK(3 * split[1] < 2 * split[0]);
    }
  }
}

TEST_CASE("the distance predictor is format 2.2, streams without it stay 2.0", "[attributes]") {
  strata::Mesh m = meshgen::sphere(24, 32);
  meshgen::with_attributes(m);
  strata::EncodeOptions o;
  o.coarse_normals_coded = true;  // (normals at the finest level are 2.3)
  o.plane_residuals = 0;          // (plane residuals 2.4,
  o.contraction_placement = strata::EncodeOptions::ContractionPlacement::centroid;  // vertex placement 2.4,
  o.compact_inter = false;                                                          // compact records 2.5,
  o.count_contexts = false;                                                         // count contexts 2.6,
  o.primed_residuals = false;                                                       // primed residuals 2.7
  o.compact_contraction = false;                                                    // ring records 2.8,
  o.primed_base = false;                                                            // a primed base 2.9)
  o.attribute_predictor = 4;
  const testutil::Decoded d4 = testutil::decode(testutil::check_round_trip(m, o));
  CHECK(d4.h.version_minor == 2);
  o.attribute_predictor = 1;
  const testutil::Decoded d1 = testutil::decode(testutil::check_round_trip(m, o));
  CHECK(d1.h.version_minor == 0);
}

TEST_CASE("the affine predictor (format 2.9): uvs that are a linear map of the positions cost far less with it", "[attributes]") {
  // uv = a linear map of the position (a planar projection, as box mapping gives inside a
  // chart): the affine map of a known triangle across the star predicts it up to the surface's
  // bend across the triangles; the neighbours' means miss by about an edge's worth.
  for (int single = 0; single < 2; ++single) {
    INFO((single ? "single-rate" : "progressive"));
    strata::Mesh m = meshgen::sphere(40, 56);
    m.uvs = {};
    m.uvs.components = 2;
    for (size_t i = 0; i < m.vertex_count(); ++i) {
      const float* x = &m.positions[3 * i];
      m.uvs.values.push_back(0.5f + 0.3f * x[0] + 0.1f * x[2]);
      m.uvs.values.push_back(0.5f + 0.3f * x[1] - 0.1f * x[2]);
    }
    size_t bytes[3];
    const int preds[3] = {4, 5, -1};  // distance, affine, auto
    for (int i = 0; i < 3; ++i) bytes[i] = attribute_bytes_with(m, !single, preds[i]);
    INFO("uv bytes: distance " << bytes[0] << ", affine " << bytes[1] << ", auto " << bytes[2]);
    // Single-rate every triangle is small: about half the bytes. A progressive stream's coarse
    // triangles are long, and the surface's bend between them is beyond the map of one plane:
    // there the predictors come out about even, and the encoder takes the cheaper per level.
    if (single) CHECK((double)bytes[1] < 0.6 * (double)bytes[0]);
    else CHECK(bytes[1] <= bytes[0]);
    CHECK(bytes[2] <= std::min(bytes[0], bytes[1]) + 8);
  }
}

TEST_CASE("the texture and fit predictors (format 2.10): an unwrapped surface's uvs cost less with them", "[attributes]") {
  // A half cylinder unrolled (uv = arc length and height: an isometry), its vertices jittered.
  // The uv ranges differ (0.42 and 1), so the grid's two uv steps do too. From v's position
  // against a known edge the texture predictor (8) carries v into uv space; the fit (9) maps
  // the star's known neighbours by least squares; the affine one (5) needs the triangle across
  // an edge, which a progressive stream's coarse levels have far away.
  strata::Mesh m;
  const int N = 64, M = 48;
  const double pi = 3.14159265358979323846, R = 8.0;
  m.uvs.components = 2;
  uint32_t seed = 7;
  auto jitter = [&]() {
    seed = seed * 1664525u + 1013904223u;
    return 0.3 * (double)(seed >> 8) / (double)(1u << 24);
  };
  for (int j = 0; j < M; ++j)
    for (int i = 0; i < N; ++i) {
      const double th = (i + jitter()) * pi / N, z = j + jitter();
      m.positions.insert(m.positions.end(), {(float)(R * std::cos(th)), (float)(R * std::sin(th)), (float)z});
      m.uvs.values.insert(m.uvs.values.end(), {(float)(R * th / 60), (float)(z / 60)});
    }
  for (int j = 0; j + 1 < M; ++j)
    for (int i = 0; i + 1 < N; ++i) {
      const uint32_t a = (uint32_t)(j * N + i), b = a + 1, c = a + N, d = c + 1;
      m.triangles.insert(m.triangles.end(), {a, b, d, a, d, c});
    }
  for (int single = 0; single < 2; ++single) {
    INFO((single ? "single-rate" : "progressive"));
    size_t bytes[4];
    const int preds[4] = {5, 8, 9, -1};  // affine, texture, fit, auto
    for (int i = 0; i < 4; ++i) bytes[i] = attribute_bytes_with(m, !single, preds[i]);
    INFO("uv bytes: affine " << bytes[0] << ", texture " << bytes[1] << ", fit " << bytes[2] << ", auto " << bytes[3]);
    // Single-rate the triangle across is close by and the affine map exact: about even with
    // the texture rule; the fit extrapolates from one side of the star there.
    if (single) {
      CHECK((double)bytes[1] < 1.15 * (double)bytes[0]);
    } else {
      CHECK((double)bytes[1] < 0.95 * (double)bytes[0]);
      CHECK((double)bytes[2] < 0.9 * (double)bytes[0]);
    }
    CHECK(bytes[3] <= std::min({bytes[0], bytes[1], bytes[2]}) + 8);
  }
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
