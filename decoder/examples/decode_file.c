/* Strata example (C99): decode a .strata file with the C API and print what it holds.
 *
 *   strata_example_decode_file_c IN.strata
 *
 * Reads the whole file, peeks the header, sizes the workspace, decodes into buffers it
 * allocates, and prints the counts, the workspace size and the bounding box of the decoded
 * positions. On an error it prints the status name and exits with 1 (2 for I/O errors).
 * The decoder itself never allocates; the example uses malloc for the caller's memory. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "strata/decoder.h"

/* Reads a whole file into a malloc'ed buffer. Returns NULL on failure. */
static unsigned char* read_file(const char* path, size_t* size) {
  FILE* f = fopen(path, "rb");
  unsigned char* data = NULL;
  size_t cap = 0, n = 0;
  if (!f) return NULL;
  for (;;) {
    size_t got;
    if (n == cap) {
      unsigned char* grown;
      cap = cap ? 2 * cap : 65536;
      grown = (unsigned char*)realloc(data, cap);
      if (!grown) { free(data); fclose(f); return NULL; }
      data = grown;
    }
    got = fread(data + n, 1, cap - n, f);
    n += got;
    if (got == 0) break;
  }
  if (ferror(f)) { free(data); fclose(f); return NULL; }
  fclose(f);
  *size = n;
  return data;
}

static int fail(const char* path, const char* what, strata_status s) {
  fprintf(stderr, "%s: %s: %s\n", path, what, strata_status_name(s));
  return 1;
}

int main(int argc, char** argv) {
  const char* path;
  unsigned char* data;
  size_t size = 0, need = 0, ws_size = 0;
  strata_header h;
  strata_mesh_view out = {0};
  strata_status s;
  void* ws_block;
  void* ws;
  float* positions;
  uint32_t* indices;
  float lo[3], hi[3];
  uint32_t v;
  int k, rc = 0;

  if (argc != 2) {
    fprintf(stderr, "usage: %s IN.strata\n", argv[0]);
    return 2;
  }
  path = argv[1];
  data = read_file(path, &size);
  if (!data) {
    fprintf(stderr, "%s: cannot read the file\n", path);
    return 2;
  }

  s = strata_peek_header(data, size, &h, &need);
  if (s == STRATA_NEED_INPUT) {
    fprintf(stderr, "%s: %s: the header needs %lu bytes, the file has %lu\n", path, strata_status_name(s),
            (unsigned long)need, (unsigned long)size);
    free(data);
    return 1;
  }
  if (s != STRATA_OK) { free(data); return fail(path, "header", s); }
  s = strata_workspace_size(&h, &ws_size);
  if (s != STRATA_OK) { free(data); return fail(path, "workspace size", s); }

  /* C99 has no aligned_alloc: over-allocate and align by hand. */
  ws_block = malloc(ws_size + STRATA_WORKSPACE_ALIGN);
  ws = ws_block ? (void*)(((uintptr_t)ws_block + STRATA_WORKSPACE_ALIGN - 1) &
                          ~(uintptr_t)(STRATA_WORKSPACE_ALIGN - 1))
                : NULL;
  positions = (float*)malloc(3 * sizeof(float) * ((size_t)h.output_vertex_count + 1));
  indices = (uint32_t*)malloc(3 * sizeof(uint32_t) * ((size_t)h.triangle_count + 1));
  if (!ws_block || !positions || !indices) {
    fprintf(stderr, "%s: out of memory\n", path);
    free(ws_block); free(positions); free(indices); free(data);
    return 2;
  }

  out.positions = positions;
  out.vertex_capacity = h.output_vertex_count;
  out.indices = indices;
  out.index_size = 4;
  out.triangle_capacity = h.triangle_count;
  s = strata_decode(data, size, ws, ws_size, &out);
  if (s != STRATA_OK) {
    rc = fail(path, "decode", s);
  } else {
    for (k = 0; k < 3; ++k) lo[k] = hi[k] = out.vertex_count ? positions[k] : 0.0f;
    for (v = 0; v < out.vertex_count; ++v)
      for (k = 0; k < 3; ++k) {
        float x = positions[3 * (size_t)v + k];
        if (x < lo[k]) lo[k] = x;
        if (x > hi[k]) hi[k] = x;
      }
    printf("%s: %lu vertices, %lu triangles, %lu workspace bytes\n", path, (unsigned long)out.vertex_count,
           (unsigned long)out.triangle_count, (unsigned long)ws_size);
    printf("bounding box: min %g %g %g  max %g %g %g\n", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  }
  free(ws_block);
  free(positions);
  free(indices);
  free(data);
  return rc;
}
