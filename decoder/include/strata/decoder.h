/* Strata decoder: C API (C99 and C++).
 *
 * The decoder is freestanding: it never allocates. The caller reads the stream header,
 * asks for the exact workspace size, passes that memory in, and gets the mesh written
 * into buffers it owns.
 *
 *   strata_header h; size_t need;
 *   if (strata_peek_header(data, size, &h, &need) != STRATA_OK) ...;   // NEED_INPUT: need bytes
 *   size_t ws_size; strata_workspace_size(&h, &ws_size);
 *   void* ws = aligned_alloc(STRATA_WORKSPACE_ALIGN, ws_size);          // or a static buffer
 *   float* pos = ...;  uint32_t* idx = ...;   // h.output_vertex_count * 3 floats, h.triangle_count * 3
 *   strata_mesh_view out = {0};
 *   out.positions = pos; out.vertex_capacity = h.output_vertex_count;
 *   out.indices = idx; out.index_size = 4; out.triangle_capacity = h.triangle_count;
 *   strata_status s = strata_decode(data, size, ws, ws_size, &out);
 *
 * Every function returns a strata_status; sizes come back through out-parameters. */
#ifndef STRATA_DECODER_H
#define STRATA_DECODER_H

#include "strata/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What the stream header says. */
typedef struct strata_header {
  uint32_t version_major, version_minor;
  uint32_t flags;              /* STRATA_FLAG_* */
  uint32_t vertex_count;       /* vertices of the finest level */
  uint32_t triangle_count;     /* triangles of the finest level */
  uint32_t level_count;        /* levels in the stream (>= 1) */
  uint32_t packet_count;       /* packets after the header (follows from the fields below) */
  uint32_t max_packet_bytes;   /* largest packet payload, in bytes */
  uint64_t stream_bytes;       /* total stream size, header included */
  uint32_t position_bits;      /* quantization bits per coordinate (8..16) */
  float position_min[3];       /* dequantized position = min + q * step */
  float position_step;
  uint64_t workspace_bytes;    /* workspace a release build needs (strata_workspace_size) */
  uint32_t base_vertex_count;  /* the coarsest level (level 0) */
  uint32_t base_triangle_count;
  uint32_t extra_edges;        /* non-contour transversal edges of the base (sizes the workspace) */
  uint32_t contour_count;      /* contours of the finest level (sizes the workspace) */
  uint32_t base_contour_count; /* STRATA_FLAG_CONTRACTION: contours of the base's own layering */
  uint32_t contraction_levels; /* STRATA_FLAG_CONTRACTION: levels 1 .. this one change topology */
  uint32_t header_bytes;       /* this header's length: the first packet starts here */
  uint32_t unpacked_bytes;     /* STRATA_FLAG_ZSTD: the largest sum of one packet's decompressed
                                * sections (the workspace holds one such buffer); else 0 */
  uint32_t output_vertex_count; /* vertices an export of the finest level writes: vertex_count,
                                 * plus with STRATA_FLAG_WEDGES the duplicates at attribute seams.
                                 * Size vertex buffers (vertex_capacity) with this. */
  uint32_t refine_bits;        /* the layering levels' position bits: position_bits, or fewer
                                * with STRATA_FLAG_REFINE_BITS */
  uint32_t normal_packets;     /* STRATA_FLAG_NORMAL_PARTS: the packets of the finest level's
                                * normals, which packet_count counts; else 0 */
} strata_header;

/* The stream starts from a contracted base: levels 1 .. contraction_levels undo triangle
 * contractions (they change the topology), the levels after them are topology-preserving. */
#define STRATA_FLAG_CONTRACTION 1u
/* Vertex attributes: every level also brings the attributes of the vertices it adds.
 * Colors have 3 components (4 with STRATA_FLAG_COLOR_ALPHA), normals 3, uvs 2 per vertex
 * (strata_mesh_view). */
#define STRATA_FLAG_COLORS 2u
#define STRATA_FLAG_COLOR_ALPHA 4u
#define STRATA_FLAG_NORMALS 8u
#define STRATA_FLAG_UVS 16u
/* The zstd entropy profile (format 2.1): every section is a zstd frame of byte-aligned
 * symbols instead of range-coded bits. Decoded only by a decoder built with STRATA_WITH_ZSTD
 * (through ZSTD_initStaticDCtx inside the workspace); one built without it answers such a
 * stream with STRATA_E_UNSUPPORTED. */
