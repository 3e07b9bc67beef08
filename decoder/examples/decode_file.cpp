// Strata example (C++17): decode a .strata file with the header-only wrapper strata/decoder.hpp.
//
//   strata_example_decode_file_cpp IN.strata
//
// The same steps and output as decode_file.c. It picks 16-bit indices when the vertex count
// allows it. Like the decoder, it builds with -fno-exceptions -fno-rtti -nostdinc++: only the
// C library's <stdio.h> and <stdlib.h> besides the wrapper.
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "strata/decoder.hpp"

namespace {

// Memory the caller owns, freed on scope exit.
struct Block {
  void* p = nullptr;
  explicit Block(size_t n) : p(malloc(n ? n : 1)) {}
  ~Block() { free(p); }
  Block(const Block&) = delete;
  Block& operator=(const Block&) = delete;
};

bool read_file(const char* path, Block& out, size_t& size) {
  FILE* f = fopen(path, "rb");
  if (!f) return false;
  bool ok = fseek(f, 0, SEEK_END) == 0;
  long n = ok ? ftell(f) : -1;
  ok = ok && n >= 0 && fseek(f, 0, SEEK_SET) == 0;
  if (ok) {
    free(out.p);
    out.p = malloc((size_t)n + 1);
    ok = out.p && fread(out.p, 1, (size_t)n, f) == (size_t)n;
    size = (size_t)n;
  }
  fclose(f);
  return ok;
}

int fail(const char* path, const char* what, strata::Status s) {
  fprintf(stderr, "%s: %s: %s\n", path, what, strata::status_name(s));
  return 1;
}

template <class Index>
int decode_and_print(const char* path, const void* data, size_t size, const strata::Header& h, size_t ws_size) {
  Block ws_block(ws_size + STRATA_WORKSPACE_ALIGN);
  Block positions(3 * sizeof(float) * (size_t)h.output_vertex_count);
  Block indices(3 * sizeof(Index) * (size_t)h.triangle_count);
  if (!ws_block.p || !positions.p || !indices.p) {
    fprintf(stderr, "%s: out of memory\n", path);
    return 2;
  }
  // malloc does not promise STRATA_WORKSPACE_ALIGN: align by hand.
  void* ws = (void*)(((uintptr_t)ws_block.p + STRATA_WORKSPACE_ALIGN - 1) & ~(uintptr_t)(STRATA_WORKSPACE_ALIGN - 1));

  strata::MeshView<Index> out{(float*)positions.p, h.output_vertex_count, (Index*)indices.p, h.triangle_count};
  const strata::Status s = strata::decode(data, size, ws, ws_size, out);
  if (s != strata::Status::ok) return fail(path, "decode", s);

  const float* p = out.positions;
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (uint32_t v = 0; v < out.vertex_count; ++v)
    for (int k = 0; k < 3; ++k) {
      const float x = p[3 * (size_t)v + k];
      if (v == 0 || x < lo[k]) lo[k] = x;
      if (v == 0 || x > hi[k]) hi[k] = x;
    }
  printf("%s: %lu vertices, %lu triangles, %lu workspace bytes\n", path, (unsigned long)out.vertex_count,
         (unsigned long)out.triangle_count, (unsigned long)ws_size);
  printf("bounding box: min %g %g %g  max %g %g %g\n", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  printf("indices: %d-bit\n", (int)(8 * sizeof(Index)));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s IN.strata\n", argv[0]);
    return 2;
  }
  const char* path = argv[1];
  Block data(0);
  size_t size = 0;
  if (!read_file(path, data, size)) {
    fprintf(stderr, "%s: cannot read the file\n", path);
    return 2;
  }

  strata::Header h{};
  size_t need = 0, ws_size = 0;
  strata::Status s = strata::peek_header(data.p, size, h, need);
  if (s == strata::Status::need_input) {
    fprintf(stderr, "%s: %s: the header needs %lu bytes, the file has %lu\n", path, strata::status_name(s),
            (unsigned long)need, (unsigned long)size);
    return 1;
  }
  if (s != strata::Status::ok) return fail(path, "header", s);
  s = strata::workspace_size(h, ws_size);
  if (s != strata::Status::ok) return fail(path, "workspace size", s);

  if (h.output_vertex_count <= 65536u) return decode_and_print<uint16_t>(path, data.p, size, h, ws_size);
  return decode_and_print<uint32_t>(path, data.p, size, h, ws_size);
}
