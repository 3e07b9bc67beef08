#include "contract.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <tuple>

#include "contract.h"  // kMaxContractStar
#include "strata/encoder.hpp"

namespace strata {

namespace {

bool link_ok(uint32_t v, const std::vector<std::array<uint32_t, 3>>& tris);
int count_in(const std::array<uint32_t, 3>& tr, uint32_t s, uint32_t b, uint32_t c);

struct Work {
  std::vector<std::array<uint32_t, 3>> t;
  std::vector<uint8_t> alive;
  std::vector<uint32_t> version;
  std::vector<std::vector<uint32_t>> inc;  // vertex -> alive triangles
  std::vector<uint16_t> q;
  uint32_t n_alive = 0;
  ContractOrder order = kContractPaper;
  // Quadric of each vertex (kContractQuadric): the symmetric 4x4 matrix of its planes, 10
  // coefficients (a2 ab ac ad b2 bc bd c2 cd d2), area-weighted, summed as vertices merge.
  std::vector<std::array<double, 10>> Q;

  void add_plane_quadrics(uint32_t tr) {
    const uint32_t a = t[tr][0], b = t[tr][1], c = t[tr][2];
    double u[3], v[3], p0[3];
    for (int k = 0; k < 3; ++k) {
      p0[k] = q[3 * (size_t)a + k];
      u[k] = (double)q[3 * (size_t)b + k] - p0[k];
      v[k] = (double)q[3 * (size_t)c + k] - p0[k];
    }
    double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len <= 0) return;
    const double area = 0.5 * len;
    for (double& x : n) x /= len;
    const double d = -(n[0] * p0[0] + n[1] * p0[1] + n[2] * p0[2]);
    const double pl[4] = {n[0], n[1], n[2], d};
    std::array<double, 10> k{};
    int i = 0;
    for (int r = 0; r < 4; ++r)
      for (int s = r; s < 4; ++s) k[i++] = area * pl[r] * pl[s];
    for (uint32_t x : {a, b, c})
      for (int j = 0; j < 10; ++j) Q[x][j] += k[j];
  }
  static double eval(const std::array<double, 10>& k, const double p[3]) {
    const double x = p[0], y = p[1], z = p[2];
    return k[0] * x * x + 2 * k[1] * x * y + 2 * k[2] * x * z + 2 * k[3] * x + k[4] * y * y + 2 * k[5] * y * z +
           2 * k[6] * y + k[7] * z * z + 2 * k[8] * z + k[9];
  }
  bool vertex_placement = true;
  // Attribute charts per vertex (contract_mesh), and the mean triangle area of the input.
  const std::vector<std::vector<uint32_t>>* charts = nullptr;
  double chart_floor = 0;
  bool share_chart(uint32_t a, uint32_t b, uint32_t c) const {
    for (uint32_t x : (*charts)[a])
      if (std::binary_search((*charts)[b].begin(), (*charts)[b].end(), x) &&
          std::binary_search((*charts)[c].begin(), (*charts)[c].end(), x))
        return true;
    return false;
  }
  // The contraction's effect on the triangles whose vertices share no chart: *split, those
  // around tv's partners that share one before and none after the survivor (s: the smallest
  // id) takes the partner's place; *healed, those that share none before and one after, or
  // that the contraction removes.
  void chart_effect(const std::array<uint32_t, 3>& tv, uint32_t* split, uint32_t* healed) const {
    const uint32_t s = std::min({tv[0], tv[1], tv[2]});
    *split = *healed = 0;
    for (uint32_t v : tv)
      for (uint32_t x : inc[v]) {
        const int in = count_in(t[x], tv[0], tv[1], tv[2]);
        if (in >= 2) {  // removed (counted at its first vertex of tv)
          bool first = true;
          for (uint32_t u : tv) {
            if (u == v) break;
            first = first && t[x][0] != u && t[x][1] != u && t[x][2] != u;
          }
          if (first && !share_chart(t[x][0], t[x][1], t[x][2])) ++*healed;
          continue;
        }
        if (v == s) continue;
        const int j = t[x][0] == v ? 0 : t[x][1] == v ? 1 : 2;
        const uint32_t y = t[x][(j + 1) % 3], z = t[x][(j + 2) % 3];
        const bool before = share_chart(v, y, z), after = share_chart(s, y, z);
        *split += before && !after;
        *healed += !before && after;
      }
  }
  // The quadric error of merging tv's vertices at their barycentre, or with vertex placement
  // at the best of the three (*at: which; 0 at the barycentre).
  double quadric_key(const std::array<uint32_t, 3>& tv, int* at = nullptr) const {
    std::array<double, 10> k{};
    for (uint32_t v : tv)
      for (int j = 0; j < 10; ++j) k[j] += Q[v][j];
    if (at) *at = 0;
    if (!vertex_placement) {
      double p[3] = {0, 0, 0};
      for (uint32_t v : tv)
        for (int a = 0; a < 3; ++a) p[a] += q[3 * (size_t)v + a] / 3.0;
      return std::max(0.0, eval(k, p));
    }
    double best = 0;
    for (int j = 0; j < 3; ++j) {
      double x[3];
      for (int a = 0; a < 3; ++a) x[a] = q[3 * (size_t)tv[j] + a];
      const double e = std::max(0.0, eval(k, x));
      if (j == 0 || e < best) {
        best = e;
        if (at) *at = j;
      }
    }
    return best;
  }