#define STRATA_FLAG_ZSTD 32u
/* Attribute seams (format 2.2): a vertex may carry several attribute values ("wedges", e.g. the
 * two texture coordinates of a vertex on a UV seam); every triangle corner uses one of its
 * vertex's wedges. An export then writes one output vertex per wedge (positions duplicated,
 * in a stable order: a vertex's wedges are consecutive, vertices in stream order) and indices
 * into those, so seams stay sharp at every level and the surface does not crack. */
#define STRATA_FLAG_WEDGES 64u
/* Separate bit budgets (format 2.2, the paper's Section 5): the base and the contraction levels
 * lie on the position_bits grid, the vertices the layering levels add on a coarser one of
 * refine_bits (strata encode --bits B --bits-coarse C, C > B). */
#define STRATA_FLAG_REFINE_BITS 128u
/* Normals at the finest level (format 2.3, the encoder's default for normals):
 * only the last level codes normals, every vertex's, predicted from the finest mesh. The
 * levels before it export the normals of their own surface, which the decoder computes
 * (the area-weighted normal of each vertex's star, octahedral-quantized like a coded one),
 * so the coarse levels cost no normal bits. With STRATA_FLAG_WEDGES only with
 * STRATA_FLAG_SEAM_NORMALS. */
#define STRATA_FLAG_NORMALS_LAST 256u
/* Plane residuals (format 2.4, the encoder's default): the base geometry and each level packet
 * say whether they code a vertex's position against the plane of its star, the residual along
 * the normal's largest axis predicted from the two others. */
#define STRATA_FLAG_PLANE_RESIDUALS 512u
/* Vertex placement (format 2.4, the encoder's default): a contraction level's survivor sits at
 * one of its triangle's vertices (which one is coded), not at their centroid, so the coarse
 * levels keep input positions, on the surface. Only with STRATA_FLAG_CONTRACTION. */
#define STRATA_FLAG_VERTEX_PLACEMENT 1024u
/* Compact inter-layer records (format 2.5, the encoder's default): a contour that comes back
 * between two others has its vertex count, layer and run lengths coded against what the band
 * it returns into tells, in models that start primed. */
#define STRATA_FLAG_COMPACT_INTER 2048u
/* Count contexts (format 2.6, the encoder's default): an intra-layer record's two counts (the
 * removed vertex's neighbours in the layers below and above) are coded in contexts of how many
 * neighbours below and above the layer the ends of its contour edge have. */
#define STRATA_FLAG_COUNT_CONTEXTS 4096u
/* Primed residuals (format 2.7, the encoder's default): the models of the intra-layer rounds'
 * position residuals start as if they had coded the typical residuals of their contexts, so
 * small meshes pay less for the models' learning. */
#define STRATA_FLAG_PRIMED_RESIDUALS 8192u
/* Compact contraction records (format 2.8, the encoder's default): each survivor coded as its
 * gap from the last one, a contraction whose survivor's star is one cycle of triangles coded by
 * where t's neighbours cut that cycle (a ring record), its partners' positions predicted from
 * their stars. */
#define STRATA_FLAG_COMPACT_CONTRACTION 16384u
/* Star records (format 2.9, the encoder's default): ring records also for a survivor whose star
 * is one open fan (it meets a boundary; t may have a boundary edge) or is made of several parts
 * (a pinched vertex, after a contraction that changed the topology). Only with
 * STRATA_FLAG_COMPACT_CONTRACTION. */
#define STRATA_FLAG_STAR_RECORDS 32768u
/* Primed base geometry (format 2.9, the encoder's default): the base geometry's residual models
 * start primed, at a scale the section names, so a small base mesh (the contracted levels'
 * 20 to 30 vertices) costs about a quarter less. */
#define STRATA_FLAG_PRIMED_BASE 65536u
/* Wedge repeats (format 2.9, the encoder's default with seams): a channel of a vertex's extra
 * wedge may repeat one of its earlier wedges' values (a uv seam across a smooth normal costs a
 * bit). Only with STRATA_FLAG_WEDGES. */
#define STRATA_FLAG_WEDGE_REPEATS 131072u
/* Seam normals (format 2.10, the encoder's default with seams and normals): normals at the
 * finest level (STRATA_FLAG_NORMALS_LAST) in a stream with seams. The levels before the last
 * give every wedge of a vertex its computed normal; the last codes every wedge's normal.
 * Set exactly when both STRATA_FLAG_WEDGES and STRATA_FLAG_NORMALS_LAST are. */
