/* Static-buffer example, the way a device without a heap would use the decoder: every buffer
 * is a static array sized at build time for the largest mesh the device accepts, and the
 * stream is checked against those limits before any work. (The file I/O stands in for the
 * network.)
 *   strata_example_static_buffers FILE.strata */
#include <stdio.h>

#include "strata/decoder.h"

#define MAX_VERTICES 20000u
#define MAX_TRIANGLES 40000u
#define MAX_PACKET (64u * 1024u) /* streams made with `strata encode --max-packet-bytes 65536` fit */

static unsigned char workspace[STRATA_WORKSPACE_BOUND(MAX_VERTICES, MAX_TRIANGLES, MAX_PACKET)]
    __attribute__((aligned(STRATA_WORKSPACE_ALIGN)));
static float positions[3 * MAX_VERTICES];
static unsigned short indices16[3 * MAX_TRIANGLES];
static unsigned char chunk[512];

int main(int argc, char** argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s FILE.strata\n", argv[0]);
    return 2;
  }
  FILE* f = fopen(argv[1], "rb");
  if (!f) {
    perror(argv[1]);
    return 2;
  }
  const strata_limits limits = {MAX_VERTICES, MAX_TRIANGLES, MAX_PACKET};
  size_t n = fread(chunk, 1, sizeof chunk, f);
  strata_header h;
  size_t need = 0;
  strata_status s = strata_peek_header(chunk, n, &h, &need);
  if (s == STRATA_OK) s = strata_check_limits(&h, &limits);
  strata_decoder* d = NULL;
  if (s == STRATA_OK) s = strata_decoder_init(workspace, sizeof workspace, &h, &d);
  if (s != STRATA_OK) {
    fprintf(stderr, "%s: %s\n", argv[1], strata_status_name(s));
    fclose(f);
    return 1;
  }
  printf("static workspace %zu bytes (this stream needs at most that)\n", sizeof workspace);
  const unsigned char* p = chunk;
  while (s != STRATA_END && !strata_is_error(s)) {
    s = strata_decoder_step(d);
    if (s == STRATA_LEVEL_READY) {
      strata_mesh_view v = {0};
      v.positions = positions;
      v.vertex_capacity = MAX_VERTICES;
      v.indices = indices16;
      v.index_size = 2; /* 16-bit indices: MAX_VERTICES fits */
      v.triangle_capacity = MAX_TRIANGLES;
      if (strata_decoder_export(d, &v, NULL) == STRATA_OK)
        printf("level: %u triangles, %u vertices\n", v.triangle_count, v.vertex_count);
      continue;
    }
    if (s != STRATA_NEED_INPUT) break;
    if (n == 0) {
      n = fread(chunk, 1, sizeof chunk, f);
      p = chunk;
      if (n == 0) break;
    }
    size_t used = 0;
    s = strata_decoder_feed(d, p, n, &used);
    p += used;
    n -= used;
  }
  fclose(f);
  if (s != STRATA_END) {
    fprintf(stderr, "%s: stopped with %s\n", argv[1], strata_status_name(s));
    return 1;
  }
  return 0;
}
