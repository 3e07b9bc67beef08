/* wasm32 wrapper: the freestanding decoder as a WebAssembly module with no imports.
 *
 * The decoder never allocates. This file gives JavaScript a bump allocator over the module's
 * linear memory (grown with memory.grow) to place the input, and a one-call decode that
 * takes the workspace and the output buffers from it. JavaScript reads the results out of
 * the exported memory:
 *
 *   const { instance } = await WebAssembly.instantiate(bytes, {});   // no imports
 *   const x = instance.exports;
 *   const p = x.strata_wasm_alloc(stream.length);
 *   new Uint8Array(x.memory.buffer, p, stream.length).set(stream);
 *   const s = x.strata_wasm_decode(p, stream.length, 0xFFFFFFFF);     // every level
 *   const r = new Uint32Array(x.memory.buffer, x.strata_wasm_result(), STRATA_WASM_RESULT_WORDS);
 *   new Float32Array(x.memory.buffer, r[POSITIONS], 3 * r[VERTICES]);  // and r[INDICES]
 *
 * x.strata_wasm_reset() frees everything at once. tests/cross/wasm_decode.mjs does this.
 *
 * Streaming (the browser demo, decoder/examples/web/): one streaming decoder at a time, fed
 * as the bytes arrive, with its own result block (strata_wasm_stream_result, words ST_*):
 *
 *   const buf = x.strata_wasm_stream_buffer(CAP);   // frees everything; a staging area
 *   // copy the stream's first n bytes (STRATA_HEADER_BYTES, 128, are always enough) to buf, then:
 *   x.strata_wasm_stream_open(buf, n);               // NEED_INPUT (1): ST_NEED header bytes
 *   // then every byte from the stream's first (the header's again), at most CAP at a time:
 *   x.strata_wasm_stream_feed(buf, n);               // ST_CONSUMED of them accepted
 *   while (x.strata_wasm_stream_step() === 2)        // STRATA_LEVEL_READY
 *     x.strata_wasm_stream_export();                 // ST_POSITIONS, ST_INDICES hold the level,
 *                                                    // ST_PARENTS its geomorph starts
 *   // step: NEED_INPUT (1): feed the rest; END (3): the finest level is decoded
 *
 * decoder/examples/web/strata.js does this. */
#include <stddef.h>
#include <stdint.h>

#include "strata/decoder.h"

#define EXPORT(name) __attribute__((export_name(#name))) name

/* ---- bump allocator over linear memory, from the linker's __heap_base ---------------- */
extern unsigned char __heap_base;
static uintptr_t heap_next;

void* EXPORT(strata_wasm_alloc)(uint32_t size) {
  if (heap_next == 0) heap_next = (uintptr_t)&__heap_base;
  uintptr_t p = (heap_next + (STRATA_WORKSPACE_ALIGN - 1)) & ~(uintptr_t)(STRATA_WORKSPACE_ALIGN - 1);
  if (size > UINTPTR_MAX - p) return NULL;
  uintptr_t end = p + size;
  uintptr_t have = (uintptr_t)__builtin_wasm_memory_size(0) * 65536u;
  if (end > have) {
    uintptr_t pages = (end - have + 65535u) / 65536u;
    if (__builtin_wasm_memory_grow(0, pages) == (size_t)-1) return NULL;
  }
  heap_next = end;
  return (void*)p;
}

static strata_decoder* stream_decoder; /* the streaming decoder (below), in that memory */

void EXPORT(strata_wasm_reset)(void) {
  heap_next = 0;
  stream_decoder = NULL;
}

/* ---- decode ---------------------------------------------------------------------------- */
/* The words of the result block (strata_wasm_result). */
enum {
  R_STATUS,             /* strata_status of the last strata_wasm_decode */
  R_VERTICES,           /* decoded vertices */
  R_TRIANGLES,          /* decoded triangles */
  R_HEADER_VERTICES,    /* the header's counts (the finest level) */
  R_HEADER_TRIANGLES,
  R_LEVEL,              /* the level decoded */
  R_LEVEL_COUNT,
  R_POSITIONS,          /* address of 3 * vertices float32 */
  R_INDICES,            /* address of 3 * triangles uint32 */
  R_WORKSPACE_BYTES,
  R_BYTES_USED,         /* stream bytes the level needed */
  STRATA_WASM_RESULT_WORDS
};
static uint32_t result[STRATA_WASM_RESULT_WORDS];

const uint32_t* EXPORT(strata_wasm_result)(void) { return result; }
uint32_t EXPORT(strata_wasm_result_words)(void) { return STRATA_WASM_RESULT_WORDS; }
const char* EXPORT(strata_wasm_status_name)(int32_t s) { return strata_status_name((strata_status)s); }