#define STRATA_FLAG_SEAM_NORMALS 262144u
/* Layering parts (format 2.11, written by `strata encode --max-packet-bytes N` when the layering
 * packet would exceed N): the layering packet of a contracted stream comes in several
 * consecutive packets, each a run of contour ranks; packet_count counts them. */
#define STRATA_FLAG_LAYERING_PARTS 524288u
/* Normals packets (format 2.12, written by `strata encode --max-packet-bytes N` when the finest
 * level's normals (STRATA_FLAG_NORMALS_LAST) would not fit in N): the finest level's packet
 * brings the normals of its own surface, as the levels before it do, and normal_packets packets
 * after it code the finest level's normals, each a run of vertices. The decoder reports the
 * finest level again (STRATA_LEVEL_READY) after each one; first_new_vertex then includes the
 * run it coded. Only with STRATA_FLAG_NORMALS_LAST. */
#define STRATA_FLAG_NORMAL_PARTS 1048576u
/* Wedge history (format 2.13, the encoder's default in progressive streams with seams): each corner's wedge is first
 * predicted by the wedge its triangle slot had when it was last coded, in an earlier level,
 * when the slot held the same vertex then (as far as the low 8 bits of its index tell); a
 * corner a level leaves alone costs a fraction of a bit. Only with STRATA_FLAG_WEDGES. */
#define STRATA_FLAG_WEDGE_HISTORY 2097152u

/* The header flags this build of the decoder can decode (STRATA_FLAG_ZSTD only when it was
 * built with zstd). */
uint32_t strata_supported_flags(void);

/* The most bytes a stream header can have, so the most strata_peek_header ever needs: with
 * STRATA_HEADER_BYTES bytes (or the whole stream, when it is shorter) it never returns
 * STRATA_NEED_INPUT. The header's length varies (41 bytes and up; a 2.0 header takes at most
 * 103, with every field at its widest): it is the header's byte 6, and header_bytes once
 * parsed. */
#define STRATA_HEADER_BYTES 128

/* Parses the header. Returns STRATA_OK, STRATA_NEED_INPUT with *need set to the bytes to have
 * before the next call (7 until the header's length byte is in, then the header's length),
 * or an error (E_MAGIC, E_VERSION, E_CHECKSUM, E_CORRUPT, E_UNSUPPORTED). Consumes nothing. */
strata_status strata_peek_header(const void* data, size_t size, strata_header* header, size_t* need);

/* Exact workspace, in bytes, that strata_decode needs for this stream. */
strata_status strata_workspace_size(const strata_header* header, size_t* bytes);

/* Caller-owned output. positions: vertex_capacity * 3 floats. indices: triangle_capacity * 3
 * entries of index_size bytes (2 or 4; 2 only when the vertex count fits in 16 bits).
 * On return vertex_count and triangle_count hold the decoded counts; on STRATA_E_OUTPUT they
 * hold the counts that are needed. */
typedef struct strata_mesh_view {
  float* positions;
  uint32_t vertex_capacity;
  void* indices;
  uint32_t index_size;
  uint32_t triangle_capacity;
  uint32_t vertex_count;     /* out */
  uint32_t triangle_count;   /* out */
  /* Optional (may be NULL): vertex_capacity * 3 floats. For a geomorph from the previous
   * level: each vertex's position in that level. A vertex the last level added starts on the
   * coarse surface: a contour vertex at the end (vR) of the contour edge it splits, a
   * returning contour's vertex at the midpoint of the band chord in the middle of its gap, a
   * contraction level's at the point it expands from. Older vertices keep their position, and
   * a contraction survivor the level moved starts where it was. So a contraction level starts
   * exactly as the previous level's surface, a layering level close to it. */
  float* parent_positions;
  uint32_t first_new_vertex; /* out: the data of vertices [first_new_vertex, vertex_count) changed
                              * with this level: the new ones, and with contraction levels the
                              * survivors they moved */
  /* Optional attributes (may be NULL; ignored when the stream has none): vertex_capacity
   * values each. colors: 3 floats in [0, 1] (4 with STRATA_FLAG_COLOR_ALPHA), normals: 3
   * floats of unit length, uvs: 2 floats. The parent_* buffers, for a geomorph: each vertex's
   * value in the previous level (a new vertex starts at the mean of its two parents' starts,
   * normals renormalized, as parent_positions). */
  float* colors;
  float* normals;
  float* uvs;
  float* parent_colors;
  float* parent_normals;
  float* parent_uvs;
  /* Optional (may be NULL): vertex_capacity entries, per output vertex the stream vertex whose
   * position it carries (with STRATA_FLAG_WEDGES several output vertices share one; else the
   * identity). */
  uint32_t* source_vertices;
} strata_mesh_view;

