// The .strata byte layout: constants, the header, the packet framing and the level counts (see FORMAT.md).
#pragma once
#include "deps.h"
#include "strata/common.h"

namespace strata {

constexpr uint8_t kMagic[4] = {'S', 'T', 'R', 'A'};
constexpr uint8_t kVersionMajor = 2;
// The newest minor version this code reads. 2.1 adds the zstd profile (flag bit 5 and the
// unpacked_bytes field), 2.2 attribute seams (flag bit 6 and the wedge_count field) and the
// separate bit budgets (flag bit 7 and the refine_bits field), 2.3 normals coded at the finest
// level (flag bit 8), 2.4 plane residuals and vertex placement (flag bits 9 and 10), 2.5
// compact inter-layer records (flag bit 11), 2.6 count contexts (flag bit 12), 2.7 primed
// residuals (flag bit 13), 2.8 to 2.10 flag bits 14 to 18, 2.11 layering parts (flag bit 19
// and the layering_packets field), 2.12 normals packets (flag bit 20 and the normal_packets
// field), 2.13 wedge history (flag bit 21); the encoder writes the oldest minor version that has what a stream
// uses, so older decoders read the rest.
constexpr uint8_t kVersionMinor = 13;
// The header is variable-length: magic, version, its own length (byte 6), the fields (LEB128
// counts), CRC-32C. kHeaderPrefixBytes are enough to learn the length.
constexpr size_t kHeaderPrefixBytes = 7;
constexpr size_t kMinHeaderBytes = 41;   // every LEB128 field one byte
constexpr size_t kMaxHeaderBytes = 128;  // STRATA_HEADER_BYTES: room for fields a minor version adds
// A packet header is a type/flags byte, the payload length (LEB128, 1..5 bytes) and a CRC-32C.
constexpr size_t kMinPacketHeaderBytes = 6;
constexpr size_t kMaxPacketHeaderBytes = 10;
// The counts at the head of a level or contraction packet: three LEB128 values.
constexpr size_t kMaxLevelPrefixBytes = 20;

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
  kPacketNormals = 6,           // kFlagNormalParts: a run of the finest level's normals (no level)
};
// Packet flags (contraction packets only): the level changes the topology. The packet header's
// first byte is type | flags << 4.
constexpr uint8_t kPacketFlagTopology = 1;
// Header flags.
constexpr uint32_t kFlagContraction = 1;  // the base is contracted: contraction packets, then a layering packet
// Vertex attributes (attr.h): each level's packet carries an attribute section.
constexpr uint32_t kFlagColors = 2, kFlagColorAlpha = 4, kFlagNormals = 8, kFlagUVs = 16;
constexpr uint32_t kFlagAttributes = kFlagColors | kFlagColorAlpha | kFlagNormals | kFlagUVs;
// The zstd profile (bytecoder.h): every section is the byte form of its symbols, compressed as
// one zstd frame; the header then carries unpacked_bytes.
constexpr uint32_t kFlagZstd = 32;
// Attribute seams (attr.h, wedges): a vertex may carry several attribute values (wedges), each
// triangle corner names the one it uses; the header then carries wedge_count.
constexpr uint32_t kFlagWedges = 64;
// The paper's separate bit budgets (2.2): the layering levels' new vertices lie on a grid of
// refine_bits (below position_bits, the grid of the base and the contraction levels); the
// header then carries refine_bits.
constexpr uint32_t kFlagRefineBits = 128;
// Normals at the finest level (2.3): the levels before the last code no normal; each shows the
// normals of its own geometry (attr_normal_previews), and the last level codes every vertex's
// normal over the finest mesh. Only with kFlagNormals; with kFlagWedges only with
// kFlagSeamNormals (2.10).
constexpr uint32_t kFlagNormalsLast = 256;
// 2.4: each level packet codes one more bit after its predictor: whether its intra-layer rounds
// code each new vertex's position in the frame of its star's plane (levels.h).
constexpr uint32_t kFlagPlaneResiduals = 512;
// 2.4: contraction records place the survivor at one of its triangle's vertices (contract.h).
constexpr uint32_t kFlagVertexPlacement = 1024;
// 2.5: compact inter-layer records: their fields coded against what the band around A tells
// (its vertex count, B's layer, the band's triangles), in primed models (levels.h,
// inter_level_code_k).
constexpr uint32_t kFlagCompactInter = 2048;
// 2.6: a removed vertex's counts (n_prev, n_next) are coded in contexts of how many neighbours
// below and above the layer the two ends of its contour edge have (levels.h, lv_sides).
constexpr uint32_t kFlagCountContexts = 4096;
// 2.7: the intra-layer rounds' residual models start primed with the typical residuals of
// their contexts (levels.h, LevelModelsT::prime_residuals).
constexpr uint32_t kFlagPrimedResiduals = 8192;
// 2.8: compact contraction records: survivors as gaps, ring records (a contraction whose
// survivor's coarse star is one cycle and whose type II triangles split it into three arcs is
// coded by the arcs), partners predicted from their stars (contract.h). Only with
// kFlagContraction.
constexpr uint32_t kFlagCompactContraction = 16384;
// 2.9: star records: ring records also over a survivor's star that is one open fan (an empty
// slot between the fan's ends; the record may lack the type II triangle of a boundary edge of
// t) or is made of several parts (fans and cycles: the record cuts one, the others go whole to
// one vertex of t) (contract.h). Only with kFlagCompactContraction.
constexpr uint32_t kFlagStarRecords = 32768;
// 2.9: the base geometry section says (after its plane bit) with what scale its residual
// models start primed (geom.h, GeomModels::prime_residuals).
constexpr uint32_t kFlagPrimedBase = 65536;
// 2.9: with seams (kFlagWedges), a channel of an extra wedge may repeat the value of one of its
// vertex's earlier wedges (a uv seam across a smooth normal), coded as a bit (attr.h,
// WedgeRepeatModels). Only with kFlagWedges.
constexpr uint32_t kFlagWedgeRepeats = 131072;
// 2.10: kFlagNormalsLast with seams (kFlagWedges): a level before the last gives every wedge of
// a vertex the vertex's computed normal (its whole star's), the last codes every wedge's
// normal. Only with both kFlagWedges and kFlagNormalsLast, which then needs it.
constexpr uint32_t kFlagSeamNormals = 262144;
// 2.11: the layering packet comes in layering_packets consecutive parts (a header field, at
// least 2), each one a section that starts with how many contour ranks it codes (contract.h,
// layering_code_k), so that an encoder can keep every packet within a bound. Only when the
// stream has a layering packet.
constexpr uint32_t kFlagLayeringParts = 524288;
// 2.12: with kFlagNormalsLast, the finest level's packet codes the normals as a level before
// the last does (only the orientation of its computed ones), and normal_packets packets (a
// header field, at least 1) after it code every vertex's normal, each a run of vertices
// (attr.h, attr_code_normal_part), so that an encoder can keep every packet within a bound.
// Only with kFlagNormalsLast and at least two levels.
constexpr uint32_t kFlagNormalParts = 1048576;
// 2.13: with seams (kFlagWedges), each corner's wedge is first predicted by the wedge its
// triangle slot's corner had when it was last coded, in an earlier level, if that corner held
// the same vertex then (as far as the low 8 bits of its index tell: attr.h, wedge history).
// A corner that a level leaves alone so costs a fraction of a bit. Only with kFlagWedges.
constexpr uint32_t kFlagWedgeHistory = 2097152;
// A vertex has at most this many wedges (a corner's wedge index is one byte).
constexpr uint32_t kMaxWedgesPerVertex = 256;
constexpr uint32_t kMaxLevels = 255;

