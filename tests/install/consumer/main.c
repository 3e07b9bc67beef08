/* Install test consumer: decodes the stream named by argv[1] through an installed Strata
 * (find_package(Strata COMPONENTS decoder), Strata::decoder) and prints
 * "consumer: V vertices, T triangles". Exit code 0 on success, 1 on any failure. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "strata/decoder.h"

int main(int argc, char** argv) {
  FILE* f;
  unsigned char* data;
  long n;
  size_t need = 0, ws_size = 0;
  strata_header h;
  strata_mesh_view out = {0};
  strata_status s;
  void* ws;
  int rc = 1;

  if (argc != 2) { fprintf(stderr, "usage: %s IN.strata\n", argv[0]); return 1; }
  f = fopen(argv[1], "rb");
  if (!f || fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
    fprintf(stderr, "consumer: cannot read %s\n", argv[1]);
    if (f) fclose(f);
    return 1;
  }
  data = (unsigned char*)malloc((size_t)n + 1);
  if (!data || fread(data, 1, (size_t)n, f) != (size_t)n) {
    fprintf(stderr, "consumer: cannot read %s\n", argv[1]);
    fclose(f); free(data);
    return 1;
  }
  fclose(f);

  s = strata_peek_header(data, (size_t)n, &h, &need);
  if (s == STRATA_OK) s = strata_workspace_size(&h, &ws_size);
  if (s != STRATA_OK) {
    fprintf(stderr, "consumer: %s\n", strata_status_name(s));
    free(data);
    return 1;
  }
  /* 16 extra bytes so the workspace can be aligned by hand (C99 has no aligned_alloc). */
  ws = malloc(ws_size + STRATA_WORKSPACE_ALIGN);
  out.positions = (float*)malloc(12 * ((size_t)h.output_vertex_count + 1));
  out.indices = malloc(12 * ((size_t)h.triangle_count + 1));
  out.vertex_capacity = h.output_vertex_count;
  out.triangle_capacity = h.triangle_count;
  out.index_size = 4;
  if (ws && out.positions && out.indices) {
    void* aligned = (void*)(((uintptr_t)ws + STRATA_WORKSPACE_ALIGN - 1) & ~(uintptr_t)(STRATA_WORKSPACE_ALIGN - 1));
    s = strata_decode(data, (size_t)n, aligned, ws_size, &out);
    if (s == STRATA_OK && out.vertex_count == h.vertex_count && out.triangle_count == h.triangle_count) {
      printf("consumer: %lu vertices, %lu triangles\n", (unsigned long)out.vertex_count,
             (unsigned long)out.triangle_count);
      rc = 0;
    } else {
      fprintf(stderr, "consumer: decode: %s\n", strata_status_name(s));
    }
  } else {
    fprintf(stderr, "consumer: out of memory\n");
  }
  free(ws); free(out.positions); free(out.indices); free(data);
  return rc;
}