/* Decodes levels 0..max_level (STRATA_ALL_LEVELS: all) of the stream at data, or the finest
 * level a prefix completes. Allocates the workspace and the output with strata_wasm_alloc. */
int32_t EXPORT(strata_wasm_decode)(const void* data, uint32_t size, uint32_t max_level) {
  for (int i = 0; i < STRATA_WASM_RESULT_WORDS; ++i) result[i] = 0;
  strata_header h;
  size_t need = 0, ws_size = 0;
  strata_status s = strata_peek_header(data, size, &h, &need);
  if (s == STRATA_OK) s = strata_workspace_size(&h, &ws_size);
  void* ws = NULL;
  float* pos = NULL;
  uint32_t* idx = NULL;
  if (s == STRATA_OK) {
    ws = strata_wasm_alloc((uint32_t)ws_size);
    pos = (float*)strata_wasm_alloc(h.output_vertex_count * 12u);
    idx = (uint32_t*)strata_wasm_alloc(h.triangle_count * 12u);
    if (!ws || !pos || !idx) s = STRATA_E_WORKSPACE;
  }
  if (s == STRATA_OK) {
    strata_mesh_view out = {0};
    out.positions = pos;
    out.vertex_capacity = h.output_vertex_count;
    out.indices = idx;
    out.index_size = 4;
    out.triangle_capacity = h.triangle_count;
    strata_decode_options opt = {max_level, 1};
    strata_decode_result r = {0};
    s = strata_decode_ex(data, size, ws, ws_size, &opt, &out, NULL, &r);
    result[R_VERTICES] = out.vertex_count;
    result[R_TRIANGLES] = out.triangle_count;
    result[R_HEADER_VERTICES] = h.vertex_count;
    result[R_HEADER_TRIANGLES] = h.triangle_count;
    result[R_LEVEL] = r.level;
    result[R_LEVEL_COUNT] = r.level_count;
    result[R_POSITIONS] = (uint32_t)(uintptr_t)pos;
    result[R_INDICES] = (uint32_t)(uintptr_t)idx;
    result[R_WORKSPACE_BYTES] = (uint32_t)ws_size;
    result[R_BYTES_USED] = (uint32_t)r.bytes_used;
  }
  result[R_STATUS] = (uint32_t)s;
  return (int32_t)s;
}

/* ---- streaming ------------------------------------------------------------------------- */
/* The words of the stream result block (strata_wasm_stream_result). */
enum {
  ST_STATUS,            /* strata_status of the last strata_wasm_stream_* call */
  ST_NEED,              /* open: header bytes needed; after: bytes still needed for the next packet */
  ST_CONSUMED,          /* feed: bytes accepted by that call */
  ST_BYTES_CONSUMED,    /* stream bytes accepted so far */
  ST_LEVEL,             /* the level the mesh is at (0xFFFFFFFF before level 0) */
  ST_LEVEL_COUNT,
  ST_VERTICES,          /* export: the level's counts */
  ST_TRIANGLES,
  ST_FIRST_NEW_VERTEX,  /* export: vertices [this, ST_VERTICES) came with the level */
  ST_HEADER_VERTICES,   /* open: the header's counts (the finest level) */
  ST_HEADER_TRIANGLES,
  ST_POSITIONS,         /* address of 3 * ST_HEADER_VERTICES float32 */
  ST_INDICES,           /* address of 3 * ST_HEADER_TRIANGLES uint32 */
  ST_WORKSPACE_BYTES,   /* the streaming decoder's workspace */
  ST_STREAM_BYTES,      /* the header's stream size (low 32 bits) */
  ST_PARENTS,           /* address of 3 * ST_HEADER_VERTICES float32: each vertex's position in the
                         * level before (strata_mesh_view.parent_positions), for a geomorph */
  STRATA_WASM_STREAM_RESULT_WORDS
};
static uint32_t stream_result[STRATA_WASM_STREAM_RESULT_WORDS];
static strata_header stream_header;
static float* stream_pos;
static float* stream_parent;
static uint32_t* stream_idx;

const uint32_t* EXPORT(strata_wasm_stream_result)(void) { return stream_result; }
uint32_t EXPORT(strata_wasm_stream_result_words)(void) { return STRATA_WASM_STREAM_RESULT_WORDS; }

static int32_t stream_done(strata_status s) {
  strata_progress p;
  if (stream_decoder && strata_decoder_progress(stream_decoder, &p) == STRATA_OK) {
    stream_result[ST_LEVEL] = p.level;
    stream_result[ST_LEVEL_COUNT] = p.level_count;
    stream_result[ST_BYTES_CONSUMED] = (uint32_t)p.bytes_consumed;
    stream_result[ST_NEED] = (uint32_t)p.bytes_needed;
  }
  stream_result[ST_STATUS] = (uint32_t)s;
  return (int32_t)s;
}

