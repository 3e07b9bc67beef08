// Topological layering of an arbitrary triangle set (paper, Section 2): per connected
// component a breadth-first vertex layering from a seed, contours (chains of transversal
// edges, open, closed or single vertices, ending at branching points) inside each layer, and
// the vertex numbering the stream uses (component, layer, contour, position along it).
#pragma once

#include <cstdint>
#include <vector>

namespace strata {

struct Contour {
  uint32_t first;   // new index of its first vertex
  uint32_t length;
  bool closed;
  uint32_t rank = 0;      // its place in the input's traversal order (stable across levels)
  uint32_t layer_id = 0;  // its layer in the input's layering (stable across levels)
};

struct Layer {
  uint32_t first, count;            // new indices [first, first + count)
  std::vector<Contour> contours;
};

struct Component {
  std::vector<Layer> layers;        // layers[0] is the seed
};

struct Layering {
  std::vector<Component> components;
  std::vector<uint32_t> new_of_old;  // vertex renumbering: old index -> new index
  std::vector<uint32_t> old_of_new;
  std::vector<uint32_t> layer_of;    // per new index: layer number within its component
  std::vector<uint32_t> contour_start;  // per new index: first vertex of its contour
  std::vector<uint8_t> vflag;        // per new index: kVfStart / kVfNext / kVfClose
  uint32_t contour_count = 0;        // contours of the input's layering (ranks are below it)
};

// How the layers and contours are built (build_layering). Both keep every edge within a
// layer or between adjacent ones; neither changes what a decoder reads.
struct LayeringOptions {
  // Vertices that would be one-vertex dead ends of their layer (every neighbour one layer
  // down but one) go down a layer, unless they lie on a boundary. The layers are then no longer the breadth-first
  // distances, but more contours close: on bunny00, 54 of the 350 contours of 10 or more
  // vertices are closed without it (at 044a8bc), 165 of 196 with it (with close_rings). Worth it for
  // the progressive levels (inter-layer rounds remove closed contours only), not for
  // single-rate streams, whose connectivity costs about 1% more.
  bool lower_bumps = false;
  // An open contour that could be closed by rotating its path (close_by_rotation) is.
  bool close_rings = true;
};

// tris: 3 indices per triangle over vertex_count vertices, no repeated index in a triangle,
// every vertex referenced.
Layering build_layering(uint32_t vertex_count, const std::vector<uint32_t>& tris, const LayeringOptions& opt = {});

}  // namespace strata

namespace strata {

// The layering of a coarser mesh that keeps the fine layering's contours (those not removed,
// given by `cnext`, next vertex along the contour, kNone at an open end), each with its rank
// and layer id. Its layers are the breadth-first distances between contours in the coarse
// mesh `tris` (fine layering ids), so every triangle still spans two adjacent layers when
// contours have been removed. new_of_old maps fine layering ids to the coarse numbering.
Layering derive_layering(const Layering& fine, const std::vector<uint32_t>& cnext, const std::vector<uint8_t>& removed,
                         const std::vector<uint8_t>& contour_removed, const std::vector<uint32_t>& tris);

}  // namespace strata
