/* Streaming example: feeds a .strata file to the decoder 4 KiB at a time, as if it arrived
 * over a slow link, and prints every level as soon as it is complete. Each call to step is
 * one "frame" with a work budget (strata_decoder_step_budget), as a render loop would make it:
 * a large level takes several frames instead of one long stall.
 *   strata_example_stream_chunks FILE.strata [UNITS_PER_FRAME]   (default 20000, ~5-10 ms) */
#include <stdio.h>
#include <stdlib.h>

#include "strata/decoder.h"

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    fprintf(stderr, "usage: %s FILE.strata [UNITS_PER_FRAME]\n", argv[0]);
    return 2;
  }
  const long units = argc == 3 ? atol(argv[2]) : 20000;
  if (units < 1 || units > 0x7FFFFFFFL) {
    fprintf(stderr, "%s: the budget must be 1 .. 2^31 - 1 units\n", argv[0]);
    return 2;
  }
  unsigned long frames = 0; /* step calls since the last level */
  FILE* f = fopen(argv[1], "rb");
  if (!f) {
    perror(argv[1]);
    return 2;
  }
  unsigned char chunk[4096];
  unsigned char head[STRATA_HEADER_BYTES];
  size_t have = fread(head, 1, sizeof head, f);
  strata_header h;
  size_t need = 0;
  strata_status s = strata_peek_header(head, have, &h, &need);
  if (s != STRATA_OK) {
    fprintf(stderr, "%s: %s\n", argv[1], strata_status_name(s == STRATA_NEED_INPUT ? STRATA_E_TRUNCATED : s));
    fclose(f);
    return 1;
  }
  size_t ws_size = 0;
  strata_decoder_workspace_size(&h, &ws_size);
  void* ws = aligned_alloc(STRATA_WORKSPACE_ALIGN, (ws_size + 15) & ~(size_t)15);
  float* pos = malloc(sizeof(float) * 3 * h.output_vertex_count);
  unsigned* idx = malloc(sizeof(unsigned) * 3 * h.triangle_count);
  strata_decoder* d = NULL;
  s = strata_decoder_init(ws, ws_size, &h, &d);
  printf("%u levels, %u triangles at the finest, workspace %zu bytes\n", h.level_count, h.triangle_count, ws_size);
  /* The header bytes already read are the stream's first bytes: feed them too. */
  const unsigned char* p = head;
  size_t n = have;
  while (s == STRATA_OK || s == STRATA_NEED_INPUT || s == STRATA_LEVEL_READY || s == STRATA_IN_PROGRESS) {
    s = strata_decoder_step_budget(d, (uint32_t)units);
    ++frames;
    if (s == STRATA_IN_PROGRESS) continue; /* the frame's budget is spent: draw, then go on */
    if (s == STRATA_LEVEL_READY) {
      strata_mesh_view v = {0};
      v.positions = pos;
      v.vertex_capacity = h.output_vertex_count;
      v.indices = idx;
      v.index_size = 4;
      v.triangle_capacity = h.triangle_count;
      strata_progress pr;
      strata_decoder_export(d, &v, NULL);
      strata_decoder_progress(d, &pr);
      printf("level %u: %u triangles, %u vertices after %llu bytes, in %lu frame(s)\n", pr.level, v.triangle_count,
             v.vertex_count, (unsigned long long)pr.bytes_consumed, frames);
      frames = 0;
      continue;
    }
    if (s != STRATA_NEED_INPUT) break;
    if (n == 0) {
      n = fread(chunk, 1, sizeof chunk, f);
      p = chunk;
      if (n == 0) break; /* the file ended before the stream did */
    }
    size_t used = 0;
    s = strata_decoder_feed(d, p, n, &used);
    p += used;
    n -= used;
  }
  fclose(f);
  int rc = s == STRATA_END ? 0 : 1;
  if (rc) fprintf(stderr, "%s: stopped with %s\n", argv[1], strata_status_name(s));
  free(idx);
  free(pos);
  free(ws);
  return rc;
}
