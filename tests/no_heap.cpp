// The decoder allocates nothing at run time: every allocation function the test binary can
// see (operator new and delete, and malloc, calloc, realloc, aligned_alloc, posix_memalign and
// free, wrapped at link time with --wrap: tests/CMakeLists.txt) counts its calls while a
// decode runs, one-shot and streaming, and the count must stay zero. (The link-time half is
// the freestanding_symbols test: the decoder libraries reference none of these symbols.)
#include <catch2/catch.hpp>

#include <cstdlib>
#include <new>
#include <vector>

#include "decode_util.hpp"
#include "meshgen.hpp"
#include "strata/decoder.h"
#include "strata/encoder.hpp"

namespace {
volatile bool g_counting = false;
volatile unsigned long g_calls = 0;
inline void count() {
  if (g_counting) g_calls = g_calls + 1;
}
}  // namespace

extern "C" {
void* __real_malloc(size_t);
void* __real_calloc(size_t, size_t);
void* __real_realloc(void*, size_t);
void* __real_aligned_alloc(size_t, size_t);
int __real_posix_memalign(void**, size_t, size_t);
void __real_free(void*);
void* __wrap_malloc(size_t n) { count(); return __real_malloc(n); }
void* __wrap_calloc(size_t a, size_t b) { count(); return __real_calloc(a, b); }
void* __wrap_realloc(void* p, size_t n) { count(); return __real_realloc(p, n); }
void* __wrap_aligned_alloc(size_t a, size_t n) { count(); return __real_aligned_alloc(a, n); }
int __wrap_posix_memalign(void** p, size_t a, size_t n) { count(); return __real_posix_memalign(p, a, n); }
void __wrap_free(void* p) { count(); __real_free(p); }
}

void* operator new(size_t n) {
  count();
  if (void* p = __real_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { count(); __real_free(p); }
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete(void* p, size_t) noexcept { operator delete(p); }
void operator delete[](void* p, size_t) noexcept { operator delete(p); }

TEST_CASE("the decoder makes no allocation while it decodes", "[heap]") {
  // The counters see allocations (the encoder's, say): the check below would catch the decoder's.
  g_calls = 0;
  g_counting = true;
  std::vector<int>* probe = new std::vector<int>(16);
  delete probe;
  void* m = std::malloc(8);
  std::free(m);
  g_counting = false;
  REQUIRE(g_calls >= 4);

  // Both entropy profiles: with zstd, decompression runs in the workspace (a static DCtx).
  for (int run = 0; run < 4; ++run) {
    const bool preserve = run & 1, zstd = run >= 2;
    if (zstd && !(strata::encoder_has_zstd() && (strata_supported_flags() & STRATA_FLAG_ZSTD))) continue;
    INFO("preserve_topology " << preserve << ", zstd " << zstd);
    strata::Mesh mesh = meshgen::sphere(16, 24);
    meshgen::append(mesh, meshgen::genus3(), 3, 0, 0);
    if (zstd) meshgen::with_attributes(mesh, true, true, true, false);
    strata::EncodeOptions opt;
    opt.preserve_topology = preserve;
    if (zstd) opt.entropy = strata::EncodeOptions::Entropy::zstd;
    const std::vector<uint8_t> s = strata::encode(mesh, opt);
    strata_header h;
    size_t need = 0, ws = 0, sws = 0;
    REQUIRE(strata_peek_header(s.data(), s.size(), &h, &need) == STRATA_OK);
    REQUIRE(strata_workspace_size(&h, &ws) == STRATA_OK);
    REQUIRE(strata_decoder_workspace_size(&h, &sws) == STRATA_OK);
    testutil::AlignedBuf buf(ws), sbuf(sws);
    std::vector<float> pos(3 * (size_t)h.vertex_count), parents(3 * (size_t)h.vertex_count);
    std::vector<uint32_t> idx(3 * (size_t)h.triangle_count);
    std::vector<uint16_t> q(3 * (size_t)h.vertex_count);
    strata_mesh_view v{};
    v.positions = pos.data();
    v.parent_positions = parents.data();
    v.vertex_capacity = h.vertex_count;
    v.indices = idx.data();
    v.index_size = 4;
    v.triangle_capacity = h.triangle_count;

    g_calls = 0;
    g_counting = true;
    const strata_status one = strata_decode_quantized(s.data(), s.size(), buf.p, ws, &v, q.data());
    strata_decoder* d = nullptr;
    strata_status init = strata_decoder_init(sbuf.p, sws, &h, &d);
    uint32_t levels = 0;
    strata_status st = init;
    for (size_t off = 0; init == STRATA_OK && off < s.size();) {
      size_t used = 0;
      st = strata_decoder_feed(d, s.data() + off, std::min<size_t>(97, s.size() - off), &used);
      off += used;
      if (st != STRATA_OK) break;
      while ((st = strata_decoder_step(d)) == STRATA_LEVEL_READY) {
        ++levels;
        if (strata_decoder_export(d, &v, nullptr) != STRATA_OK) st = STRATA_E_STATE;
      }
      if (st != STRATA_NEED_INPUT) break;
    }
    g_counting = false;
    CHECK(one == STRATA_OK);
    CHECK(init == STRATA_OK);
    CHECK(st == STRATA_END);
    CHECK(levels == h.level_count);
    CHECK(g_calls == 0);
  }
}