// Resumable decoding (strata_decoder_step_budget): the record loops of a level packet
// (levels.h) and of an attribute section (attr.h) keep their state in a cursor and, given a
// budget of work units, return kSuspended when it runs out, to go on from the same place at the
// next call with the same coders. The encoder and the one-shot decoder call them with an
// unlimited budget; the coded bits do not depend on where a decode pauses.
// Internal only, never returned by the API: 15, inside the enum's value range (-16 .. 15, the
// smallest bit-field that holds every code) and above every public code.
constexpr strata_status kSuspended = (strata_status)15;
static_assert((int)kSuspended > (int)STRATA_IN_PROGRESS, "kSuspended must not be a public status code");
constexpr uint64_t kUnlimited = ~(uint64_t)0;

struct Header {
  uint8_t version_major, version_minor;
  uint8_t header_bytes;  // this header's length, CRC included (set by header_write and header_read)
  uint32_t flags;
  uint32_t vertex_count, triangle_count, level_count, max_packet_bytes;
  uint32_t packet_count;  // not stored: expected_packets(), set by header_read
  uint32_t layering_packets;  // kFlagLayeringParts: the layering packet's parts (else 1 when there is one)
  uint32_t normal_packets;    // kFlagNormalParts: the packets of the finest level's normals (else 0)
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
  uint32_t unpacked_bytes;       // kFlagZstd: the largest sum of one packet's decompressed sections
  uint32_t wedge_count;          // kFlagWedges: the finest level's wedges, every vertex's included (>= V)
  uint8_t refine_bits;           // kFlagRefineBits: the layering levels' bits, 8 <= it < position_bits; else position_bits
};
// The layering levels' residual scale: their positions move in steps of 2^shift grid units.
static inline uint32_t refine_shift(const Header& h) {
  return (h.flags & kFlagRefineBits) ? (uint32_t)(h.position_bits - h.refine_bits) : 0u;
}
// The vertices an export of the finest level writes: one per wedge with seams, else one per
// vertex.
static inline uint32_t output_vertices(const Header& h) {
  return (h.flags & kFlagWedges) ? h.wedge_count : h.vertex_count;
}
// A contracted stream has a layering packet when layering levels follow its contraction levels.
static inline bool has_layering_packet(const Header& h) {
  return (h.flags & kFlagContraction) && (uint64_t)h.contraction_levels + 1 < h.level_count;
}
// Packets after the header: two base packets, one per level after the base, the layering
// packet (kFlagLayeringParts: its parts) and the normals packets (kFlagNormalParts).
static inline uint32_t layering_packets(const Header& h) {
  return !has_layering_packet(h) ? 0u : (h.flags & kFlagLayeringParts) ? h.layering_packets : 1u;
}
static inline uint32_t normal_packets(const Header& h) { return (h.flags & kFlagNormalParts) ? h.normal_packets : 0u; }
static inline uint64_t expected_packets(const Header& h) {
  return 1ull + h.level_count + layering_packets(h) + normal_packets(h);
}
// Entries of the contour-start table: the finest layering's, or the base's when larger.
static inline uint32_t start_entries(const Header& h) {
  return h.base_contour_count > h.contour_count ? h.base_contour_count : h.contour_count;
}

