// Strata encoder: mesh -> .strata byte stream. Host C++17 with the STL.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "strata/mesh.hpp"

namespace strata {

struct EncodeOptions {
  int position_bits = 12;   // quantization bits per coordinate, 8..16
  // The paper's separate bit budgets (its Section 5: 12 bits for the coarse phase, 10 for the
  // topology-preserving one): the base and the contraction levels get coarse_bits, the
  // vertices the layering levels add position_bits. 0: position_bits for all.
  int coarse_bits = 0;
  bool verify = true;       // decode the stream with the real decoder and compare
  bool progressive = true;  // levels of detail (false: one level, the single-resolution codec)
  int max_rounds = 16;      // intra-layer simplification rounds at most (one level each)
  // Topology non-preserving phase (triangle contraction) after the layering rounds: off keeps
  // every level's topology the input's.
  bool preserve_topology = false;
  uint32_t base_triangles = 32;  // contract until the base has at most this many triangles
  // The order of the contractions (within each phase): the smallest quadric error per removed
  // triangle first (the default: coarse levels closer to the surface), or the paper's
  // smallest area x sliver factor.
  enum class ContractionOrder { quadric, paper } contraction_order = ContractionOrder::quadric;
  // Where a contracted triangle's survivor goes: to the one of its three vertices with the
  // smallest quadric error (the default, format 2.4, STRATA_FLAG_VERTEX_PLACEMENT: the coarse
  // levels keep input positions, on the surface), or to the centroid (the paper's; 2.3
  // decoders read such streams).
  enum class ContractionPlacement { vertex, centroid } contraction_placement = ContractionPlacement::vertex;
  // Compact inter-layer records (format 2.5, STRATA_FLAG_COMPACT_INTER, the default): their
  // fields coded against what the band they return into tells. false writes 2.4's records.
  bool compact_inter = true;
  // Count contexts (format 2.6, STRATA_FLAG_COUNT_CONTEXTS, the default): an intra-layer
  // record's counts coded in contexts of the neighbours below and above the layer that the
  // ends of its contour edge have. false writes 2.5's contexts.
  bool count_contexts = true;
  // Primed residual models (format 2.7, STRATA_FLAG_PRIMED_RESIDUALS, the default): the
  // intra-layer rounds' residual models start with the typical residuals of their contexts.
  bool primed_residuals = true;
  // Compact contraction records (format 2.8, STRATA_FLAG_COMPACT_CONTRACTION, the default):
  // a contraction whose survivor's coarse star is one cycle is a ring record (the three arcs
  // t's neighbours cut it into), the partners' positions are predicted from their stars, and
  // each survivor is coded as the gap from the last one. false writes 2.7's records.
  bool compact_contraction = true;
  // With compact_contraction: ring records also over a survivor's star that is an open fan
  // (it meets a boundary; such a record may lack the type II triangle of a boundary edge of t)
  // or is made of several parts (format 2.9, STRATA_FLAG_STAR_RECORDS, the default). false
  // writes 2.8's records.
  bool star_records = true;
  // Primed base geometry (format 2.9, STRATA_FLAG_PRIMED_BASE, the default): the base
  // geometry's residual models start primed at the scale that codes it smallest. false writes
  // 2.8's base geometry.
  bool primed_base = true;
  // Wedge repeats (format 2.9, STRATA_FLAG_WEDGE_REPEATS, the default): with attribute seams,
  // a channel of a vertex's extra wedge that repeats an earlier wedge's value costs one bit.
  // false writes 2.8's wedge values.
  bool wedge_repeats = true;
  // Wedge history (format 2.13, STRATA_FLAG_WEDGE_HISTORY, the default): with attribute seams,
  // in a progressive stream, a corner whose triangle slot held the same vertex when it was last
  // coded is first asked whether it keeps that wedge. false writes 2.12's corner wedges.
  bool wedge_history = true;
  // With attribute seams, the contraction order keeps the uv charts apart where it can (a
  // contraction that leaves triangles on vertices sharing no chart waits, one that removes or
  // heals such triangles goes sooner): coarse levels whose triangles can take one chart's uvs
  // at every corner. An encoder choice (no format change); false: the order of a mesh without
  // seams.
  bool seam_contraction = true;
  // With compact_contraction: the contractions come in batches of at most this share of the
  // triangles left, whose stars share no vertex, so each batch's records go by survivor and
  // their gaps are short (0: the plain greedy order). On the corpus 0.01 costs the coarse
  // levels no error (tests/bench/rd.md) and makes the contraction levels about 6% smaller.
  double contraction_batch = 0.01;
  // Which contour vertices the intra-layer rounds remove: error (the default) takes, in each
  // round, only the candidates whose geometric error is at most the error_quantile of that
  // round's candidates (and at least the last round's threshold), so that the finer levels
  // hold the small errors and the coarse levels stay closer to the surface; topology takes
  // every candidate the paper's rules allow (every other vertex).
  enum class RemovalOrder { error, topology } removal_order = RemovalOrder::error;
  double error_quantile = 1;  // 0 < q <= 1 (1: no per-round threshold)
  // The layering rounds stop once at most this share of the vertices is left (0: when they
  // stall); the contraction phase makes the coarser levels. Ignored with preserve_topology.
  // The layer decimation's coarse levels are slabs (it halves the contours, the layers thin
  // slowly); the contractions' are isotropic. With format 2.8's compact contraction records
  // (their levels cost about 12 bits per triangle at the fine end, against 8 to 10 for the
  // layering levels), stopping at 0.55 puts Strata's error below the meshoptimizer chain's at
  // every budget from 1 to 32 bits per input triangle (corpus medians, tests/bench/rd.md),
  // for streams about 10% larger than layering down to the stall (0); 0.5 to 0.7 all do.
  double layering_stop = 0.55;
  // With removal_order error: no intra-layer removal whose error exceeds this share of the
  // bounding-box diagonal (0: no cap); the contraction phase makes the coarser levels.
  double error_cap = 0.025;
  // The cap bounds the error accumulated over the rounds, not each round's own: the coarse
  // levels much closer to the input, at the price of a much longer contraction phase (about
  // 30% larger streams on the corpus).
  bool error_accumulate = false;
  // How much a layering level may grow the mesh (triangles after / before), at most: rounds
  // are grouped into levels up to this factor, and a round that alone grows the mesh more
  // (the fine rounds about double it) is split, by contour rank, into parts that each make a
  // level. The refinements keep their order, so the finest mesh and the order of the
  // refinements are the same for every value; only the level boundaries move. More levels
  // give a progressive decode more points to stop at (tests/bench/rd.md) for about 0.3% more
  // bytes at the default. Not on meshes with attribute seams: each level codes the wedges of
  // all its corners again, so a split costs them attribute bytes (uv_sphere.obj: 10%, measured when it split); their
  // rounds are grouped by at least 1.5 and never split. 1.5 with split_rounds off is the older
  // grouping (the format is the same either way). At least 1.05 (`strata encode --level-growth
  // G --split-rounds on|off`).
  double level_growth = 1.41;
  bool split_rounds = true;
  // Packets of at most this many payload bytes (0: no bound; at least 256), for decoders that
  // stage a packet at a time in a small buffer or readers that want a level every few
  // kilobytes. The encoder cuts levels that would exceed it into more levels (fewer rounds,
  // records or contractions in each, as level_growth does): about 20 bytes of framing per
  // extra level. A contracted stream's layering packet over the bound comes in parts (format
  // 2.11, STRATA_FLAG_LAYERING_PARTS), and with normals at the finest level, normals that would
  // take the finest level's packet over it come in normals packets after it (format 2.12,
  // STRATA_FLAG_NORMAL_PARTS). A packet it cannot cut over the bound is an error: the base, a
  // level of one record or a layering part of one contour, a seamed level's attribute section
  // (every corner's wedge). Attribute sections and zstd frames are sized after the levels, so
  // the encoder may take a few passes (EncodeStats::encode_passes). `strata encode
  // --max-packet-bytes N`.
  size_t max_packet_bytes = 0;
  // Vertex attributes (colors, normals, texture coordinates), coded when the mesh has them.
  bool attributes = true;
  int color_bits = 8;    // per color component, 1..16
  int normal_bits = 10;  // per octahedral component, 2..16
  int uv_bits = 12;      // per texture coordinate, 1..16
  // Normals are coded once, at the finest level, for every vertex (format 2.3,
  // STRATA_FLAG_NORMALS_LAST; with seams for every wedge, format 2.10, STRATA_FLAG_SEAM_NORMALS);
  // the coarser levels show the normals of their own surface, which the decoder computes. True: code each vertex's input normal in the level that brings it,
  // so coarse levels show the input's normals (about 1.5-2x the normal bytes).
  bool coarse_normals_coded = false;
  // Predictor switches (FORMAT.md lists them; -1, the default: the encoder tries each one per
  // level, and per channel for attributes, and keeps the cheapest).
  int intra_predictor = -1;      // intra-layer positions: 0 mean of three, 1 parallelograms,
                                 // 2 parallelograms + 4-point rule, 3 parallelograms + neighbours
  // Positions against the tangent plane of the vertex's star, in the base geometry and the
  // intra-layer rounds (format 2.4, STRATA_FLAG_PLANE_RESIDUALS): -1 (the default) lets the
  // encoder try both for the base and per level; 0 never (the stream stays readable by 2.3
  // decoders); 1 everywhere.
  int plane_residuals = -1;
  int attribute_predictor = -1;  // 0 neighbour mean, 1 parallelograms, 2 / 3 geometric normal
                                 // (normals only; other channels fall back to the mean)
  // Entropy profile (README, "Entropy profiles"): the adaptive range coder (the default), or
  // the zstd profile: the same symbols byte-aligned, each section one zstd frame (format 2.1,
  // STRATA_FLAG_ZSTD; needs a build with STRATA_WITH_ZSTD).
  enum class Entropy { range, zstd };
  Entropy entropy = Entropy::range;
  int zstd_level = 19;  // 1..22
};

// True when this build of the encoder can write the zstd profile.
bool encoder_has_zstd();

struct LevelStats {
  size_t vertices = 0, triangles = 0;
  size_t bytes = 0;  // stream bytes needed to reach this level (header included; as end_offset)
  size_t connectivity_bytes = 0, geometry_bytes = 0;  // this level's own sections
  bool changes_topology = false;
  size_t attribute_bytes = 0;    // this level's attribute section
  bool inter = false;            // holds inter-layer rounds (whole contours come back)
  size_t rounds = 0;             // simplification rounds the level undoes
  size_t inter_rounds = 0;       // of which inter-layer
  size_t records = 0;            // refinements in the level
  size_t inter_records = 0;      // of which inter-layer
  size_t paper_bound_bits = 0;   // inter-layer: the paper's n0 + n1 + n2, summed over records
  size_t intra_removed = 0;      // vertices the intra-layer rounds bring back
  double intra_bits = 0, inter_bits = 0;  // connectivity cost of the two kinds of round (ideal bits)
};

struct EncodeStats {
  size_t input_vertices = 0, input_triangles = 0;
  size_t vertices = 0, triangles = 0;        // what the stream holds
  size_t dropped_degenerate = 0;             // triangles with a repeated vertex index
  size_t dropped_unreferenced = 0;           // vertices used by no triangle
  size_t components = 0, layers = 0, contours = 0;
  size_t strip_triangles = 0, fan_triangles = 0;
  size_t header_bytes = 0, connectivity_bytes = 0, geometry_bytes = 0, total_bytes = 0;
  size_t attribute_bytes = 0;                // attribute sections (and their descriptor), all levels
  uint32_t attribute_flags = 0;              // STRATA_FLAG_COLORS ... of the stream
  uint32_t attribute_max_predictor = 0;      // the largest attribute predictor a section uses (FORMAT.md)
  uint64_t workspace_bytes = 0;
  size_t max_packet_bytes = 0;               // the largest packet payload (the header's max_packet_bytes)
  bool zstd = false;                         // the zstd profile
  size_t unpacked_bytes = 0;                 // zstd: the header's largest decompressed packet
  size_t range_bytes = 0;                    // zstd: the same stream's size in the range profile
  size_t base_vertices = 0, base_triangles = 0;
  size_t contractions = 0;                   // triangle contractions (topology non-preserving phase)
  size_t contraction_levels = 0;             // levels 1 .. this one undo them
  size_t topology_level = 0;                 // the coarsest level with the input's topology (the
                                             // levels from it on all keep it)
  size_t preserving_contractions = 0;        // of the contractions, those that keep the topology
                                             // (the first phase: the last levels to undo)
  // What the contractions met: type I, II, III triangles (t itself not counted), isolated
  // vertices, survivors left isolated (a component gone), holes.
  size_t contraction_type1 = 0, contraction_type2 = 0, contraction_type3 = 0, contraction_isolated = 0,
         contraction_vanished = 0, contraction_holes = 0;
  double contraction_bits = 0;               // their connectivity cost (ideal bits)
  double contraction_paper_bits = 0;         // the paper's log-factor estimate of the same records
  size_t contraction_ring_records = 0;       // of the contractions, those coded as ring records (2.8)
  size_t contraction_star_records = 0;       // of those, the ones over an open fan or several parts (2.9)
  size_t contraction_geometry_bytes = 0;
  size_t layering_bytes = 0;                 // the layering packet of a contracted stream
  size_t normal_packets = 0;  // --max-packet-bytes: the finest level's normals packets (2.12; 0: none)
  size_t preserving_base_vertices = 0, preserving_base_triangles = 0;  // coarsest topology-preserving level
  size_t rejected_decimations = 0;           // candidates the checks refused
  std::vector<LevelStats> levels;            // in stream order, level 0 = the base mesh
  size_t encode_passes = 1;                  // with max_packet_bytes: the passes it took
  std::vector<std::string> notes;            // one line per thing the encoder had to change
  // new_index[i] = index in the stream of input vertex i, or UINT32_MAX if dropped.
  std::vector<uint32_t> new_index;
};

class EncodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Encodes a mesh. Throws EncodeError (bad options, empty mesh, verification failure).
std::vector<uint8_t> encode(const Mesh& mesh, const EncodeOptions& options, EncodeStats* stats = nullptr);

}  // namespace strata
