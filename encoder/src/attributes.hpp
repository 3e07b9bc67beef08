// Encoder side of the vertex attributes (common/src/attr.h): quantization of a mesh's colors,
// normals and texture coordinates, and the attribute section of every level.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "attr.h"
#include "strata/encoder.hpp"

namespace strata {

struct AttrSet {
  AttrLayout L{};
  uint32_t flags = 0;                // header flag bits (kFlagColors ...; kFlagWedges with seams)
  std::vector<uint16_t> val;         // L.comps per vertex: its wedge 0
  std::vector<uint8_t> descriptor;   // attr_descriptor_read's bytes
  // Seams (kFlagWedges): the extra wedges of vertex v are xval records xoff[v] .. xoff[v+1]-1;
  // corner_wedge: per corner of the input's triangles, the wedge it uses (0xFF: a dropped
  // triangle's corner).
  std::vector<uint32_t> xoff;
  std::vector<uint16_t> xval;
  std::vector<uint8_t> corner_wedge;
  bool present() const { return L.count > 0; }
  bool wedges() const { return (flags & kFlagWedges) != 0; }
};

// Attribute charts of a seamed mesh: its triangles (tris: 3 vertex ids each, below V) joined
// across every edge whose two vertices use the same wedges (wedge: 3 per triangle) in both
// triangles, where the attributes are continuous. Each triangle's chart: the smallest
// triangle index in it.
std::vector<uint32_t> wedge_charts(const std::vector<uint32_t>& tris, const std::vector<uint8_t>& wedge, uint32_t V);
// Per kept vertex (compact: the input's vertex -> kept index, V kept), the charts (sorted) of
// the kept input triangles around it, by wedge_charts over the uv values when the mesh has uvs
// (a normal's hard edge inside a uv chart does not split it), else over the wedges.
std::vector<std::vector<uint32_t>> vertex_uv_charts(const Mesh& mesh, const AttrSet& a, const std::vector<uint32_t>& compact,
                                                    uint32_t V);

// The finest level's triangles with the wedges of their corners, in the stream's vertex ids,
// and the finest positions: what the wedges of every level are chosen from.
struct WedgeSource {
  std::vector<uint32_t> tris;   // 3 per input triangle kept
  std::vector<uint8_t> wedge;   // 3 per input triangle kept
  std::vector<uint16_t> q;      // 3 per vertex
};

// Quantizes the attributes of the vertices kept (kept[i]: the input vertex of vertex i;
// compact: its inverse, UINT32_MAX for dropped vertices). Per-corner attributes (OBJ's vt/vn
// indices) give each vertex one wedge per distinct quantized value among its corners: the
// first corner's is wedge 0, in val.
AttrSet quantize_attributes(const Mesh& mesh, const std::vector<uint32_t>& kept, const std::vector<uint32_t>& compact,
                            const EncodeOptions& opt, std::vector<std::string>& notes);

// The attribute section of every level of a stream coded without attributes (the levels'
// meshes come from decoding it): a.val in the stream's vertex order. Throws EncodeError.
// predictor: -1 picks the cheapest per level and channel, else that one (normal-only
// predictors fall back to the mean on the other channels). *max_predictor: the largest one
// the sections use (kAttrPredDistance needs format 2.2).
// bytes (optional): each section's byte form (the zstd profile), from the same symbols.
// With seams (a.wedges()) ws gives the finest level's corners, a.xoff and a.xval are in the
// stream's vertex order too, and each level's corners take the wedge of the input corner they
// are (a level triangle that is an input triangle), or else of one chart (wedge_charts) for the
// whole triangle where its three vertices share one; a corner outside that chart takes the
// wedge the code predicts (an earlier neighbour's across an edge), or else that of the input
// corner of the same vertex that lies most nearly in the same direction.
// Normals packets (format 2.12, kFlagNormalParts), for a packet bound: with normals at the
// finest level (kFlagNormalsLast) and a budget, when the finest level's packet (finest_bytes of
// counts, connectivity and geometry, and its attribute section) would exceed the budget, its
// section codes the normals as a preview and the normals come in parts of consecutive vertices
// after it, each section within the budget (range coded; with bytes, their byte forms too).
struct NormalParts {
  size_t budget = 0, finest_bytes = 0;  // in: 0 = no parts
  std::vector<std::vector<uint8_t>> sections, bytes;  // out: empty = none
  std::vector<uint32_t> counts;  // out: the vertices of each part
};
std::vector<std::vector<uint8_t>> code_attribute_levels(const std::vector<uint8_t>& stream, const AttrSet& a,
                                                        int predictor = -1,
                                                        std::vector<std::vector<uint8_t>>* bytes = nullptr,
                                                        const WedgeSource* ws = nullptr,
                                                        uint32_t* max_predictor = nullptr,
                                                        NormalParts* parts = nullptr);

}  // namespace strata