  void unlink(uint32_t tr, uint32_t v) {
    auto& l = inc[v];
    auto it = std::find(l.begin(), l.end(), tr);
    if (it != l.end()) { *it = l.back(); l.pop_back(); }
  }
  void kill(uint32_t tr) {
    for (uint32_t v : t[tr]) unlink(tr, v);
    alive[tr] = 0;
    --n_alive;
  }
  double perimeter(uint32_t tr) const {
    double p = 0;
    for (int j = 0; j < 3; ++j) {
      const uint32_t a = t[tr][j], b = t[tr][(j + 1) % 3];
      double d2 = 0;
      for (int k = 0; k < 3; ++k) {
        double d = (double)q[3 * (size_t)a + k] - q[3 * (size_t)b + k];
        d2 += d * d;
      }
      p += std::sqrt(d2);
    }
    return p;
  }
  double area(uint32_t tr) const {
    const uint32_t a = t[tr][0], b = t[tr][1], c = t[tr][2];
    double u[3], v[3];
    for (int k = 0; k < 3; ++k) {
      u[k] = (double)q[3 * (size_t)b + k] - q[3 * (size_t)a + k];
      v[k] = (double)q[3 * (size_t)c + k] - q[3 * (size_t)a + k];
    }
    const double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2], z = u[0] * v[1] - u[1] * v[0];
    return 0.5 * std::sqrt(x * x + y * y + z * z);
  }
  // Would contracting tr into s (partners b, c) keep the topology? Checked on the star: the
  // links of every vertex around it stay one cycle or path, before and after, no vertex is left
  // without triangles, and the Euler characteristic stays (V - E + F over the star's edges).
  bool keeps_topology(uint32_t s, uint32_t b, uint32_t c, const std::vector<uint32_t>& star) const {
    auto in_t = [&](uint32_t v) { return v == s || v == b || v == c; };
    std::vector<uint32_t> around;  // every vertex of the star
    for (uint32_t x : star)
      for (uint32_t v : t[x]) around.push_back(v);
    std::sort(around.begin(), around.end());
    around.erase(std::unique(around.begin(), around.end()), around.end());
    auto after = [&](uint32_t x, std::array<uint32_t, 3>* out) {  // false: x degenerates
      int n = 0;
      for (uint32_t v : t[x]) n += in_t(v);
      if (n >= 2) return false;
      *out = t[x];
      for (auto& v : *out)
        if (v == b || v == c) v = s;
      return true;
    };
    std::vector<std::array<uint32_t, 3>> lt;
    int64_t e_before = 0, e_after = 0, f_removed = 0;
    {
      std::vector<std::pair<uint32_t, uint32_t>> eb, ea;
      for (uint32_t x : star) {
        std::array<uint32_t, 3> a{};
        const bool keep = after(x, &a);
        f_removed += !keep;
        for (int j = 0; j < 3; ++j) {
          uint32_t u = t[x][j], v = t[x][(j + 1) % 3];
          if (in_t(u) || in_t(v)) eb.push_back({std::min(u, v), std::max(u, v)});
          if (keep) {
            u = a[j];
            v = a[(j + 1) % 3];
            if (u == s || v == s) ea.push_back({std::min(u, v), std::max(u, v)});
          }
        }
      }
      std::sort(eb.begin(), eb.end());
      std::sort(ea.begin(), ea.end());
      // Every edge in at most two triangles, before and after.
      for (const auto* ev : {&eb, &ea})
        for (size_t i = 0; i < ev->size();) {
          size_t j = i;
          while (j < ev->size() && (*ev)[j] == (*ev)[i]) ++j;
          if (j - i > 2) return false;
          i = j;
        }
      e_before = std::unique(eb.begin(), eb.end()) - eb.begin();
      e_after = std::unique(ea.begin(), ea.end()) - ea.begin();
    }
    if (-2 - (e_after - e_before) - f_removed != 0) return false;  // delta V - delta E + delta F
    for (uint32_t v : around) {
      lt.clear();
      for (uint32_t x : inc[v]) lt.push_back(t[x]);
      if (!link_ok(v, lt)) return false;
      if (v == b || v == c) continue;
      lt.clear();
      for (uint32_t x : inc[v]) {
        std::array<uint32_t, 3> a;
        if (std::binary_search(star.begin(), star.end(), x)) {
          if (after(x, &a)) lt.push_back(a);
        } else {
          lt.push_back(t[x]);
        }
      }
      if (v == s)
        for (uint32_t x : inc[b]) {
          std::array<uint32_t, 3> a;
          if (std::find(inc[s].begin(), inc[s].end(), x) == inc[s].end() && after(x, &a)) lt.push_back(a);
        }
      if (v == s)
        for (uint32_t x : inc[c]) {
          std::array<uint32_t, 3> a;
          if (std::find(inc[s].begin(), inc[s].end(), x) == inc[s].end() &&
              std::find(inc[b].begin(), inc[b].end(), x) == inc[b].end() && after(x, &a))
            lt.push_back(a);
        }
      if (!link_ok(v, lt)) return false;  // also refuses a vertex left with no triangle
    }
    return true;
  }

