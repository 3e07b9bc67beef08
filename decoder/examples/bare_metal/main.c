/* Bare-metal example: decode a stream that lives in flash (a const array linked into the
 * image) into static buffers, with no heap and no C library beyond memcpy/memmove/memset.
 * The buffers are sized at build time for the largest mesh the device accepts, and the
 * stream is checked against those limits before any work.
 *
 * The image checks what it decoded: the counts are the header's, every index is in range,
 * and (when the build passes STRATA_EXPECT_DIGEST) an FNV-1a digest of the positions and
 * indices equals the one computed from the host decoder's output. It reports through ARM
 * semihosting (a debugger, or qemu-system-arm -semihosting), which startup.c implements. */
#include <stddef.h>
#include <stdint.h>

#include "strata/decoder.h"

#ifndef MAX_VERTICES
#define MAX_VERTICES 5000u
#endif
#ifndef MAX_TRIANGLES
#define MAX_TRIANGLES 10000u
#endif

/* The one-shot decoder reads the stream in place, so no packet stage is needed: P = 0. */
static unsigned char workspace[STRATA_WORKSPACE_BOUND(MAX_VERTICES, MAX_TRIANGLES, 0)]
    __attribute__((aligned(STRATA_WORKSPACE_ALIGN)));
static float positions[3 * MAX_VERTICES];
static uint16_t indices[3 * MAX_TRIANGLES]; /* 16-bit indices: MAX_VERTICES fits */

extern const unsigned char strata_embedded_stream[];
extern const size_t strata_embedded_stream_size;

/* startup.c */
void semihost_puts(const char* s);
uint32_t stack_used(void);

static char* put_str(char* p, const char* s) {
  while (*s) *p++ = *s++;
  return p;
}
static char* put_dec(char* p, uint32_t v) {
  char tmp[10];
  int n = 0;
  do { tmp[n++] = (char)('0' + v % 10u); v /= 10u; } while (v);
  while (n) *p++ = tmp[--n];
  return p;
}
static char* put_hex(char* p, uint32_t v) {
  for (int i = 28; i >= 0; i -= 4) *p++ = "0123456789abcdef"[(v >> i) & 15u];
  return p;
}

static uint32_t fnv1a(uint32_t h, const void* data, size_t n) {
  const unsigned char* b = (const unsigned char*)data;
  for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 16777619u;
  return h;
}

/* FNV-1a over the positions as little-endian float32 bits, then the indices as little-endian
 * uint32 (tests/cross/ply_reference.mjs computes the same from a PLY). */
static uint32_t mesh_digest(uint32_t nv, uint32_t nt) {
  uint32_t h = 2166136261u;
  for (uint32_t i = 0; i < 3u * nv; ++i) {
    uint32_t u;
    __builtin_memcpy(&u, &positions[i], 4);
    unsigned char b[4] = {(unsigned char)u, (unsigned char)(u >> 8), (unsigned char)(u >> 16), (unsigned char)(u >> 24)};
    h = fnv1a(h, b, 4);
  }
  for (uint32_t i = 0; i < 3u * nt; ++i) {
    unsigned char b[4] = {(unsigned char)indices[i], (unsigned char)(indices[i] >> 8), 0, 0};
    h = fnv1a(h, b, 4);
  }
  return h;
}

static int fail(const char* what, strata_status s) {
  char line[96], *p = line;
  p = put_str(p, "strata: ");
  p = put_str(p, what);
  p = put_str(p, ": ");
  p = put_str(p, strata_status_name(s));
  p = put_str(p, "\n");
  *p = 0;
  semihost_puts(line);
  return 1;
}

int main(void) {
  const strata_limits limits = {MAX_VERTICES, MAX_TRIANGLES, 0xFFFFFFFFu};
  strata_header h;
  size_t need = 0, ws_size = 0;
  strata_status s = strata_peek_header(strata_embedded_stream, strata_embedded_stream_size, &h, &need);
  if (s != STRATA_OK) return fail("header", s);
  s = strata_check_limits(&h, &limits);
  if (s != STRATA_OK) return fail("limits", s);
  s = strata_workspace_size(&h, &ws_size);
  if (s != STRATA_OK || ws_size > sizeof workspace) return fail("workspace", s == STRATA_OK ? STRATA_E_WORKSPACE : s);

  strata_mesh_view out = {0};
  out.positions = positions;
  out.vertex_capacity = MAX_VERTICES;
  out.indices = indices;
  out.index_size = 2;
  out.triangle_capacity = MAX_TRIANGLES;
  s = strata_decode(strata_embedded_stream, strata_embedded_stream_size, workspace, sizeof workspace, &out);
  if (s != STRATA_OK) return fail("decode", s);

  int ok = out.vertex_count == h.vertex_count && out.triangle_count == h.triangle_count;
  for (uint32_t i = 0; i < 3u * out.triangle_count; ++i)
    if (indices[i] >= out.vertex_count) ok = 0;
  uint32_t digest = mesh_digest(out.vertex_count, out.triangle_count);
#ifdef STRATA_EXPECT_DIGEST
  if (digest != (uint32_t)STRATA_EXPECT_DIGEST) ok = 0;
#endif

  char line[160], *p = line;
  p = put_str(p, "strata: ");
  p = put_dec(p, out.vertex_count);
  p = put_str(p, " vertices, ");
  p = put_dec(p, out.triangle_count);
  p = put_str(p, " triangles, workspace ");
  p = put_dec(p, (uint32_t)ws_size);
  p = put_str(p, " bytes, stack ");
  p = put_dec(p, stack_used());
  p = put_str(p, " bytes, digest ");
  p = put_hex(p, digest);
#ifdef STRATA_EXPECT_DIGEST
  p = put_str(p, " (expected ");
  p = put_hex(p, (uint32_t)STRATA_EXPECT_DIGEST);
  p = put_str(p, ")");
#endif
  p = put_str(p, ok ? ": ok\n" : ": MISMATCH\n");
  *p = 0;
  semihost_puts(line);
  return ok ? 0 : 1;
}
