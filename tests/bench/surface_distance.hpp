// Geometric error for the benchmarks: symmetric sampled surface distance between two triangle
// sets (strata_bench_corpus and strata_bench_rd measure with the same code, so their numbers
// agree). Host C++17; not part of the library or the tests.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

namespace surface_distance {


struct Soup {  // positions (3 floats per vertex) and triangles (3 indices each)
  std::vector<float> pos;
  std::vector<uint32_t> tri;
  size_t triangles() const { return tri.size() / 3; }
};

struct V3 {
  double x, y, z;
};
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double norm2(V3 a) { return dot(a, a); }
inline V3 vertex(const Soup& s, uint32_t i) {
  return {(double)s.pos[3 * (size_t)i], (double)s.pos[3 * (size_t)i + 1], (double)s.pos[3 * (size_t)i + 2]};
}

inline double point_segment_d2(V3 p, V3 a, V3 b) {
  V3 ab = b - a;
  double l2 = norm2(ab);
  double t = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return norm2(p - (a + ab * t));
}

// Exact squared distance from p to triangle abc (Ericson, Real-Time Collision Detection 5.1.5);
// degenerate triangles fall back to their edges.
inline double point_triangle_d2(V3 p, V3 a, V3 b, V3 c) {
  V3 ab = b - a, ac = c - a, ap = p - a;
  double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return norm2(ap);
  V3 bp = p - b;
  double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return norm2(bp);
  V3 cp = p - c;
  double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return norm2(cp);
  double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
  double r = NAN;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    if (d1 - d3 > 0) r = norm2(p - (a + ab * (d1 / (d1 - d3))));
  } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    if (d2 - d6 > 0) r = norm2(p - (a + ac * (d2 / (d2 - d6))));
  } else if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    double den = (d4 - d3) + (d5 - d6);
    if (den > 0) r = norm2(p - (b + (c - b) * ((d4 - d3) / den)));
  } else {
    double den = va + vb + vc;
    if (den > 0) r = norm2(p - (a + ab * (vb / den) + ac * (vc / den)));
  }
  if (std::isfinite(r)) return r;
  return std::min({point_segment_d2(p, a, b), point_segment_d2(p, b, c), point_segment_d2(p, c, a)});
}

// Bounding volume hierarchy over triangles (median split on the longest centroid axis, leaves
// of up to 4 triangles) for closest-point queries.
class Bvh {
 public:
  explicit Bvh(const Soup& s) {
    const size_t T = s.triangles();
    tris_.resize(T);
    std::vector<uint32_t> order(T);
    std::vector<V3> cen(T);
    for (size_t t = 0; t < T; ++t) {
      order[t] = (uint32_t)t;
      V3 a = vertex(s, s.tri[3 * t]), b = vertex(s, s.tri[3 * t + 1]), c = vertex(s, s.tri[3 * t + 2]);
      tris_[t] = {a, b, c};
      cen[t] = (a + b + c) * (1.0 / 3.0);
    }
    if (T) build(order, cen, 0, T);
    std::vector<std::array<V3, 3>> sorted(T);
    for (size_t i = 0; i < T; ++i) sorted[i] = tris_[order[i]];
    tris_.swap(sorted);
  }

  // Squared distance from p to the closest triangle (INFINITY when there is none).
  double closest_d2(V3 p) const {
    double best = INFINITY;
    if (nodes_.empty()) return best;
    std::pair<uint32_t, double> stack[128];
    int sp = 0;
    stack[sp++] = {0, box_d2(nodes_[0], p)};
    while (sp) {
      auto [ni, bd] = stack[--sp];
      if (bd >= best) continue;
      const Node& n = nodes_[ni];
      if (n.count) {
        for (uint32_t i = n.start; i < n.start + n.count; ++i)
          best = std::min(best, point_triangle_d2(p, tris_[i][0], tris_[i][1], tris_[i][2]));
        continue;
      }
      uint32_t l = ni + 1, r = n.right;
      double dl = box_d2(nodes_[l], p), dr = box_d2(nodes_[r], p);
      if (dl > dr) std::swap(l, r), std::swap(dl, dr);
      if (dr < best) stack[sp++] = {r, dr};  // farther child below the nearer one
      if (dl < best) stack[sp++] = {l, dl};
    }
    return best;
  }

 private:
  struct Node {
    V3 lo, hi;
    uint32_t start = 0, count = 0;  // leaf: triangles [start, start + count)
    uint32_t right = 0;             // inner node: left child is the next node
  };
  static double box_d2(const Node& n, V3 p) {
    auto axis = [](double q, double lo, double hi) {
      double d = q < lo ? lo - q : (q > hi ? q - hi : 0.0);
      return d * d;
    };
    return axis(p.x, n.lo.x, n.hi.x) + axis(p.y, n.lo.y, n.hi.y) + axis(p.z, n.lo.z, n.hi.z);
  }
  uint32_t build(std::vector<uint32_t>& order, const std::vector<V3>& cen, size_t begin, size_t end) {
    uint32_t ni = (uint32_t)nodes_.size();
    nodes_.emplace_back();
    V3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    V3 clo = lo, chi = hi;
    for (size_t i = begin; i < end; ++i) {
      for (const V3& v : tris_[order[i]]) {
        lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
        hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
      }
      const V3& c = cen[order[i]];
      clo = {std::min(clo.x, c.x), std::min(clo.y, c.y), std::min(clo.z, c.z)};
      chi = {std::max(chi.x, c.x), std::max(chi.y, c.y), std::max(chi.z, c.z)};
    }
    nodes_[ni].lo = lo;
    nodes_[ni].hi = hi;
    V3 ext = chi - clo;
    int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    double extent = axis == 0 ? ext.x : axis == 1 ? ext.y : ext.z;
    if (end - begin <= 4 || !(extent > 0)) {
      nodes_[ni].start = (uint32_t)begin;
      nodes_[ni].count = (uint32_t)(end - begin);
      return ni;
    }
    size_t mid = begin + (end - begin) / 2;
    auto key = [&](uint32_t t) { return axis == 0 ? cen[t].x : axis == 1 ? cen[t].y : cen[t].z; };
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](uint32_t a, uint32_t b) { return key(a) < key(b); });
    build(order, cen, begin, mid);
    uint32_t r = build(order, cen, mid, end);
    nodes_[ni].right = r;
    return ni;
  }

  std::vector<std::array<V3, 3>> tris_;
  std::vector<Node> nodes_;
};