  bool has_edge(uint32_t a, uint32_t b) const {
    for (uint32_t x : inc[a])
      if (t[x][0] == b || t[x][1] == b || t[x][2] == b) return true;
    return false;
  }
  bool has_triangle(uint32_t a, uint32_t b, uint32_t c) const {
    for (uint32_t x : inc[a])
      if (count_in(t[x], a, b, c) == 3) return true;
    return false;
  }
  double hole_key(const std::array<uint32_t, 3>& h) const {
    if (order == kContractQuadric) return quadric_key(h);
    double u[3], v[3];
    for (int k = 0; k < 3; ++k) {
      u[k] = (double)q[3 * (size_t)h[1] + k] - q[3 * (size_t)h[0] + k];
      v[k] = (double)q[3 * (size_t)h[2] + k] - q[3 * (size_t)h[0] + k];
    }
    const double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2], z = u[0] * v[1] - u[1] * v[0];
    return 0.5 * std::sqrt(x * x + y * y + z * z);
  }
  // A(t) * S(t), S(t) = max over the triangles sharing an edge with t of P(s) / P(t).
  double key(uint32_t tr) const {
    if (order == kContractQuadric) {
      // Divided by the triangles the contraction removes (1 + those with two or more of its
      // vertices), so that where few vertices carry many triangles (soups, duplicates) the
      // contractions that clear the most go first and the target is still reached.
      const std::array<uint32_t, 3>& tv = t[tr];
      uint32_t removed = 0;
      for (int i = 0; i < 3; ++i)
        for (uint32_t x : inc[tv[i]]) {
          if (count_in(t[x], tv[0], tv[1], tv[2]) < 2) continue;
          bool first = true;  // each triangle counted at the first of tv's vertices it has
          for (int j = 0; j < i; ++j)
            if (t[x][0] == tv[j] || t[x][1] == tv[j] || t[x][2] == tv[j]) first = false;
          removed += first;
        }
      const double e = quadric_key(tv) / (double)(removed ? removed : 1);
      if (!charts) return e;
      uint32_t split, healed;
      chart_effect(tv, &split, &healed);
      return (e + chart_floor) * (1.0 + 2.0 * split) / (1.0 + healed);
    }
    const double pt = perimeter(tr);
    double smax = 1.0;
    if (pt > 0)
      for (int j = 0; j < 3; ++j) {
        const uint32_t a = t[tr][j], b = t[tr][(j + 1) % 3];
        for (uint32_t s : inc[a])
          if (s != tr && (t[s][0] == b || t[s][1] == b || t[s][2] == b)) smax = std::max(smax, perimeter(s) / pt);
      }
    return area(tr) * smax;
  }
};

