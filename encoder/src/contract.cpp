#include "contract.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <tuple>

#include "strata/encoder.hpp"

namespace strata {

namespace {

constexpr uint32_t kDead = 0xFFFFFFFFu;

struct Work {
  std::vector<std::array<uint32_t, 3>> t;
  std::vector<uint8_t> alive;
  std::vector<uint32_t> version;
  std::vector<std::vector<uint32_t>> inc;  // vertex -> alive triangles
  std::vector<uint16_t> q;
  uint32_t n_alive = 0;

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
  // A(t) * S(t), S(t) = max over the triangles sharing an edge with t of P(s) / P(t).
  double key(uint32_t tr) const {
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

}  // namespace

ContractResult contract_mesh(uint32_t vertex_count, const std::vector<uint32_t>& tris, const std::vector<uint16_t>& q,
                             uint32_t target_triangles) {
  Work w;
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
  using Item = std::tuple<double, uint32_t, uint32_t>;  // key, triangle, version
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  for (uint32_t i = 0; i < T; ++i) pq.push({w.key(i), i, 0});
  ContractResult res;
  const uint32_t target = std::max<uint32_t>(target_triangles, 1);
  std::vector<uint32_t> star;
  while (w.n_alive > target && !pq.empty()) {
    auto [k, tr, ver] = pq.top();
    pq.pop();
    if (!w.alive[tr] || ver != w.version[tr]) continue;
    // Survivor: the smallest id, the winding kept.
    std::array<uint32_t, 3> tv = w.t[tr];
    int r = 0;
    for (int j = 1; j < 3; ++j)
      if (tv[j] < tv[r]) r = j;
    const uint32_t s = tv[r], b = tv[(r + 1) % 3], c = tv[(r + 2) % 3];
    star.clear();
    for (uint32_t v : {s, b, c})
      for (uint32_t x : w.inc[v]) star.push_back(x);
    std::sort(star.begin(), star.end());
    star.erase(std::unique(star.begin(), star.end()), star.end());
    uint32_t removed = 0;
    for (uint32_t x : star) removed += count_in(w.t[x], s, b, c) >= 2;
    if (removed >= w.n_alive) continue;  // it would empty the mesh
    ContractOp op;
    op.s = s;
    op.b = b;
    op.c = c;
    const uint32_t ids[3] = {s, b, c};
    for (int j = 0; j < 3; ++j)
      for (int a = 0; a < 3; ++a) op.pos[j][a] = w.q[3 * (size_t)ids[j] + a];
    for (int a = 0; a < 3; ++a) {
      const int64_t sum = (int64_t)op.pos[0][a] + op.pos[1][a] + op.pos[2][a];
      op.p[a] = (uint16_t)((sum + 1) / 3);  // sum >= 0: floor((sum + 1) / 3)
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
    if (!t_seen) throw EncodeError("internal error: contraction lost its triangle");
    std::sort(xs.begin(), xs.end());
    xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
    for (uint32_t x : xs)
      if (w.inc[x].empty()) {
        op.iso.push_back(x);
        for (int a = 0; a < 3; ++a) op.iso_pos.push_back(w.q[3 * (size_t)x + a]);
      }
    op.s_isolated = w.inc[s].empty();
    for (int a = 0; a < 3; ++a) w.q[3 * (size_t)s + a] = op.p[a];
    // New keys around the survivor (its triangles and their edge neighbours).
    std::vector<uint32_t> upd;
    for (uint32_t x : w.inc[s]) {
      upd.push_back(x);
      for (uint32_t v : w.t[x])
        for (uint32_t y : w.inc[v]) upd.push_back(y);
    }
    std::sort(upd.begin(), upd.end());
    upd.erase(std::unique(upd.begin(), upd.end()), upd.end());
    for (uint32_t x : upd) pq.push({w.key(x), x, ++w.version[x]});
    res.ops.push_back(std::move(op));
  }
  for (uint32_t i = 0; i < T; ++i)
    if (w.alive[i])
      for (uint32_t v : w.t[i]) res.tris.push_back(v);
  res.q = std::move(w.q);
  return res;
}

}  // namespace strata
