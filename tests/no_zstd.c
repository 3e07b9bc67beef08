/* A decoder built without the zstd profile (STRATA_WITH_ZSTD off: tests/CMakeLists.txt builds
 * strata_decoder_nozstd from the same sources when the main build has zstd) answers a zstd
 * stream with STRATA_E_UNSUPPORTED at every entry point, and still decodes a range-coded one.
 * Usage: strata_no_zstd_check RANGE.strata ZSTD.strata   (exit 0 on success) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "strata/decoder.h"

static unsigned char* slurp(const char* path, size_t* n) {
  FILE* f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long len = ftell(f);
  fseek(f, 0, SEEK_SET);
  unsigned char* d = (unsigned char*)malloc(len > 0 ? (size_t)len : 1);
  *n = fread(d, 1, (size_t)len, f);
  fclose(f);
  return d;
}

static int failures = 0;
#define EXPECT(cond)                                                 \
  do {                                                               \
    if (!(cond)) {                                                   \
      fprintf(stderr, "%s:%d: failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                    \
    }                                                                \
  } while (0)

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  size_t rn = 0, zn = 0;
  unsigned char* r = slurp(argv[1], &rn);
  unsigned char* z = slurp(argv[2], &zn);
  if (!r || !z) return 2;
  EXPECT((strata_supported_flags() & STRATA_FLAG_ZSTD) == 0);
  strata_header h;
  size_t need = 0, ws = 0;
  /* The zstd stream: refused at the header, by every entry point. */
  EXPECT(strata_peek_header(z, zn, &h, &need) == STRATA_E_UNSUPPORTED);
  strata_mesh_view v;
  memset(&v, 0, sizeof v);
  static float pos[3 * 65536];
  static unsigned idx[3 * 131072];
  v.positions = pos;
  v.vertex_capacity = 65536;
  v.indices = idx;
  v.index_size = 4;
  v.triangle_capacity = 131072;
  void* mem = aligned_alloc(STRATA_WORKSPACE_ALIGN, 1u << 24);
  EXPECT(strata_decode(z, zn, mem, 1u << 24, &v) == STRATA_E_UNSUPPORTED);
  /* The header as a zstd-capable decoder reads it: the range stream's, with the flag. */
  EXPECT(strata_peek_header(r, rn, &h, &need) == STRATA_OK);
  EXPECT(strata_workspace_size(&h, &ws) == STRATA_OK);
  EXPECT(strata_decode(r, rn, mem, 1u << 24, &v) == STRATA_OK && v.triangle_count == h.triangle_count);
  strata_header hz = h;
  hz.flags |= STRATA_FLAG_ZSTD;
  hz.unpacked_bytes = 1000;
  EXPECT(strata_workspace_size(&hz, &ws) == STRATA_E_UNSUPPORTED);
  EXPECT(strata_decoder_workspace_size(&hz, &ws) == STRATA_E_UNSUPPORTED);
  strata_decoder* d = NULL;
  EXPECT(strata_decoder_init(mem, 1u << 24, &hz, &d) == STRATA_E_UNSUPPORTED);
  strata_limits lim = {h.vertex_count, h.triangle_count, h.max_packet_bytes};
  EXPECT(strata_check_limits(&hz, &lim) == STRATA_E_UNSUPPORTED);
  printf("zstd stream: %s; range stream: %u triangles\n", strata_status_name(strata_peek_header(z, zn, &h, &need)),
         v.triangle_count);
  free(mem);
  free(r);
  free(z);
  return failures ? 1 : 0;
}