int count_in(const std::array<uint32_t, 3>& tr, uint32_t s, uint32_t b, uint32_t c) {
  int n = 0;
  for (uint32_t v : tr) n += v == s || v == b || v == c;
  return n;
}

// Is the link of v in `tris` (the triangles around v) one cycle or one path, each link vertex
// met by at most two link edges, the link edges distinct?
bool link_ok(uint32_t v, const std::vector<std::array<uint32_t, 3>>& tris) {
  if (tris.empty()) return false;
  std::vector<std::pair<uint32_t, uint32_t>> e;
  for (const auto& t : tris) {
    int j = 0;
    while (j < 3 && t[j] != v) ++j;
    if (j == 3) return false;
    uint32_t a = t[(j + 1) % 3], b = t[(j + 2) % 3];
    if (a == v || b == v || a == b) return false;
    e.push_back({std::min(a, b), std::max(a, b)});
  }
  std::sort(e.begin(), e.end());
  if (std::adjacent_find(e.begin(), e.end()) != e.end()) return false;
  std::vector<uint32_t> ends;
  for (auto& x : e) { ends.push_back(x.first); ends.push_back(x.second); }
  std::sort(ends.begin(), ends.end());
  size_t deg1 = 0, nv = 0;
  for (size_t i = 0; i < ends.size();) {
    size_t j = i;
    while (j < ends.size() && ends[j] == ends[i]) ++j;
    if (j - i > 2) return false;
    deg1 += j - i == 1;
    ++nv;
    i = j;
  }
  if (deg1 != 0 && deg1 != 2) return false;
  // Connected: walk from one vertex along the edges.
  std::vector<uint32_t> seen{e[0].first};
  for (size_t grow = 1; grow;) {
    grow = 0;
    for (auto& x : e) {
      bool a = std::find(seen.begin(), seen.end(), x.first) != seen.end();
      bool b = std::find(seen.begin(), seen.end(), x.second) != seen.end();
      if (a != b) { seen.push_back(a ? x.second : x.first); grow = 1; }
    }
  }
  return seen.size() == nv;
}

// Would contracting (s, b, c) leave an edge at s under more triangles than any edge of the
// star carries now (and more than two)? The survivors of the star are the triangles with one
// vertex in t, which all hold s afterwards; an edge (s, y) then carries those that hold y.
bool book_grows(const Work& w, uint32_t s, uint32_t b, uint32_t c, const std::vector<uint32_t>& star) {
  std::vector<std::pair<uint32_t, uint32_t>> before;  // the star's edges, as (min, max)
  std::vector<uint32_t> after;                        // the far vertices of survivors' edges at s
  for (uint32_t x : star) {
    const auto& t = w.t[x];
    for (int j = 0; j < 3; ++j) {
      const uint32_t u = std::min(t[j], t[(j + 1) % 3]), v = std::max(t[j], t[(j + 1) % 3]);
      before.push_back({u, v});
    }
    if (count_in(t, s, b, c) != 1) continue;
    for (uint32_t y : t)
      if (y != s && y != b && y != c) after.push_back(y);
  }
  auto max_run = [](auto& v) {
    std::sort(v.begin(), v.end());
    uint32_t best = 0;
    for (size_t i = 0, j; i < v.size(); i = j) {
      for (j = i; j < v.size() && v[j] == v[i]; ++j) {}
      best = std::max<uint32_t>(best, (uint32_t)(j - i));
    }
    return best;
  };
  const uint32_t now = max_run(before), then = max_run(after);
  return then > std::max<uint32_t>(now, 2);
}

}  // namespace

