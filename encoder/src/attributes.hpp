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
  uint32_t flags = 0;                // header flag bits (kFlagColors ...)
  std::vector<uint16_t> val;         // L.comps per vertex
  std::vector<uint8_t> descriptor;   // attr_descriptor_read's bytes
  bool present() const { return L.count > 0; }
};

// Quantizes the attributes of the vertices kept (kept[i]: the input vertex of vertex i;
// compact: its inverse, UINT32_MAX for dropped vertices). Per-corner attributes become
// per-vertex; corners whose value differs from their vertex's first one are counted in a note.
AttrSet quantize_attributes(const Mesh& mesh, const std::vector<uint32_t>& kept, const std::vector<uint32_t>& compact,
                            const EncodeOptions& opt, std::vector<std::string>& notes);

// The attribute section of every level of a stream coded without attributes (the levels'
// meshes come from decoding it): a.val in the stream's vertex order. Throws EncodeError.
// predictor: -1 picks the cheapest per level and channel, else that one (normal-only
// predictors fall back to the mean on the other channels).
// bytes (optional): each section's byte form (the zstd profile), from the same symbols.
std::vector<std::vector<uint8_t>> code_attribute_levels(const std::vector<uint8_t>& stream, const AttrSet& a,
                                                        int predictor = -1,
                                                        std::vector<std::vector<uint8_t>>* bytes = nullptr);

}  // namespace strata