// LEB128: 7 bits a byte, low group first, the top bit set on every byte but the last. A value
// has one encoding: the shortest (a last byte of 0 after another byte is corrupt).
static inline size_t leb_size(uint64_t v) {
  size_t n = 1;
  while (v >= 0x80) { v >>= 7; ++n; }
  return n;
}
static inline size_t leb_put(uint8_t* o, uint64_t v) {
  size_t n = 0;
  while (v >= 0x80) { o[n++] = (uint8_t)(v | 0x80); v >>= 7; }
  o[n++] = (uint8_t)v;
  return n;
}
// Reads a LEB128 value of at most max_bits (32 or 64) from d[0..avail): STRATA_OK with *v and
// *used, STRATA_NEED_INPUT if it runs past avail, STRATA_E_CORRUPT if it is longer than
// max_bits allow, exceeds them or is not the shortest encoding.
strata_status leb_get(const uint8_t* d, size_t avail, unsigned max_bits, uint64_t* v, size_t* used);
static inline uint32_t zigzag(int64_t x) { return (uint32_t)(((uint64_t)x << 1) ^ (uint64_t)(x >> 63)); }
static inline int64_t unzigzag(uint32_t u) { return (int64_t)(u >> 1) ^ -(int64_t)(u & 1); }
// ceil(log2 n): the equiprobable bits that tell a value below n (0 for n <= 1).
static inline int bit_length(uint32_t n) { return n <= 1 ? 0 : 32 - __builtin_clz(n - 1); }
// The count that opens one part of a section cut into packets (the layering parts, 2.11; the
// normals packets, 2.12): n of the `left` items the parts before did not code, in
// bit_length(left + 1) equiprobable bits (n may be all of them). The encoder gives *n; false
// (corrupt) unless 1 <= n <= left.
template <class Coder>
static inline bool part_count_code(Coder& c, uint32_t left, uint32_t* n) {
  const int nb = bit_length(left + 1);
  if constexpr (Coder::kEnc) c.direct(*n, nb);
  else *n = c.direct(nb);
  return *n >= 1 && *n <= left;
}