ContractResult contract_mesh(uint32_t vertex_count, const std::vector<uint32_t>& tris, const std::vector<uint16_t>& q,
                             uint32_t target_triangles, ContractOrder order, bool vertex_placement,
                             double batch_fraction, const std::vector<std::vector<uint32_t>>* charts) {
  Work w;
  w.order = order;
  w.vertex_placement = vertex_placement;
  const uint32_t T = (uint32_t)(tris.size() / 3);
  w.t.resize(T);
  w.alive.assign(T, 1);
  w.version.assign(T, 0);
  w.inc.resize(vertex_count);
  w.q = q;
  w.n_alive = T;
  for (uint32_t i = 0; i < T; ++i) {
    w.t[i] = {tris[3 * (size_t)i], tris[3 * (size_t)i + 1], tris[3 * (size_t)i + 2]};
    for (uint32_t v : w.t[i]) w.inc[v].push_back(i);
  }
  if (order == kContractQuadric) {
    w.Q.assign(vertex_count, std::array<double, 10>{});
    for (uint32_t i = 0; i < T; ++i) w.add_plane_quadrics(i);
    if (charts && charts->size() == vertex_count && T > 0) {
      w.charts = charts;
      double area = 0;
      for (uint32_t i = 0; i < T; ++i) area += w.area(i);
      w.chart_floor = area / T;
    }
  }
  using Item = std::tuple<double, uint32_t, uint32_t>;  // key, triangle, version
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  for (uint32_t i = 0; i < T; ++i) pq.push({w.key(i), i, 0});
  ContractResult res;
  const uint32_t target = std::max<uint32_t>(target_triangles, 1);
  std::vector<uint32_t> star;
  bool preserving = true, deferred = false;
  std::vector<std::array<uint32_t, 3>> holes;
  // The unguarded stage: contractions that pile triangles onto one edge are allowed again
  // (book_grows). Until then they wait, so that the mesh is not pinched into a book of
  // triangles on one edge, which no contraction can shrink without emptying it.
  bool unguarded = false;
  auto refill = [&]() {
    for (uint32_t i = 0; i < T; ++i)
      if (w.alive[i]) pq.push({w.key(i), i, ++w.version[i]});
  };
  // Batches: the vertices of the stars taken in the current batch (mark == batch + 1), the
  // candidates that met them, and how many the batch may still take.
  uint32_t batch = 0;
  std::vector<uint32_t> mark(vertex_count, 0);
  std::vector<Item> waiting;
  size_t batch_left = 0;
  auto new_batch = [&]() {
    ++batch;
    batch_left = batch_fraction > 0 ? std::max<size_t>(1, (size_t)(batch_fraction * w.n_alive)) : 1;
    for (const Item& it : waiting) pq.push(it);
    waiting.clear();
  };
  new_batch();
  while (w.n_alive > target) {
    if (batch_left == 0 || (pq.empty() && !waiting.empty())) {
      new_batch();
      continue;
    }
    if (pq.empty()) {
      if (!preserving && !unguarded && deferred) {
        unguarded = true;
        refill();
        for (size_t h = 0; h < holes.size(); ++h)  // the holes too (a popped one checks it still is one)
          pq.push({w.hole_key(holes[h]), T + (uint32_t)h, 0});
        new_batch();
        continue;
      }
      if (!preserving) break;
      // The topology-preserving phase is over: every triangle is a candidate again, and every
      // hole (ids from T on).
      preserving = false;
      res.preserving = res.ops.size();
      refill();
      for (uint32_t a = 0; a < vertex_count; ++a) {
        std::vector<uint32_t> nb;
        for (uint32_t x : w.inc[a])
          for (uint32_t v : w.t[x])
            if (v > a) nb.push_back(v);
        std::sort(nb.begin(), nb.end());
        nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
        for (size_t i = 0; i < nb.size(); ++i)
          for (size_t j = i + 1; j < nb.size(); ++j)
            if (w.has_edge(nb[i], nb[j]) && !w.has_triangle(a, nb[i], nb[j])) {
              holes.push_back({a, nb[i], nb[j]});
              pq.push({w.hole_key(holes.back()), T + (uint32_t)(holes.size() - 1), 0});
            }
      }
      new_batch();
      continue;
    }
    auto [k, tr, ver] = pq.top();
    pq.pop();
    std::array<uint32_t, 3> tv;
    const bool hole = tr >= T;
    if (hole) {
      // Still a hole: its vertices in the mesh, its edges there, no triangle on them.
      tv = holes[tr - T];
      if (w.inc[tv[0]].empty() || w.inc[tv[1]].empty() || w.inc[tv[2]].empty() || !w.has_edge(tv[0], tv[1]) ||
          !w.has_edge(tv[1], tv[2]) || !w.has_edge(tv[2], tv[0]) || w.has_triangle(tv[0], tv[1], tv[2]))
        continue;
      const double now = w.hole_key(tv);
      if (now > k * (1 + 1e-9) + 1e-12) {  // its vertices moved: back in line with its new key
        pq.push({now, tr, 0});
        continue;
      }
    } else {
      if (!w.alive[tr] || ver != w.version[tr]) continue;
      tv = w.t[tr];
      if (w.charts) {  // (its chart splits change with its 2-ring, which re-keying does not cover)
        const double now = w.key(tr);
        if (now > k * (1 + 1e-9) + 1e-12) {
          pq.push({now, tr, ver});
          continue;
        }
      }
    }
    // Survivor: the smallest id, the winding kept.
    int r = 0;
    for (int j = 1; j < 3; ++j)
      if (tv[j] < tv[r]) r = j;
    const uint32_t s = tv[r], b = tv[(r + 1) % 3], c = tv[(r + 2) % 3];
    star.clear();
    for (uint32_t v : {s, b, c})
      for (uint32_t x : w.inc[v]) star.push_back(x);
    std::sort(star.begin(), star.end());
    star.erase(std::unique(star.begin(), star.end()), star.end());
    if (star.size() > kMaxContractStar) continue;  // the decoder refuses larger stars
    {
      bool met = false;
      for (uint32_t x : star)
        for (uint32_t v : w.t[x]) met = met || mark[v] == batch;
      if (met) {  // another star of this batch: the next batch
        waiting.push_back({k, tr, ver});
        continue;
      }
    }
    uint32_t removed = 0;
    for (uint32_t x : star) removed += count_in(w.t[x], s, b, c) >= 2;
    if (removed >= w.n_alive) continue;  // it would empty the mesh
    if (preserving && !w.keeps_topology(s, b, c, star)) continue;
    if (!preserving && !unguarded && book_grows(w, s, b, c, star)) {
      deferred = true;
      continue;
    }
    ContractOp op;
    op.s = s;
    op.b = b;
    op.c = c;
    op.hole = hole;
    op.batch = batch;
    for (uint32_t x : star)
      for (uint32_t v : w.t[x]) mark[v] = batch;
    --batch_left;
    const uint32_t ids[3] = {s, b, c};
    for (int j = 0; j < 3; ++j)
      for (int a = 0; a < 3; ++a) op.pos[j][a] = w.q[3 * (size_t)ids[j] + a];
    if (vertex_placement) {
      // At the vertex of t (in (s, b, c) order) with the smallest merged quadric; the paper's
      // order has no quadrics and keeps s where it is.
      int at = 0;
      if (order == kContractQuadric) w.quadric_key({s, b, c}, &at);
      op.at = (uint8_t)at;
      op.p = op.pos[at];
    } else {
      for (int a = 0; a < 3; ++a) {
        const int64_t sum = (int64_t)op.pos[0][a] + op.pos[1][a] + op.pos[2][a];
        op.p[a] = (uint16_t)((sum + 1) / 3);  // sum >= 0: floor((sum + 1) / 3)
      }
    }
    std::vector<uint32_t> xs;
    bool t_seen = false;
    for (uint32_t x : star) {
      const auto& t = w.t[x];
      op.star.push_back(t);
      const int n = count_in(t, s, b, c);
      if (n == 3) {
        const bool fwd = (t[0] == s && t[1] == b) || (t[1] == s && t[2] == b) || (t[2] == s && t[0] == b);
        if (x == tr) t_seen = true;
        else op.t3_orient.push_back(fwd ? 0 : 1);
        w.kill(x);
      } else if (n == 2) {
        // Rotate so that the vertex outside t comes last.
        int j = 0;
        while (t[j] == s || t[j] == b || t[j] == c) ++j;
        const uint32_t u = t[(j + 1) % 3], v = t[(j + 2) % 3], xv = t[j];
        const uint32_t e[3][2] = {{s, b}, {b, c}, {c, s}};
        ContractOp::TypeII t2{xv, 0, 0};
        for (uint8_t ei = 0; ei < 3; ++ei) {
          if (e[ei][0] == u && e[ei][1] == v) { t2.edge = ei; t2.rev = 0; }
          if (e[ei][0] == v && e[ei][1] == u) { t2.edge = ei; t2.rev = 1; }
        }
        op.t2.push_back(t2);
        xs.push_back(xv);
        w.kill(x);
      } else {
        int j = 0;
        while (t[j] != s && t[j] != b && t[j] != c) ++j;
        const uint32_t tvx = t[j];
        op.t1.push_back({{t[(j + 1) % 3], t[(j + 2) % 3]}, (uint8_t)(tvx == s ? 0 : tvx == b ? 1 : 2)});
        if (tvx != s) {
          w.unlink(x, tvx);
          w.t[x][j] = s;
          w.inc[s].push_back(x);
        }
      }
    }
    if (!t_seen && !hole) throw EncodeError("internal error: contraction lost its triangle");
    std::sort(xs.begin(), xs.end());
    xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
    for (uint32_t x : xs)
      if (w.inc[x].empty()) {
        op.iso.push_back(x);
        for (int a = 0; a < 3; ++a) op.iso_pos.push_back(w.q[3 * (size_t)x + a]);
      }
    op.s_isolated = w.inc[s].empty();
    for (int a = 0; a < 3; ++a) w.q[3 * (size_t)s + a] = op.p[a];
    if (order == kContractQuadric)
      for (int j = 0; j < 10; ++j) w.Q[s][j] += w.Q[b][j] + w.Q[c][j];
    // New keys around the survivor: its triangles (s moved, its quadric grew, their neighbours
    // changed) and the triangles across their edges opposite s (the only others that share two
    // vertices with a triangle that changed, so the only others whose count of removed
    // triangles, or the paper's sliver factor, can change).
    std::vector<uint32_t> upd;
    for (uint32_t x : w.inc[s]) {
      upd.push_back(x);
      uint32_t a = kNone, b2 = kNone;
      for (uint32_t v : w.t[x])
        if (v != s) (a == kNone ? a : b2) = v;
      if (a == kNone || b2 == kNone) continue;
      for (uint32_t y : w.inc[a])
        if (y != x && (w.t[y][0] == b2 || w.t[y][1] == b2 || w.t[y][2] == b2)) upd.push_back(y);
    }
    std::sort(upd.begin(), upd.end());
    upd.erase(std::unique(upd.begin(), upd.end()), upd.end());
    for (uint32_t x : upd) pq.push({w.key(x), x, ++w.version[x]});
    res.ops.push_back(std::move(op));
  }
  if (preserving) res.preserving = res.ops.size();
  for (uint32_t i = 0; i < T; ++i)
    if (w.alive[i])
      for (uint32_t v : w.t[i]) res.tris.push_back(v);
  res.q = std::move(w.q);
  return res;
}

}  // namespace strata
