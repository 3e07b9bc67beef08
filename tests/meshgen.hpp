// Test meshes generated in code (the tests depend on nothing outside the repository).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <tuple>
#include <vector>

#include "strata/mesh.hpp"

namespace meshgen {

inline uint32_t add_vertex(strata::Mesh& m, double x, double y, double z) {
  m.positions.push_back((float)x);
  m.positions.push_back((float)y);
  m.positions.push_back((float)z);
  return (uint32_t)(m.positions.size() / 3 - 1);
}
inline void add_tri(strata::Mesh& m, uint32_t a, uint32_t b, uint32_t c) {
  m.triangles.push_back(a);
  m.triangles.push_back(b);
  m.triangles.push_back(c);
}

// Appends `src` to `dst`, shifted by (dx, dy, dz).
inline void append(strata::Mesh& dst, const strata::Mesh& src, double dx = 0, double dy = 0, double dz = 0) {
  uint32_t base = (uint32_t)dst.vertex_count();
  for (size_t i = 0; i < src.vertex_count(); ++i)
    add_vertex(dst, src.positions[3 * i] + dx, src.positions[3 * i + 1] + dy, src.positions[3 * i + 2] + dz);
  for (uint32_t t : src.triangles) dst.triangles.push_back(t + base);
}

// UV sphere: closed, consistently oriented, poles of high valence.
inline strata::Mesh sphere(int rings = 12, int segs = 16, double r = 1.0) {
  strata::Mesh m;
  const double pi = 3.14159265358979323846;
  uint32_t top = add_vertex(m, 0, 0, r);
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segs; ++j) {
      double th = pi * i / rings, ph = 2 * pi * j / segs;
      add_vertex(m, r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph), r * std::cos(th));
    }
  uint32_t bot = add_vertex(m, 0, 0, -r);
  auto at = [&](int i, int j) { return (uint32_t)(1 + (i - 1) * segs + (j % segs)); };
  for (int j = 0; j < segs; ++j) add_tri(m, top, at(1, j), at(1, j + 1));
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segs; ++j) {
      add_tri(m, at(i, j), at(i + 1, j), at(i + 1, j + 1));
      add_tri(m, at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  for (int j = 0; j < segs; ++j) add_tri(m, at(rings - 1, j), bot, at(rings - 1, j + 1));
  return m;
}

// Gives m smooth per-vertex attributes from its positions: colors (RGB, or RGBA), normals
// (the direction from the centroid) and texture coordinates (spherical angles).
inline strata::Mesh& with_attributes(strata::Mesh& m, bool colors = true, bool normals = true, bool uvs = true,
                                     bool alpha = false) {
  const size_t V = m.vertex_count();
  double c[3] = {0, 0, 0};
  for (size_t i = 0; i < V; ++i)
    for (int k = 0; k < 3; ++k) c[k] += m.positions[3 * i + k] / (double)V;
  m.colors = {}, m.normals = {}, m.uvs = {};
  if (colors) m.colors.components = alpha ? 4 : 3;
  if (normals) m.normals.components = 3;
  if (uvs) m.uvs.components = 2;
  for (size_t i = 0; i < V; ++i) {
    const double x = m.positions[3 * i] - c[0], y = m.positions[3 * i + 1] - c[1], z = m.positions[3 * i + 2] - c[2];
    const double r = std::sqrt(x * x + y * y + z * z) + 1e-12;
    if (colors) {
      m.colors.values.push_back((float)(0.5 + 0.5 * x / r));
      m.colors.values.push_back((float)(0.5 + 0.5 * y / r));
      m.colors.values.push_back((float)(0.5 + 0.25 * z / r + 0.25 * std::sin(3 * x)));
      if (alpha) m.colors.values.push_back((float)(0.75 + 0.25 * std::cos(2 * y)));
    }
    if (normals) {
      m.normals.values.push_back((float)(x / r));
      m.normals.values.push_back((float)(y / r));
      m.normals.values.push_back((float)(z / r));
    }
    if (uvs) {
      m.uvs.values.push_back((float)(std::atan2(y, x) * 0.5 / 3.14159265358979 + 0.5));
      m.uvs.values.push_back((float)(std::acos(std::max(-1.0, std::min(1.0, z / r))) / 3.14159265358979));
    }
  }
  return m;
}

// Open n x n grid with square holes punched at the given cells.
inline strata::Mesh grid_with_holes(int n, const std::vector<std::pair<int, int>>& holes) {
  strata::Mesh m;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) add_vertex(m, i, j, 0.1 * std::sin(i * 0.7) * std::cos(j * 0.5));
  auto id = [&](int i, int j) { return (uint32_t)(i * (n + 1) + j); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      bool hole = false;
      for (auto& h : holes) hole |= (h.first == i && h.second == j);
      if (hole) continue;
      add_tri(m, id(i, j), id(i + 1, j), id(i + 1, j + 1));
      add_tri(m, id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  // Unreferenced vertices inside holes are possible only for 2x2 holes; none here.
  return m;
}

// Boundary surface of a union of unit voxels: closed, oriented outward; genus = number of
// tunnels. Vertices on the integer grid are shared.
inline strata::Mesh voxel_surface(int nx, int ny, int nz, const std::vector<std::array<int, 3>>& empty) {
  auto solid = [&](int x, int y, int z) {
    if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) return false;
    for (auto& e : empty)
      if (e[0] == x && e[1] == y && e[2] == z) return false;
    return true;
  };
  strata::Mesh m;
  std::map<std::tuple<int, int, int>, uint32_t> ids;
  auto vid = [&](int x, int y, int z) {
    auto k = std::make_tuple(x, y, z);
    auto it = ids.find(k);
    if (it != ids.end()) return it->second;
    uint32_t v = add_vertex(m, x, y, z);
    ids[k] = v;
    return v;
  };
  auto quad = [&](std::array<int, 3> a, std::array<int, 3> b, std::array<int, 3> c, std::array<int, 3> d) {
    uint32_t A = vid(a[0], a[1], a[2]), B = vid(b[0], b[1], b[2]), C = vid(c[0], c[1], c[2]), D = vid(d[0], d[1], d[2]);
    add_tri(m, A, B, C);
    add_tri(m, A, C, D);
  };
  for (int x = 0; x < nx; ++x)
    for (int y = 0; y < ny; ++y)
      for (int z = 0; z < nz; ++z) {
        if (!solid(x, y, z)) continue;
        if (!solid(x + 1, y, z)) quad({x + 1, y, z}, {x + 1, y + 1, z}, {x + 1, y + 1, z + 1}, {x + 1, y, z + 1});
        if (!solid(x - 1, y, z)) quad({x, y, z}, {x, y, z + 1}, {x, y + 1, z + 1}, {x, y + 1, z});
        if (!solid(x, y + 1, z)) quad({x, y + 1, z}, {x, y + 1, z + 1}, {x + 1, y + 1, z + 1}, {x + 1, y + 1, z});
        if (!solid(x, y - 1, z)) quad({x, y, z}, {x + 1, y, z}, {x + 1, y, z + 1}, {x, y, z + 1});
        if (!solid(x, y, z + 1)) quad({x, y, z + 1}, {x + 1, y, z + 1}, {x + 1, y + 1, z + 1}, {x, y + 1, z + 1});
        if (!solid(x, y, z - 1)) quad({x, y, z}, {x, y + 1, z}, {x + 1, y + 1, z}, {x + 1, y, z});
      }
  return m;
}

// A plate of 7 x 3 x 1 voxels with three tunnels: a closed surface of genus 3.
inline strata::Mesh genus3() { return voxel_surface(7, 3, 1, {{1, 1, 0}, {3, 1, 0}, {5, 1, 0}}); }

// Moebius strip: non-orientable, one boundary loop.
inline strata::Mesh moebius(int n = 40, int w = 3) {
  strata::Mesh m;
  const double pi = 3.14159265358979323846;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= w; ++j) {
      double u = 2 * pi * i / n, s = -0.5 + (double)j / w;
      add_vertex(m, (1 + s * std::cos(u / 2)) * std::cos(u), (1 + s * std::cos(u / 2)) * std::sin(u), s * std::sin(u / 2));
    }
  auto id = [&](int i, int j) { return (uint32_t)(i * (w + 1) + j); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < w; ++j) {
      int i2 = (i + 1) % n;
      int j2 = i + 1 == n ? w - j : j, j3 = i + 1 == n ? w - j - 1 : j + 1;  // the half twist
      add_tri(m, id(i, j), id(i2, j2), id(i2, j3));
      add_tri(m, id(i, j), id(i2, j3), id(i, j + 1));
    }
  return m;
}

