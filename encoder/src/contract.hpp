// The topology non-preserving phase (paper, Section 4): generalized triangle contraction of
// the coarsest topology-preserving mesh, smallest area x sliver factor first, until the mesh
// has at most the target number of triangles. The inverse is common/src/contract.h.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace strata {

struct ContractOp {
  uint32_t s, b, c;  // survivor and partners; t is wound (s, b, c)
  bool hole = false;        // t is a hole: three edges, no triangle
  bool s_isolated = false;  // s had no triangle left
  std::array<uint16_t, 3> pos[3];  // true positions of s, b, c when t was contracted
  std::array<uint16_t, 3> p;       // s's position after
  uint8_t at = 0;                  // vertex placement: p is pos[at]
  std::vector<uint8_t> t3_orient;  // type III triangles other than t: 1 = wound (s, c, b)
  std::vector<uint32_t> iso;       // vertices left isolated (not s)
  std::vector<uint16_t> iso_pos;   // 3 per isolated vertex
  struct TypeII {
    uint32_t x;
    uint8_t edge;  // 0: (s, b), 1: (b, c), 2: (c, s)
    uint8_t rev;   // 1: wound (second, first, x)
  };
  std::vector<TypeII> t2;
  // Type I: each triangle that meets t in one vertex, as (its other two vertices in winding
  // order, which vertex of t: 0 s, 1 b, 2 c).
  std::vector<std::pair<std::array<uint32_t, 2>, uint8_t>> t1;
  std::vector<std::array<uint32_t, 3>> star;  // every triangle around s, b, c before (verification)
  // The batch (batch_fraction): the contractions of one batch have stars without a common
  // vertex, so their expansions commute and the stream may hold them in any order.
  uint32_t batch = 0;
};

struct ContractResult {
  std::vector<ContractOp> ops;   // in contraction order (the decoder undoes them backwards)
  size_t preserving = 0;         // ops[0, preserving) keep the topology (the first phase)
  std::vector<uint32_t> tris;    // the contracted mesh
  std::vector<uint16_t> q;       // positions after the contractions (3 per vertex id)
};

// tris over vertex ids [0, vertex_count), positions q (3 per id). Contracts until at most
// target_triangles remain (never to an empty mesh). First only contractions that keep the
// topology (every vertex link around the contraction stays one cycle or one path, the Euler
// characteristic and the components stay, nothing becomes non-manifold), in priority order
// until none is left; then any contraction, of a triangle or of a hole (three vertices joined
// pairwise by edges that are not a triangle of the mesh: a tunnel or a three-edge boundary).
// order: which triangle goes first. kContractPaper: the paper's smallest area x sliver
// factor; kContractQuadric: the smallest quadric error (Garland-Heckbert) of the merged vertex
// at the barycentre, the quadrics summed as vertices merge, divided by the triangles the
// contraction removes, so the coarse levels stay closer to the surface and meshes where few
// vertices carry many triangles still reach the target.
enum ContractOrder { kContractPaper = 0, kContractQuadric = 1 };
// vertex_placement: s goes to the one of its triangle's vertices where the merged quadric is
// smallest (kContractQuadric; the paper's order takes s's own), else to the centroid; the
// quadric order then measures the error there.
// batch_fraction > 0: the contractions come in batches of at most that share of the triangles
// left (at least one); within a batch, a candidate whose star shares a vertex with the star of
// one taken waits for the next batch. 0: one contraction per batch (the plain greedy order).
// charts (optional, kContractQuadric; a seamed mesh's attribute charts, sorted, per vertex id):
// a contraction's key grows with the triangles it leaves on vertices that share no chart
// (whose corners then cannot all take one chart's uvs) and shrinks with those it removes or
// heals: (key + the mean triangle area) times (1 + 2 per new one) / (1 + the healed ones), so
// the coarse levels keep the seams where the geometry allows.
ContractResult contract_mesh(uint32_t vertex_count, const std::vector<uint32_t>& tris, const std::vector<uint16_t>& q,
                             uint32_t target_triangles, ContractOrder order = kContractQuadric,
                             bool vertex_placement = true, double batch_fraction = 0,
                             const std::vector<std::vector<uint32_t>>* charts = nullptr);

}  // namespace strata
