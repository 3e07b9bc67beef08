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
 * x.strata_wasm_reset() frees everything at once. tests/cross/wasm_decode.mjs does this. */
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

void EXPORT(strata_wasm_reset)(void) { heap_next = 0; }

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
    pos = (float*)strata_wasm_alloc(h.vertex_count * 12u);
    idx = (uint32_t*)strata_wasm_alloc(h.triangle_count * 12u);
    if (!ws || !pos || !idx) s = STRATA_E_WORKSPACE;
  }
  if (s == STRATA_OK) {
    strata_mesh_view out = {0};
    out.positions = pos;
    out.vertex_capacity = h.vertex_count;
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