/* One-shot decode of a whole stream into caller buffers. The workspace must be aligned to
 * STRATA_WORKSPACE_ALIGN and at least strata_workspace_size() bytes. Never reads outside
 * [data, data+size), never writes outside the workspace and the output view. */
strata_status strata_decode(const void* data, size_t size, void* workspace, size_t workspace_size,
                            strata_mesh_view* out);

/* Quantized integer positions are kept in the workspace during decode; this variant also
 * copies them out (3 uint16 per vertex) for engines that dequantize in a shader. May be NULL. */
strata_status strata_decode_quantized(const void* data, size_t size, void* workspace,
                                      size_t workspace_size, strata_mesh_view* out,
                                      uint16_t* quantized_positions);

#define STRATA_ALL_LEVELS 0xFFFFFFFFu

typedef struct strata_decode_options {
  uint32_t max_level;      /* decode levels 0..max_level (0 = the base mesh); STRATA_ALL_LEVELS */
  uint32_t allow_partial;  /* nonzero: a stream cut short gives the last level it completes */
} strata_decode_options;

typedef struct strata_decode_result {
  uint32_t level;          /* the level written to the output */
  uint32_t level_count;    /* levels in the stream */
  uint64_t bytes_used;     /* stream bytes that level needed */
} strata_decode_result;

/* Decodes up to a level, or the finest level a prefix of the stream reaches. The output view
 * needs room for that level's counts only (E_OUTPUT reports them). options and result may be
 * NULL (all levels, strict). quantized_positions may be NULL. */
strata_status strata_decode_ex(const void* data, size_t size, void* workspace, size_t workspace_size,
                               const strata_decode_options* options, strata_mesh_view* out,
                               uint16_t* quantized_positions, strata_decode_result* result);

/* What each level of a stream costs, read from the packet headers (payload checksums are
 * verified; nothing is decoded). Level 0 is the base mesh. */
typedef struct strata_level_info {
  uint32_t vertex_count, triangle_count;  /* the mesh once this level is applied */
  uint64_t end_offset;                    /* stream bytes needed to reach this level */
  uint32_t connectivity_bytes;            /* this level's own connectivity section */
  uint32_t geometry_bytes;                /* this level's own geometry section */
  uint32_t attribute_bytes;               /* this level's attribute section (base: with the descriptor;
                                           * with STRATA_FLAG_NORMAL_PARTS the finest level's with
                                           * the payloads of the normals packets in data) */
  uint32_t kind;                          /* STRATA_LEVEL_BASE, _REFINE or _CONTRACTION */
  uint32_t changes_topology;              /* 1: this level's topology differs from the level before */
} strata_level_info;

#define STRATA_LEVEL_BASE 0    /* the base mesh */
#define STRATA_LEVEL_REFINE 1  /* topology-preserving refinements (intra- and inter-layer rounds) */
#define STRATA_LEVEL_CONTRACTION 2  /* triangle expansions: the topology may change */

/* Fills levels[0 .. min(capacity, level_count)) and sets *count to the number of levels whose
 * packets lie complete in data[0, size). */
strata_status strata_stream_levels(const void* data, size_t size, strata_level_info* levels, uint32_t capacity,
                                   uint32_t* count);

/* ---- Streaming ---------------------------------------------------------------------------
 * Feed the stream as it arrives, in chunks of any size, from its first byte (the header
 * included); step decodes every packet that is complete, and export writes the level reached.
 *
 *   strata_decoder_workspace_size(&h, &n);        // from the header strata_peek_header read
 *   strata_decoder* d; strata_decoder_init(ws, n, &h, &d);
 *   while (more) {
 *     size_t used; strata_decoder_feed(d, chunk, len, &used);   // copies; keeps no pointer
 *     while ((s = strata_decoder_step(d)) == STRATA_LEVEL_READY) strata_decoder_export(d, &view, NULL);
 *     ...                                        // s: NEED_INPUT, END, or an error (sticky)
 *   }
 *
 * The decoder stages one packet at a time (at most max_packet_bytes from the header), so feed
 * consumes less than it is given when a packet is complete and waiting for step. */
