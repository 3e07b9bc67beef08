// Intra-layer simplification (paper, Section 3.2.1): rounds that remove every other vertex of
// the contours, each removal checked against the shared refinement (common/src/refine.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "layering.hpp"

namespace strata {

struct IntraOp {
  uint32_t vL, v, vR;       // layering ids (build_layering's numbering)
  uint32_t n_prev, n_next;  // neighbours of v in the previous and the next layer
};

struct SimplifyOptions {
  int max_rounds = 16;
  double min_gain = 0.01;  // stop when a round removes less than this share of the vertices
};

struct SimplifyResult {
  std::vector<std::vector<IntraOp>> rounds;  // rounds[0] is applied to the input first
  std::vector<uint32_t> tris;                // the coarsest mesh, in layering ids
  std::vector<uint32_t> cnext;               // its contours: next vertex, kNone at an open end
  std::vector<uint8_t> removed;              // per layering id
  std::vector<uint32_t> contour_starts;      // every contour's first vertex, in traversal order
  std::vector<uint32_t> layer_id;            // per layering id: layer, unique across components
  size_t rejected = 0;                       // candidates the checks refused
  // Why: 0 contour neighbour in another layer, 1 edge (vL, vR) exists, 2/3 previous/next side
  // not a fan, 4 no side, 5 other triangles at v, 6/7 a coarse edge exists, 8 refinement differs.
  size_t reject_reasons[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
};

// tris: the input triangles in layering ids (L.new_of_old applied).
SimplifyResult simplify_intra(const Layering& L, const std::vector<uint32_t>& tris, const SimplifyOptions& opt);

}  // namespace strata