/* Frees everything and forgets the decoder (strata_wasm_reset), and allocates a staging buffer
 * of size bytes for JavaScript to copy chunks into. Returns its address (0: out of memory). */
void* EXPORT(strata_wasm_stream_buffer)(uint32_t size) {
  strata_wasm_reset();
  return strata_wasm_alloc(size);
}

/* Reads the header from the stream's first size bytes (it does not feed them) and sets up
 * the decoder, its workspace and output buffers for the finest level's counts, after the
 * staging buffer. STRATA_NEED_INPUT: ST_NEED says how many bytes the header needs. */
int32_t EXPORT(strata_wasm_stream_open)(const void* data, uint32_t size) {
  for (int i = 0; i < STRATA_WASM_STREAM_RESULT_WORDS; ++i) stream_result[i] = 0;
  if (stream_decoder) return stream_done(STRATA_E_STATE);  /* strata_wasm_stream_buffer first */
  size_t need = 0, ws_size = 0;
  strata_status s = strata_peek_header(data, size, &stream_header, &need);
  if (s == STRATA_NEED_INPUT) stream_result[ST_NEED] = (uint32_t)need;
  if (s == STRATA_OK) s = strata_decoder_workspace_size(&stream_header, &ws_size);
  void* ws = NULL;
  if (s == STRATA_OK) {
    ws = strata_wasm_alloc((uint32_t)ws_size);
    stream_pos = (float*)strata_wasm_alloc(stream_header.output_vertex_count * 12u);
    stream_parent = (float*)strata_wasm_alloc(stream_header.output_vertex_count * 12u);
    stream_idx = (uint32_t*)strata_wasm_alloc(stream_header.triangle_count * 12u);
    if (!ws || !stream_pos || !stream_parent || !stream_idx) s = STRATA_E_WORKSPACE;
  }
  if (s == STRATA_OK) s = strata_decoder_init(ws, ws_size, &stream_header, &stream_decoder);
  if (s == STRATA_OK) {
    stream_result[ST_HEADER_VERTICES] = stream_header.vertex_count;
    stream_result[ST_HEADER_TRIANGLES] = stream_header.triangle_count;
    stream_result[ST_POSITIONS] = (uint32_t)(uintptr_t)stream_pos;
    stream_result[ST_INDICES] = (uint32_t)(uintptr_t)stream_idx;
    stream_result[ST_WORKSPACE_BYTES] = (uint32_t)ws_size;
    stream_result[ST_STREAM_BYTES] = (uint32_t)stream_header.stream_bytes;
    stream_result[ST_PARENTS] = (uint32_t)(uintptr_t)stream_parent;
  }
  return stream_done(s);
}

/* strata_decoder_feed: OK, END once the whole stream is in, or the sticky error. */
int32_t EXPORT(strata_wasm_stream_feed)(const void* data, uint32_t size) {
  size_t used = 0;
  strata_status s = stream_decoder ? strata_decoder_feed(stream_decoder, data, size, &used) : STRATA_E_STATE;
  stream_result[ST_CONSUMED] = (uint32_t)used;
  return stream_done(s);
}

/* strata_decoder_step: STRATA_LEVEL_READY, STRATA_NEED_INPUT, STRATA_END or an error. */
int32_t EXPORT(strata_wasm_stream_step)(void) {
  return stream_done(stream_decoder ? strata_decoder_step(stream_decoder) : STRATA_E_STATE);
}

/* strata_decoder_step_budget: the same, at most about `units` units of work, or
 * STRATA_IN_PROGRESS (4) when they ran out inside a packet (call again, after a frame). */
int32_t EXPORT(strata_wasm_stream_step_budget)(uint32_t units) {
  return stream_done(stream_decoder ? strata_decoder_step_budget(stream_decoder, units) : STRATA_E_STATE);
}

/* strata_decoder_export into the buffers at ST_POSITIONS, ST_PARENTS and ST_INDICES. */
int32_t EXPORT(strata_wasm_stream_export)(void) {
  if (!stream_decoder) return stream_done(STRATA_E_STATE);
  strata_mesh_view out = {0};
  out.positions = stream_pos;
  out.parent_positions = stream_parent;
  out.vertex_capacity = stream_header.output_vertex_count;
  out.indices = stream_idx;
  out.index_size = 4;
  out.triangle_capacity = stream_header.triangle_count;
  strata_status s = strata_decoder_export(stream_decoder, &out, NULL);
  stream_result[ST_VERTICES] = out.vertex_count;
  stream_result[ST_TRIANGLES] = out.triangle_count;
  stream_result[ST_FIRST_NEW_VERTEX] = out.first_new_vertex;
  return stream_done(s);
}