// Deterministic generator (splitmix64).
struct Rng {
  uint64_t s;
  double uniform() {  // [0, 1)
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-53;
  }
};

// n points uniformly distributed over the surface (area-weighted): the area CDF is stratified
// into n equal slices, one jittered sample each, then a uniform point of that triangle.
inline std::vector<V3> sample_surface(const Soup& s, size_t n, uint64_t seed) {
  const size_t T = s.triangles();
  std::vector<double> cum(T);
  double total = 0;
  for (size_t t = 0; t < T; ++t) {
    V3 a = vertex(s, s.tri[3 * t]), b = vertex(s, s.tri[3 * t + 1]), c = vertex(s, s.tri[3 * t + 2]);
    total += 0.5 * std::sqrt(norm2(cross(b - a, c - a)));
    cum[t] = total;
  }
  std::vector<V3> out;
  if (!(total > 0) || n == 0) return out;
  out.reserve(n);
  Rng rng{seed};
  for (size_t i = 0; i < n; ++i) {
    double u = ((double)i + rng.uniform()) / (double)n * total;
    size_t t = (size_t)(std::upper_bound(cum.begin(), cum.end(), u) - cum.begin());
    if (t >= T) t = T - 1;
    V3 a = vertex(s, s.tri[3 * t]), b = vertex(s, s.tri[3 * t + 1]), c = vertex(s, s.tri[3 * t + 2]);
    double r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
    out.push_back(a * (1 - r1) + b * (r1 * (1 - r2)) + c * (r1 * r2));
  }
  return out;
}

// Distances of `pts` to `bvh`: sum of squares and max, over `threads` threads.
inline void distances(const std::vector<V3>& pts, const Bvh& bvh, int threads, double* sum2, double* max_d) {
  threads = std::max(1, std::min(threads, (int)(pts.size() / 2048) + 1));
  std::vector<double> s(threads, 0.0), m(threads, 0.0);
  auto work = [&](int k) {
    for (size_t i = (size_t)k; i < pts.size(); i += (size_t)threads) {
      double d2 = bvh.closest_d2(pts[i]);
      s[k] += d2;
      m[k] = std::max(m[k], d2);
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(work, k);
  work(0);
  for (auto& t : pool) t.join();
  *sum2 = 0;
  double mx = 0;
  for (int k = 0; k < threads; ++k) *sum2 += s[k], mx = std::max(mx, m[k]);
  *max_d = std::sqrt(mx);
}

// The input side of the distance, built once per mesh.
struct Reference {
  std::unique_ptr<Bvh> bvh;
  std::vector<V3> samples;
  double diagonal = NAN;
};

struct Distortion {
  double rms = NAN, max = NAN;  // relative to the input's bounding-box diagonal
};

// Symmetric sampled distance between the input (ref) and a decoded mesh: RMS over the samples
// of both sides together (the same number on each side), max over both.
inline Distortion distortion(const Reference& ref, const Soup& dec, size_t samples, int threads) {
  Distortion r;
  if (!ref.bvh || !(ref.diagonal > 0)) return r;
  Bvh bvh(dec);
  std::vector<V3> mine = sample_surface(dec, samples, 0x5EED0002);
  if (mine.empty() || ref.samples.empty()) return r;
  double s1, m1, s2, m2;
  distances(ref.samples, bvh, threads, &s1, &m1);
  distances(mine, *ref.bvh, threads, &s2, &m2);
  r.rms = std::sqrt((s1 + s2) / (double)(ref.samples.size() + mine.size())) / ref.diagonal;
  r.max = std::max(m1, m2) / ref.diagonal;
  return r;
}

// The input side, built once per mesh: a BVH over the triangles, `samples` surface samples
// (seed 0x5EED0001; the other side uses 0x5EED0002) and the bounding-box diagonal of the
// referenced vertices, which the errors are divided by.
inline Reference make_reference(const Soup& input, size_t samples) {
  Reference ref;
  V3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (uint32_t i : input.tri) {  // referenced vertices only
    V3 v = vertex(input, i);
    lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
    hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
  }
  ref.diagonal = std::sqrt(norm2(hi - lo));
  ref.bvh = std::make_unique<Bvh>(input);
  ref.samples = sample_surface(input, samples, 0x5EED0001);
  return ref;
}

}  // namespace surface_distance