// The header's length for these fields (h.header_bytes is not read).
size_t header_size(const Header& h);
// Serializes h into header_size(h) bytes, CRC included; sets h.header_bytes and returns it.
size_t header_write(Header& h, uint8_t out[kMaxHeaderBytes]);
// Parses and validates (magic, version, length, CRC, field ranges and cross-checks).
// STRATA_NEED_INPUT while size is below kHeaderPrefixBytes or the header's length.
strata_status header_read(const uint8_t* data, size_t size, Header* h);

struct PacketView {
  uint8_t type;
  uint8_t flags;
  const uint8_t* payload;
  uint32_t payload_bytes;
};
// Writes a packet header (type | flags << 4, the LEB128 length, the CRC over those bytes and
// the payload) into out; returns its size (6..10).
size_t packet_header_write(uint8_t type, uint8_t flags, const uint8_t* payload, uint32_t bytes,
                           uint8_t out[kMaxPacketHeaderBytes]);
static inline size_t packet_header_size(uint32_t bytes) { return 5 + leb_size(bytes); }
// The packet header at d[0..size): E_TRUNCATED below kMinPacketHeaderBytes (whatever the bytes
// are), E_CORRUPT for a malformed length or one above max_payload, else STRATA_OK with its size
// and the payload length. The streaming decoder and packet_read decide the same way.
strata_status packet_header_parse(const uint8_t* d, size_t size, uint32_t max_payload, uint32_t* header_bytes,
                                  uint32_t* payload_bytes);
// Reads the packet at data[0..size): E_TRUNCATED if incomplete, E_CHECKSUM, E_CORRUPT.
// On success *consumed = header + payload bytes.
strata_status packet_read(const uint8_t* data, size_t size, uint32_t max_payload, PacketView* p,
                          size_t* consumed);

// The counts at the head of a level or contraction packet's payload: the vertices added minus
// one, the triangles added minus twice the vertices added (zigzag), the connectivity bytes.
struct LevelPrefix {
  uint32_t vertex_count, triangle_count;  // after the level
  uint32_t connectivity_bytes, geometry_bytes, attribute_bytes;
  uint32_t bytes;  // of the prefix
};
// With attributes (geometry_bytes not null) a fourth value, the geometry section's size,
// follows; the attribute section is the rest of the payload.
size_t level_prefix_write(uint32_t v_before, uint32_t t_before, uint32_t v_after, uint32_t t_after,
                          uint32_t connectivity_bytes, const uint32_t* geometry_bytes, uint8_t out[kMaxLevelPrefixBytes]);
// E_CORRUPT unless v_before < vertices after <= V, triangles after <= T and the sections fit
// the payload.
strata_status level_prefix_read(const uint8_t* payload, uint32_t payload_bytes, uint32_t v_before, uint32_t t_before,
                                 uint32_t V, uint32_t T, bool attributes, LevelPrefix* out);

}  // namespace strata
