#include "layering.hpp"

#include <algorithm>
#include <numeric>

#include "geom.h"

namespace strata {

namespace {

// Contour walks prefer the neighbour with the fewest onward moves (on bunny00 this halves the
// contours); seeds are far from each component's first vertex. Both are measured choices.
constexpr bool kWarnsdorff = true;
constexpr bool kPeripheralSeed = true;
// Rotations tried to close a contour (close_by_rotation); more find no more on the corpus.
constexpr uint32_t kRotationPaths = 64, kRotationDepth = 4;

// Unique vertex neighbours in CSR form.
struct Adjacency {
  std::vector<uint32_t> off, nb;
  uint32_t begin(uint32_t v) const { return off[v]; }
  uint32_t end(uint32_t v) const { return off[v + 1]; }
};

Adjacency build_adjacency(uint32_t n, const std::vector<uint32_t>& tris) {
  std::vector<uint32_t> deg(n + 1, 0);
  for (size_t t = 0; t < tris.size(); t += 3)
    for (int j = 0; j < 3; ++j) deg[tris[t + j]] += 2;
  std::vector<uint32_t> off(n + 1, 0);
  for (uint32_t v = 0; v < n; ++v) off[v + 1] = off[v] + deg[v];
  std::vector<uint32_t> tmp(off[n]);
  std::vector<uint32_t> cur(off.begin(), off.end() - 1);
  for (size_t t = 0; t < tris.size(); t += 3)
    for (int j = 0; j < 3; ++j) {
      uint32_t a = tris[t + j], b = tris[t + (j + 1) % 3];
      tmp[cur[a]++] = b;
      tmp[cur[b]++] = a;
    }
  Adjacency adj;
  adj.off.assign(n + 1, 0);
  adj.nb.reserve(tmp.size() / 2);
  for (uint32_t v = 0; v < n; ++v) {
    auto b = tmp.begin() + off[v], e = tmp.begin() + off[v + 1];
    std::sort(b, e);
    e = std::unique(b, e);
    adj.nb.insert(adj.nb.end(), b, e);
    adj.off[v + 1] = (uint32_t)adj.nb.size();
  }
  return adj;
}

}  // namespace

Layering build_layering(uint32_t n, const std::vector<uint32_t>& tris, const LayeringOptions& opt) {
  Adjacency adj = build_adjacency(n, tris);
  const uint32_t tcount = (uint32_t)(tris.size() / 3);
  std::vector<uint32_t> tri_off(n + 1), tri_list(tris.size());
  build_incidence(tris.data(), tcount, n, tri_off.data(), tri_list.data());
  Layering L;
  L.new_of_old.assign(n, kUnset);
  L.old_of_new.reserve(n);
  L.layer_of.assign(n, 0);
  L.contour_start.assign(n, 0);
  L.vflag.assign(n, 0);

  std::vector<uint32_t> layer(n, kUnset);   // by old index
  std::vector<uint32_t> key(n, 0);          // by old index: min new index of a previous-layer neighbour
  std::vector<uint8_t> assigned(n, 0);
  std::vector<uint32_t> cur_layer, next_layer, chain, order;

  auto less_key = [&](uint32_t a, uint32_t b) { return key[a] != key[b] ? key[a] < key[b] : a < b; };
  // Unassigned same-layer neighbours of w other than `from`: a walk that goes first to the
  // vertex with the fewest onward moves (Warnsdorff's rule) strands fewer vertices in
  // one-vertex contours.
  auto onward = [&](uint32_t w, uint32_t from) {
    uint32_t d = 0;
    for (uint32_t i = adj.begin(w); i < adj.end(w); ++i) {
      uint32_t x = adj.nb[i];
      d += x != from && layer[x] == layer[w] && !assigned[x];
    }
    return d;
  };
  auto better_next = [&](uint32_t w, uint32_t best, uint32_t from) {
    if (best == kUnset) return true;
    if (kWarnsdorff) {
      uint32_t dw = onward(w, from), db = onward(best, from);
      if (dw != db) return dw < db;
    }
    return less_key(w, best);
  };

  // Closes an open chain that covers its vertices by Posa rotations: a path v0 .. vk whose
  // end vk neighbours vj also runs v0 .. vj vk vk-1 .. vj+1, with the new end vj+1. Depth
  // first over rotations at either end (at most kRotationPaths paths, kRotationDepth deep),
  // until the two ends are neighbours. Most open contours of a closed surface's layering end
  // next to a short detour (a triangle of the layer walked the wrong way round); one
  // rotation closes them.
  std::vector<uint32_t> cpos(n, kUnset);
  auto neighbours = [&](uint32_t a, uint32_t b) {
    return std::binary_search(adj.nb.begin() + adj.begin(a), adj.nb.begin() + adj.end(a), b);
  };
  auto close_by_rotation = [&](std::vector<uint32_t>& path) {
    const uint32_t lay = layer[path[0]];
    std::vector<std::pair<std::vector<uint32_t>, uint32_t>> stack{{path, 0u}};
    for (uint32_t budget = kRotationPaths; !stack.empty() && budget > 0; --budget) {
      std::vector<uint32_t> p = std::move(stack.back().first);
      const uint32_t depth = stack.back().second;
      stack.pop_back();
      if (depth >= kRotationDepth) continue;
      const size_t m = p.size();
      for (int side = 0; side < 2; ++side) {
        if (side) std::reverse(p.begin(), p.end());
        for (size_t j = 0; j < m; ++j) cpos[p[j]] = (uint32_t)j;
        bool found = false;
        const uint32_t e = p.back();
        for (uint32_t i = adj.begin(e); i < adj.end(e) && !found; ++i) {
          const uint32_t x = adj.nb[i];
          if (layer[x] != lay || cpos[x] == kUnset || cpos[x] + 2 >= m) continue;
          std::vector<uint32_t> q = p;
          std::reverse(q.begin() + cpos[x] + 1, q.end());
          if (neighbours(q.back(), q.front())) {
            path = std::move(q);
            found = true;
          } else {
            stack.push_back({std::move(q), depth + 1});
          }
        }
        for (size_t j = 0; j < m; ++j) cpos[p[j]] = kUnset;
        if (found) return true;
      }
    }
    return false;
  };

  // Is x on a boundary (an edge of x in one triangle only)?
  auto on_boundary = [&](uint32_t x) {
    for (uint32_t i = adj.begin(x); i < adj.end(x); ++i) {
      const uint32_t y = adj.nb[i];
      uint32_t cnt = 0;
      for (uint32_t j = tri_off[x]; j < tri_off[x + 1]; ++j) {
        const uint32_t* t = &tris[3 * (size_t)tri_list[j]];
        cnt += t[0] == y || t[1] == y || t[2] == y;
      }
      if (cnt == 1) return true;
    }
    return false;
  };

  uint32_t layer_base = 0;
  std::vector<uint32_t> bfs_dist(n, kUnset), bfs_queue, dist(n, kUnset), bfs2;
  std::vector<std::vector<uint32_t>> buckets;
  for (uint32_t first = 0; first < n; ++first) {
    if (layer[first] != kUnset) continue;
    uint32_t seed = first;
    if (kPeripheralSeed) {
      // A vertex far from the component's first one: layers then run along the shape.
      bfs_queue.assign(1, first);
      bfs_dist[first] = 0;
      for (size_t qi = 0; qi < bfs_queue.size(); ++qi) {
        uint32_t x = bfs_queue[qi];
        for (uint32_t i = adj.begin(x); i < adj.end(x); ++i)
          if (bfs_dist[adj.nb[i]] == kUnset) {
            bfs_dist[adj.nb[i]] = bfs_dist[x] + 1;
            bfs_queue.push_back(adj.nb[i]);
          }
      }
      seed = bfs_queue.back();
    }
    Component comp;
    // The layers: breadth-first distances from the seed; then, with lower_bumps, a vertex off
    // the boundary whose neighbours all lie one layer down but at most one, in its own layer,
    // moves down a layer (again until none does; layer 0 stays the seed alone). In its own layer it
    // would be a dead end of the contour (it has one neighbour there), so the contour could
    // not close around it; one layer down it lies among its neighbours. Every edge still
    // joins a layer to itself or to the next.
    bfs2.assign(1, seed);
    dist[seed] = 0;
    for (size_t qi = 0; qi < bfs2.size(); ++qi) {
      const uint32_t x = bfs2[qi];
      for (uint32_t i = adj.begin(x); i < adj.end(x); ++i)
        if (dist[adj.nb[i]] == kUnset) {
          dist[adj.nb[i]] = dist[x] + 1;
          bfs2.push_back(adj.nb[i]);
        }
    }
    if (opt.lower_bumps) {
      std::vector<uint32_t> work = bfs2;
      for (size_t wi = 0; wi < work.size(); ++wi) {
        const uint32_t x = work[wi], d = dist[x];
        if (d <= 1) continue;
        uint32_t same = 0, up = 0, down = 0;
        for (uint32_t i = adj.begin(x); i < adj.end(x); ++i) {
          const uint32_t y = dist[adj.nb[i]];
          same += y == d;
          up += y == d + 1;
          down += y + 1 == d;
        }
        if (up != 0 || same > 1 || down == 0) continue;
        if (on_boundary(x)) continue;  // a contour ends there anyway
        dist[x] = d - 1;
        for (uint32_t i = adj.begin(x); i < adj.end(x); ++i) work.push_back(adj.nb[i]);
      }
    }
    buckets.clear();
    for (uint32_t x : bfs2) {
      if (dist[x] >= buckets.size()) buckets.resize(dist[x] + 1);
      buckets[dist[x]].push_back(x);
    }
    layer[seed] = 0;
    key[seed] = 0;
    cur_layer.assign(1, seed);
    uint32_t k = 0;
    while (!cur_layer.empty()) {
      // Contours of the current layer (its vertices have their keys).
      order = cur_layer;
      std::sort(order.begin(), order.end(), less_key);
      std::vector<std::vector<uint32_t>> chains;
      std::vector<bool> closed_flags;
      for (uint32_t s : order) {
        if (assigned[s]) continue;
        chain.assign(1, s);
        assigned[s] = 1;
        // Extends the chain from its last vertex through unassigned neighbours in the layer
        // (better_next picks). Unlike the paper's, these contours run on through branching
        // points; the transversal edges they leave out are coded as extra edges. True if it ends next to the chain's first vertex.
        auto extend = [&]() {
          uint32_t prev = chain.size() >= 2 ? chain[chain.size() - 2] : kUnset, cur = chain.back();
          while (true) {
            uint32_t best = kUnset;
            bool hits_start = false;
            for (uint32_t i = adj.begin(cur); i < adj.end(cur); ++i) {
              uint32_t w = adj.nb[i];
              if (layer[w] != layer[cur] || w == prev) continue;
              if (assigned[w]) {
                if (w == chain.front() && chain.size() >= 3) hits_start = true;
                continue;
              }
              if (better_next(w, best, cur)) best = w;
            }
            if (best == kUnset) return hits_start;
            assigned[best] = 1;
            chain.push_back(best);
            prev = cur;
            cur = best;
          }
        };
        bool closed = extend();
        if (!closed) {
          // On from s's other side: reverse, extend, reverse back.
          std::reverse(chain.begin(), chain.end());
          extend();
          std::reverse(chain.begin(), chain.end());
          if (opt.close_rings && chain.size() >= 3) closed = close_by_rotation(chain);
        }
        // Direction: the one along which keys mostly grow, so the strips to the previous
        // layer march forwards on both sides.
        auto votes = [&]() {
          long up = 0;
          size_t n = chain.size();
          for (size_t j = 0; j + 1 < n + (closed ? 1 : 0); ++j) {
            uint32_t a = chain[j], b = chain[(j + 1) % n];
            if (key[a] < key[b]) ++up;
            else if (key[b] < key[a]) --up;
          }
          return up;
        };
        if (closed) {
          // Start at the smallest key.
          auto mi = std::min_element(chain.begin(), chain.end(), less_key) - chain.begin();
          std::rotate(chain.begin(), chain.begin() + mi, chain.end());
          long v = votes();
          if (v < 0 || (v == 0 && less_key(chain.back(), chain[1]))) std::reverse(chain.begin() + 1, chain.end());
        } else if (chain.size() >= 2) {
          long v = votes();
          if (v < 0 || (v == 0 && less_key(chain.back(), chain.front()))) std::reverse(chain.begin(), chain.end());
        }
        chains.push_back(chain);
        closed_flags.push_back(closed);
      }
      // Contours in the order of their first vertex's key.
      std::vector<size_t> co(chains.size());
      std::iota(co.begin(), co.end(), 0);
      std::stable_sort(co.begin(), co.end(), [&](size_t a, size_t b) { return less_key(chains[a][0], chains[b][0]); });
      Layer lay;
      lay.first = (uint32_t)L.old_of_new.size();
      for (size_t ci : co) {
        const auto& c = chains[ci];
        Contour ct{(uint32_t)L.old_of_new.size(), (uint32_t)c.size(), (bool)closed_flags[ci]};
        ct.rank = L.contour_count++;
        ct.layer_id = layer_base + k;
        for (size_t j = 0; j < c.size(); ++j) {
          uint32_t nv = (uint32_t)L.old_of_new.size();
          L.new_of_old[c[j]] = nv;
          L.old_of_new.push_back(c[j]);
          L.layer_of[nv] = k;
          L.contour_start[nv] = ct.first;
          L.vflag[nv] = (uint8_t)((j == 0 ? kVfStart : 0) | (j + 1 < c.size() ? kVfNext : 0) |
                                  (ct.closed && j + 1 == c.size() ? kVfClose : 0));
        }
        lay.contours.push_back(ct);
      }
      lay.count = (uint32_t)L.old_of_new.size() - lay.first;
      comp.layers.push_back(std::move(lay));
      // Next layer: unvisited neighbours, keyed by their smallest new-index neighbour here.
      // The key is in half steps of the march along this layer: 2u+1 for the apex of a
      // triangle standing on the contour edge that leaves u, else 2x for a neighbour x.
      next_layer.clear();
      const uint32_t lay_first = comp.layers.back().first, lay_end = (uint32_t)L.old_of_new.size();
      if (k + 1 < buckets.size())
        for (uint32_t w : buckets[k + 1]) {
          layer[w] = k + 1;
          key[w] = kUnset - 1;  // a lowered vertex may have no neighbour here: keyed last
          next_layer.push_back(w);
        }
      for (uint32_t nv = lay_first; nv < lay_end; ++nv) {
        uint32_t v = L.old_of_new[nv];
        for (uint32_t i = adj.begin(v); i < adj.end(v); ++i) {
          uint32_t w = adj.nb[i];
          if (layer[w] == k + 1) key[w] = std::min(key[w], 2 * nv);
        }
      }
      for (uint32_t nv = lay_first; nv < lay_end; ++nv) {
        uint32_t succ[2] = {kUnset, kUnset};
        if (L.vflag[nv] & kVfNext) succ[0] = nv + 1;
        if (L.vflag[nv] & kVfClose) succ[1] = L.contour_start[nv];
        uint32_t a = L.old_of_new[nv];
        for (uint32_t s2 : succ) {
          if (s2 == kUnset) continue;
          uint32_t b = L.old_of_new[s2];
          for (uint32_t i = tri_off[a]; i < tri_off[a + 1]; ++i) {
            const uint32_t* t = &tris[3 * (size_t)tri_list[i]];
            if (t[0] != b && t[1] != b && t[2] != b) continue;
            uint32_t w = t[0] != a && t[0] != b ? t[0] : t[1] != a && t[1] != b ? t[1] : t[2];
            if (layer[w] == k + 1 && L.new_of_old[w] == kUnset) key[w] = std::min(key[w], 2 * nv + 1);
          }
        }
      }
      cur_layer.swap(next_layer);
      ++k;
    }
    layer_base += (uint32_t)comp.layers.size() + 1;  // a gap: two components' layers never touch
    L.components.push_back(std::move(comp));
  }
  return L;
}

}  // namespace strata

