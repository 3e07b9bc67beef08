// The .strata byte layout: constants, the fixed header and packet framing (see FORMAT.md).
#pragma once
#include "deps.h"
#include "strata/common.h"

namespace strata {

constexpr uint8_t kMagic[4] = {'S', 'T', 'R', 'A'};
constexpr uint16_t kVersionMajor = 1;
constexpr uint16_t kVersionMinor = 0;
constexpr size_t kHeaderBytes = 96;
constexpr size_t kPacketHeaderBytes = 12;

constexpr int kMinPositionBits = 8;
constexpr int kMaxPositionBits = 16;

// Hard format limits (a stream beyond them is corrupt whatever the caller allows).
constexpr uint32_t kMaxVertices = 0x3FFFFFFFu;
constexpr uint32_t kMaxTriangles = 0x3FFFFFFFu;

enum PacketType : uint8_t {
  kPacketBaseConnectivity = 1,  // layering + strips + fans of the base mesh (range coded)
  kPacketBaseGeometry = 2,      // quantized positions of the base mesh (range coded)
  kPacketLevel = 3,             // one level: intra-layer refinements (FORMAT.md)
  kPacketContraction = 4,       // one level of triangle expansions (topology non-preserving)
  kPacketLayering = 5,          // the layering of the mesh the expansions rebuilt (no level)
};
// Packet flags (contraction packets only): the level changes the topology.
constexpr uint8_t kPacketFlagTopology = 1;
// Header flags.
constexpr uint32_t kFlagContraction = 1;  // the base is contracted: contraction packets, then a layering packet
// Vertex attributes (attr.h): each level's packet carries an attribute section.
constexpr uint32_t kFlagColors = 2, kFlagColorAlpha = 4, kFlagNormals = 8, kFlagUVs = 16;
constexpr uint32_t kFlagAttributes = kFlagColors | kFlagColorAlpha | kFlagNormals | kFlagUVs;
constexpr uint32_t kMaxLevels = 255;

struct Header {
  uint16_t version_major, version_minor;
  uint32_t flags;
  uint32_t vertex_count, triangle_count, level_count, packet_count, max_packet_bytes;
  uint64_t stream_bytes;
  uint8_t position_bits;
  float position_min[3];
  float position_step;
  uint64_t workspace_bytes;
  uint32_t base_vertex_count, base_triangle_count;  // the coarsest level
  uint32_t extra_edges;  // non-contour transversal edges of the base mesh (sizes the workspace)
  uint32_t contour_count;  // contours of the finest level's layering (sizes the workspace)
  uint32_t base_contour_count;   // kFlagContraction: contours of the base mesh's own layering
  uint32_t contraction_levels;   // kFlagContraction: levels 1 .. this one are contraction levels
};
// A contracted stream has a layering packet when layering levels follow its contraction levels.
static inline bool has_layering_packet(const Header& h) {
  return (h.flags & kFlagContraction) && (uint64_t)h.contraction_levels + 1 < h.level_count;
}
// Packets after the header: two base packets, one per level after the base, and the layering
// packet.
static inline uint64_t expected_packets(const Header& h) { return 1ull + h.level_count + (has_layering_packet(h) ? 1 : 0); }
// Entries of the contour-start table: the finest layering's, or the base's when larger.
static inline uint32_t start_entries(const Header& h) {
  return h.base_contour_count > h.contour_count ? h.base_contour_count : h.contour_count;
}

// Serializes h into 96 bytes, CRC included.
void header_write(const Header& h, uint8_t out[kHeaderBytes]);
// Parses and validates (magic, version, CRC, field ranges and cross-checks).
strata_status header_read(const uint8_t* data, size_t size, Header* h);

struct PacketView {
  uint8_t type;
  uint8_t flags;
  const uint8_t* payload;
  uint32_t payload_bytes;
};
// Writes a packet header (type, flags, length, CRC over the first 8 header bytes and the
// payload) into out[12].
void packet_header_write(uint8_t type, uint8_t flags, const uint8_t* payload, uint32_t bytes,
                         uint8_t out[kPacketHeaderBytes]);
// Reads the packet at data[0..size): E_TRUNCATED if incomplete, E_CHECKSUM, E_CORRUPT.
// On success *consumed = 12 + payload bytes.
strata_status packet_read(const uint8_t* data, size_t size, uint32_t max_payload, PacketView* p,
                          size_t* consumed);

}  // namespace strata