// Sphere with triangle fins on some edges: edges shared by 3 and by 4 triangles.
inline strata::Mesh fins() {
  strata::Mesh m = sphere(8, 10);
  size_t t0 = m.triangle_count();
  for (size_t t = 0; t < t0; t += 7) {
    uint32_t a = m.triangles[3 * t], b = m.triangles[3 * t + 1];
    float* pa = &m.positions[3 * a];
    uint32_t f = add_vertex(m, pa[0] * 1.5, pa[1] * 1.5, pa[2] * 1.5);
    add_tri(m, a, b, f);
    if (t % 2 == 0) {  // a second fin on the same edge: 4 triangles there
      uint32_t g = add_vertex(m, pa[0] * 1.8, pa[1] * 1.2, pa[2] * 1.6);
      add_tri(m, b, a, g);
    }
  }
  return m;
}

// Two spheres that share a single vertex (a non-manifold vertex), like the necklace.
inline strata::Mesh spheres_joined(int count = 3) {
  strata::Mesh m;
  uint32_t prev_bottom = UINT32_MAX;
  for (int k = 0; k < count; ++k) {
    strata::Mesh s = sphere(6, 8, 1.0);
    uint32_t base = (uint32_t)m.vertex_count();
    size_t nv = s.vertex_count();
    std::vector<uint32_t> map(nv);
    for (size_t i = 0; i < nv; ++i) {
      if (i == 0 && prev_bottom != UINT32_MAX) { map[i] = prev_bottom; continue; }  // top pole = previous bottom
      map[i] = (uint32_t)m.vertex_count();
      add_vertex(m, s.positions[3 * i], s.positions[3 * i + 1], s.positions[3 * i + 2] - 2.0 * k);
    }
    (void)base;
    for (uint32_t t : s.triangles) m.triangles.push_back(map[t]);
    prev_bottom = map[nv - 1];
  }
  return m;
}

