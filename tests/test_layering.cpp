// The encoder's topological layering (encoder/src/layering.cpp): layers and contours are
// well formed with and without LayeringOptions::lower_bumps, and lowering the bumps closes
// contours that the breadth-first layers leave open.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "layering.hpp"
#include "meshgen.hpp"

namespace {

struct Checked {
  size_t closed_vertices = 0;  // vertices on closed contours of 3 or more
  size_t contours = 0;
};

// Every vertex once; per component layer 0 is one vertex; each layer is the concatenation of
// its contours; consecutive contour vertices (and a closed contour's last and first) are
// joined by an edge; every edge joins a layer to itself or to the next.
Checked check_layering(const strata::Mesh& in, const strata::LayeringOptions& opt) {
  // build_layering's input: no degenerate triangle, every vertex referenced (as the encoder
  // hands it over).
  strata::Mesh m;
  std::vector<uint32_t> id(in.vertex_count(), UINT32_MAX);
  for (size_t t = 0; t < in.triangles.size(); t += 3) {
    const uint32_t* v = &in.triangles[t];
    if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) continue;
    for (int j = 0; j < 3; ++j) {
      if (id[v[j]] == UINT32_MAX)
        id[v[j]] = meshgen::add_vertex(m, in.positions[3 * v[j]], in.positions[3 * v[j] + 1], in.positions[3 * v[j] + 2]);
      m.triangles.push_back(id[v[j]]);
    }
  }
  const uint32_t n = (uint32_t)m.vertex_count();
  const strata::Layering L = strata::build_layering(n, m.triangles, opt);
  REQUIRE(L.old_of_new.size() == n);
  std::vector<uint32_t> seen(n, 0);
  for (uint32_t nv = 0; nv < n; ++nv) {
    REQUIRE(L.old_of_new[nv] < n);
    CHECK(L.new_of_old[L.old_of_new[nv]] == nv);
    ++seen[L.old_of_new[nv]];
  }
  CHECK(std::count(seen.begin(), seen.end(), 1u) == (long)n);
  std::set<std::pair<uint32_t, uint32_t>> edges;
  for (size_t t = 0; t < m.triangles.size(); t += 3)
    for (int j = 0; j < 3; ++j) {
      const uint32_t a = L.new_of_old[m.triangles[t + j]], b = L.new_of_old[m.triangles[t + (j + 1) % 3]];
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  auto edge = [&](uint32_t a, uint32_t b) { return edges.count({std::min(a, b), std::max(a, b)}) != 0; };
  // Component of each vertex, for the layer test below.
  std::vector<uint32_t> comp(n, 0);
  Checked out;
  for (size_t ci = 0; ci < L.components.size(); ++ci) {
    const auto& layers = L.components[ci].layers;
    REQUIRE(!layers.empty());
    CHECK(layers[0].count == 1);
    for (size_t k = 0; k < layers.size(); ++k) {
      const strata::Layer& lay = layers[k];
      uint32_t next = lay.first;
      for (const strata::Contour& c : lay.contours) {
        CHECK(c.first == next);
        next += c.length;
        for (uint32_t j = 0; j + 1 < c.length; ++j) CHECK(edge(c.first + j, c.first + j + 1));
        if (c.closed) {
          CHECK(c.length >= 3);
          CHECK(edge(c.first + c.length - 1, c.first));
          if (c.length >= 3) out.closed_vertices += c.length;
        }
        ++out.contours;
      }
      CHECK(next == lay.first + lay.count);
      for (uint32_t x = lay.first; x < lay.first + lay.count; ++x) {
        CHECK(L.layer_of[x] == k);
        comp[x] = (uint32_t)ci;
      }
    }
  }
  for (const auto& e : edges) {
    INFO("edge " << e.first << " " << e.second);
    CHECK(comp[e.first] == comp[e.second]);
    const uint32_t la = L.layer_of[e.first], lb = L.layer_of[e.second];
    CHECK((la > lb ? la - lb : lb - la) <= 1);
  }
  return out;
}

// A sphere whose every seventh triangle is split at its centre: the centres have three
// neighbours, and breadth-first layers strand many of them as one-vertex dead ends.
strata::Mesh bumpy_sphere() {
  strata::Mesh m = meshgen::sphere(24, 32);
  const size_t t0 = m.triangle_count();
  std::vector<uint32_t> tris;
  for (size_t t = 0; t < t0; ++t) {
    const uint32_t a = m.triangles[3 * t], b = m.triangles[3 * t + 1], c = m.triangles[3 * t + 2];
    if (t % 7 != 3) {
      tris.insert(tris.end(), {a, b, c});
      continue;
    }
    double p[3];
    for (int k = 0; k < 3; ++k)
      p[k] = (m.positions[3 * a + k] + m.positions[3 * b + k] + m.positions[3 * c + k]) / 3 * 1.01;
    const uint32_t x = meshgen::add_vertex(m, p[0], p[1], p[2]);
    tris.insert(tris.end(), {a, b, x, b, c, x, c, a, x});
  }
  m.triangles = tris;
  return m;
}

}  // namespace

TEST_CASE("layering: layers and contours are well formed, with and without lowered bumps", "[layering]") {
  std::vector<std::pair<const char*, strata::Mesh>> meshes;
  meshes.push_back({"sphere", meshgen::sphere(12, 16)});
  meshes.push_back({"bumpy sphere", bumpy_sphere()});
  meshes.push_back({"grid with holes", meshgen::grid_with_holes(16, {{3, 3}, {10, 8}})});
  meshes.push_back({"genus 3", meshgen::genus3()});
  meshes.push_back({"moebius", meshgen::moebius(40, 4)});
  meshes.push_back({"fins", meshgen::fins()});
  meshes.push_back({"soup", meshgen::soup(60, 200, 3)});
  strata::Mesh several;
  meshgen::append(several, meshgen::sphere(8, 10), 0, 0, 0);
  meshgen::append(several, bumpy_sphere(), 4, 0, 0);
  meshes.push_back({"two components", several});
  for (const auto& nm : meshes)
    for (bool lower : {false, true})
      for (bool close : {false, true}) {
        INFO(nm.first << (lower ? ", lower_bumps" : "") << (close ? ", close_rings" : ""));
        strata::LayeringOptions opt;
        opt.lower_bumps = lower;
        opt.close_rings = close;
        check_layering(nm.second, opt);
      }
}

TEST_CASE("layering: lowering the bumps and rotating the paths close contours", "[layering]") {
  const strata::Mesh m = bumpy_sphere();
  strata::LayeringOptions bfs, rot, both;
  bfs.close_rings = false;
  both.lower_bumps = true;
  const Checked a = check_layering(m, bfs), b = check_layering(m, rot), c = check_layering(m, both);
  INFO("closed-contour vertices: " << a.closed_vertices << ", " << b.closed_vertices << ", " << c.closed_vertices
                                   << " of " << m.vertex_count());
  CHECK(b.closed_vertices >= a.closed_vertices);
  CHECK(c.closed_vertices > b.closed_vertices);
  CHECK(c.closed_vertices > m.vertex_count() / 2);
  CHECK(c.contours < a.contours);
}
