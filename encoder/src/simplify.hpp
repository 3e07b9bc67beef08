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
  int dent = 0;             // the empty side is the triangle (v, vL, vR)
};

// One contour removed from between two closed contours (paper, Section 3.2.2).
struct InterOp {
  uint32_t c_rank, a_rank;     // contour ranks (the input's traversal order)
  std::vector<uint32_t> ids;   // c's vertices in band order (layering ids)
  uint32_t first = 0;          // the first constraining chord's index along the band
  std::vector<uint32_t> run;   // band triangles between consecutive constraining chords (n - 1)
  uint32_t start_gap = 0;      // which of ids is c's first vertex
  int reversed = 0;            // c runs against A's direction
  uint32_t layer = 0, a_layer = 0;
  uint32_t a_len = 0, b_len = 0;  // n0 and n2 of the paper (n1 = ids.size())
};

struct Round {
  bool inter = false;
  bool part = false;  // a part of a split round (split_large_rounds): it starts a level
  std::vector<IntraOp> intra;  // decoder order
  std::vector<InterOp> ops;    // decoder order (ascending c_rank)
  size_t removed() const {
    size_t n = intra.size();
    for (const auto& o : ops) n += o.ids.size();
    return n;
  }
};

struct SimplifyOptions {
  int max_rounds = 24;
  double min_gain = 0.01;  // an intra-layer round removing less than this share of the vertices stalls
  bool inter = true;       // inter-layer rounds (whole contours) when the intra-layer ones stall
  // Error-driven intra-layer rounds: a round removes only the candidates whose error (the
  // distance of the fine vertices they stand for to the coarse triangles, and back) is at most
  // a threshold: the error_quantile of the round's candidates, never below the last round's.
  // The others wait for a later round. Off: every candidate the topology allows (the paper's).
  bool error_driven = false;
  // The layering rounds stop once at most this many vertices are left (0: when they stall):
  // the contraction phase, closer to the surface, takes the coarse levels from there.
  uint32_t stop_vertices = 0;
  double error_quantile = 0.5;
  // With error_driven: no removal above this error (relative to the bounding-box diagonal;
  // 0: none), even when the rounds stall; the contraction phase takes the rest.
  double error_cap = 0;
  // With error_cap: a removal's error also counts the largest error already made around it
  // (a bound for the error against the input rather than against the level before).
  bool error_accumulate = false;
  uint32_t uncap_vertices = 0;  // stalled under the cap with at most this many vertices: lift it
};

struct SimplifyResult {
  std::vector<Round> rounds;                 // rounds[0] is applied to the input first
  std::vector<uint32_t> tris;                // the coarsest mesh, in layering ids
  std::vector<uint32_t> cnext;               // its contours: next vertex, kNone at an open end
  std::vector<uint8_t> removed;              // per layering id
  std::vector<uint32_t> contour_starts;      // every contour's first vertex, by rank
  std::vector<uint8_t> contour_removed;      // by rank
  std::vector<uint32_t> layer_id;            // per layering id: layer, unique across components
  size_t rejected = 0;                       // candidates the checks refused
  // Why: 0 contour neighbour in another layer, 1 edge (vL, vR) exists, 2 the star is not two
  // fans the refinement can tell apart, 4 no side, 6/7 a coarse edge exists, 8 the refinement
  // (intra- or inter-layer) gave back something else. 3 and 5 are unused.
  size_t reject_reasons[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
};

// tris: the input triangles in layering ids (L.new_of_old applied).
// q: quantized positions in layering ids (the coarse strips take the shorter diagonals).
SimplifyResult simplify_intra(const Layering& L, const std::vector<uint32_t>& tris, const SimplifyOptions& opt,
                              const std::vector<uint16_t>& q);

}  // namespace strata