namespace strata {

Layering derive_layering(const Layering& fine, const std::vector<uint32_t>& cnext, const std::vector<uint8_t>& removed,
                         const std::vector<uint8_t>& contour_removed, const std::vector<uint32_t>& tris) {
  const uint32_t n = (uint32_t)fine.old_of_new.size();
  const uint32_t nc = fine.contour_count;
  // Contours by rank, and each vertex's contour.
  std::vector<const Contour*> by_rank(nc, nullptr);
  for (size_t ci = 0; ci < fine.components.size(); ++ci)
    for (const Layer& lay : fine.components[ci].layers)
      for (const Contour& c : lay.contours) {
        by_rank[c.rank] = &c;
      }
  std::vector<uint32_t> crank(n, kUnset);
  for (uint32_t r = 0; r < nc; ++r) {
    if (contour_removed[r]) continue;
    uint32_t u = by_rank[r]->first;
    do { crank[u] = r; u = cnext[u]; } while (u != kUnset && u != by_rank[r]->first);
  }
  // Contour adjacency in the coarse mesh, then breadth-first distances from each seed.
  std::vector<std::vector<uint32_t>> adj(nc);
  for (size_t t = 0; t < tris.size(); t += 3)
    for (int j = 0; j < 3; ++j) {
      uint32_t a2 = crank[tris[t + j]], b2 = crank[tris[t + (j + 1) % 3]];
      if (a2 != b2 && a2 != kUnset && b2 != kUnset) { adj[a2].push_back(b2); adj[b2].push_back(a2); }
    }
  for (auto& v : adj) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  std::vector<uint32_t> dist(nc, kUnset);
  Layering L;
  L.new_of_old.assign(n, kUnset);
  for (size_t ci = 0; ci < fine.components.size(); ++ci) {
    const uint32_t seed = fine.components[ci].layers[0].contours[0].rank;
    std::vector<std::vector<uint32_t>> layers;
    std::vector<uint32_t> frontier{seed};
    dist[seed] = 0;
    while (!frontier.empty()) {
      std::sort(frontier.begin(), frontier.end());
      layers.push_back(frontier);
      std::vector<uint32_t> next;
      for (uint32_t r : frontier)
        for (uint32_t x : adj[r])
          if (dist[x] == kUnset) { dist[x] = dist[r] + 1; next.push_back(x); }
      frontier.swap(next);
    }
    Component comp;
    for (const auto& ranks : layers) {
      Layer lay;
      lay.first = (uint32_t)L.old_of_new.size();
      for (uint32_t r : ranks) {
        const Contour& c = *by_rank[r];
        Contour ct{(uint32_t)L.old_of_new.size(), 0, c.closed, c.rank, c.layer_id};
        uint32_t u = c.first;
        do {
          if (!removed[u]) {
            L.new_of_old[u] = (uint32_t)L.old_of_new.size();
            L.old_of_new.push_back(u);
            ct.length++;
          }
          u = cnext[u];
        } while (u != kUnset && u != c.first);
        lay.contours.push_back(ct);
      }
      lay.count = (uint32_t)L.old_of_new.size() - lay.first;
      comp.layers.push_back(std::move(lay));
    }
    L.components.push_back(std::move(comp));
  }
  L.contour_count = fine.contour_count;
  const uint32_t nb = (uint32_t)L.old_of_new.size();
  L.layer_of.assign(nb, 0);
  L.contour_start.assign(nb, 0);
  L.vflag.assign(nb, 0);
  for (const auto& comp : L.components)
    for (size_t k = 0; k < comp.layers.size(); ++k)
      for (const Contour& ct : comp.layers[k].contours)
        for (uint32_t j = 0; j < ct.length; ++j) {
          uint32_t x = ct.first + j;
          L.layer_of[x] = (uint32_t)k;
          L.contour_start[x] = ct.first;
          L.vflag[x] = (uint8_t)((j == 0 ? kVfStart : 0) | (j + 1 < ct.length ? kVfNext : 0) |
                                 (ct.closed && j + 1 == ct.length ? kVfClose : 0));
        }
  return L;
}

}  // namespace strata