typedef struct strata_decoder strata_decoder;

typedef struct strata_progress {
  uint32_t level;          /* the level the mesh is at; STRATA_ALL_LEVELS before level 0 */
  uint32_t level_count;
  uint64_t bytes_consumed; /* stream bytes fed and accepted */
  uint64_t bytes_needed;   /* bytes still needed to complete the next packet (0 at the end); until
                            * the unit's length is in (the header's first 7 bytes, a packet's
                            * first 6), the bytes needed to learn it */
} strata_progress;

/* Workspace for the streaming decoder: the one-shot workspace plus the decoder and its packet
 * stage. */
strata_status strata_decoder_workspace_size(const strata_header* header, size_t* bytes);

/* Sets up a decoder at the head of the workspace (STRATA_WORKSPACE_ALIGN-aligned). The header
 * is the one strata_peek_header read from this stream. */
strata_status strata_decoder_init(void* workspace, size_t workspace_size, const strata_header* header,
                                  strata_decoder** decoder);

/* Accepts up to size bytes; *consumed says how many (0 while a complete packet waits for
 * step). Returns STRATA_OK, STRATA_END once the whole stream is in, or the sticky error. */
strata_status strata_decoder_feed(strata_decoder* d, const void* data, size_t size, size_t* consumed);

/* Decodes the staged packet if it is complete. Returns STRATA_LEVEL_READY when a level is
 * reached (export it, then call step again; with STRATA_FLAG_NORMAL_PARTS the finest level
 * again after each of its normals packets), STRATA_NEED_INPUT, STRATA_END once the finest
 * level is decoded, or an error (sticky until strata_decoder_reset). */
strata_status strata_decoder_step(strata_decoder* d);

/* strata_decoder_step with a work budget, for a frame budget: spends about max_ops units of
 * work (>= 1) and returns STRATA_IN_PROGRESS when they ran out inside a packet; call step again
 * to go on (the stream's bytes and the results do not depend on the budgets). A unit is one
 * contour, or one vertex visited along a contour, added by an inter-layer record, given its
 * attributes or its computed normal, or half a triangle expansion: about 0.1 to 0.6
 * microseconds on a desktop core (with seams, also a coded corner's wedge; in the base
 * packets, an edge or fan triangle of the traversal, a vertex's extra edges, 1,024 elements
 * of an incidence pass, or a vertex's position). Every packet, the two base packets
 * included, pauses between any two of those.
 * While a packet is in progress there is no level to export (STRATA_E_STATE). */
strata_status strata_decoder_step_budget(strata_decoder* d, uint32_t max_ops);

/* Writes the level reached into the caller's buffers (as strata_decode does). */
strata_status strata_decoder_export(strata_decoder* d, strata_mesh_view* out, uint16_t* quantized_positions);

strata_status strata_decoder_progress(const strata_decoder* d, strata_progress* p);

/* Starts over on the same stream and workspace (clears a sticky error). */
strata_status strata_decoder_reset(strata_decoder* d);

/* ---- Static buffers ------------------------------------------------------------------------
 * A device that sizes its buffers at build time states the largest stream it accepts. */
typedef struct strata_limits {
  uint32_t max_vertices;      /* of the finest level, as exported (output_vertex_count: with
                               * STRATA_FLAG_WEDGES one per wedge) */
  uint32_t max_triangles;
  uint32_t max_packet_bytes;  /* largest packet payload */
} strata_limits;

/* The streaming decoder's workspace for any stream within the limits: the worst case. */
strata_status strata_workspace_bound(const strata_limits* limits, size_t* bytes);

/* STRATA_E_LIMIT if the stream exceeds the limits, else STRATA_OK. Check before any work. */
strata_status strata_check_limits(const strata_header* header, const strata_limits* limits);

/* A compile-time upper bound of strata_workspace_bound, for static arrays (tested to hold). */
#define STRATA_WORKSPACE_BOUND(V, T, P) \
  ((size_t)(T) * 42u + (size_t)(V) * 72u + (size_t)(P) + (size_t)132000u)

#ifdef __cplusplus
}
#endif

#endif /* STRATA_DECODER_H */