inline strata::Mesh one_triangle() {
  strata::Mesh m;
  add_vertex(m, 0, 0, 0); add_vertex(m, 1, 0, 0); add_vertex(m, 0, 1, 0);
  add_tri(m, 0, 1, 2);
  return m;
}

// Isolated triangles, some duplicated, some duplicated with the opposite winding.
inline strata::Mesh isolated_and_duplicated(int n = 20) {
  strata::Mesh m;
  for (int i = 0; i < n; ++i) {
    uint32_t a = add_vertex(m, i, 0, 0), b = add_vertex(m, i + 0.5, 1, 0), c = add_vertex(m, i, 0.3, 1);
    add_tri(m, a, b, c);
    if (i % 3 == 0) add_tri(m, a, b, c);
    if (i % 4 == 0) add_tri(m, c, b, a);
  }
  return m;
}

// Random triangle soup over few vertices: non-manifold everywhere, mixed windings.
inline strata::Mesh soup(int vertices, int triangles, uint32_t seed) {
  std::mt19937 rng(seed);
  strata::Mesh m;
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < vertices; ++i) add_vertex(m, u(rng), u(rng), u(rng));
  std::uniform_int_distribution<int> vi(0, vertices - 1);
  for (int t = 0; t < triangles; ++t) {
    int a = vi(rng), b = vi(rng), c = vi(rng);
    if (a == b || b == c || a == c) { --t; continue; }
    add_tri(m, a, b, c);
  }
  return m;
}

// Per-corner attributes with real seams, as an OBJ with separate vt/vn indices gives them:
// spherical texture coordinates around the z axis (the corners of a triangle that straddles the
// wrap take u + 1: a UV seam along a meridian), and normals that are smooth above the
// equator and flat below it (every corner of a lower triangle has its face's normal: hard
// edges). Values are stored once per corner (corners[c] == c). Colors stay per vertex (a
// smooth function of the position).
inline strata::Mesh& with_seams(strata::Mesh& m) {
  const double pi = 3.14159265358979323846;
  const size_t C = m.triangles.size();
  m.colors = {}, m.normals = {}, m.uvs = {};
  m.colors.components = 3;
  for (size_t i = 0; i < m.vertex_count(); ++i)
    for (int k = 0; k < 3; ++k) m.colors.values.push_back((float)(0.5 + 0.45 * std::sin(2.0 * m.positions[3 * i + k] + k)));
  m.uvs.components = 2;
  m.normals.components = 3;
  m.uvs.corners.resize(C);
  m.normals.corners.resize(C);
  for (size_t t = 0; 3 * t < C; ++t) {
    const uint32_t* p = &m.triangles[3 * t];
    double u[3], w[3], mz = 0;
    for (int j = 0; j < 3; ++j) {
      const float* x = &m.positions[3 * (size_t)p[j]];
      u[j] = std::atan2((double)x[1], (double)x[0]) / (2 * pi) + 0.5;
      w[j] = std::acos(std::max(-1.0, std::min(1.0, (double)x[2]))) / pi;
      mz += x[2] / 3.0;
    }
    const double hi = std::max({u[0], u[1], u[2]});
    for (int j = 0; j < 3; ++j)
      if (hi - u[j] > 0.5) u[j] += 1.0;  // straddles the wrap
    const float* a = &m.positions[3 * (size_t)p[0]];
    const float* b = &m.positions[3 * (size_t)p[1]];
    const float* c = &m.positions[3 * (size_t)p[2]];
    double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, f[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3] = {e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]};
    const double nl = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int j = 0; j < 3; ++j) {
      const size_t cix = 3 * t + j;
      m.uvs.values.push_back((float)u[j]);
      m.uvs.values.push_back((float)w[j]);
      m.uvs.corners[cix] = (uint32_t)cix;
      const float* x = &m.positions[3 * (size_t)p[j]];
      for (int k = 0; k < 3; ++k) m.normals.values.push_back(mz < 0 && nl > 0 ? (float)(n[k] / nl) : x[k]);
      m.normals.corners[cix] = (uint32_t)cix;
    }
  }
  return m;
}

}  // namespace meshgen
