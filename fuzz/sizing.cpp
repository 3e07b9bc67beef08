// fuzz_sizing: workspace and output buffers of every size around the exact one, each followed
// by memory ASan refuses (Buf below), so a one-byte overrun is caught. Linked
// against strata_decoder_nocrc, so mutated streams with new counts still decode.
//
// Input: a stream (the seeds are fuzz_decode_oneshot's). The choices (which sizes below the
// exact one, how much slack above it, which level, index size, optional outputs) come from a
// hash of the input.
//
// Invariants checked (abort on violation):
// - one-shot workspace of s bytes (s = 0, 1, 15, 16, 17, a random size, exact-17 .. exact-1):
//   STRATA_E_WORKSPACE; exact and exact + k: the status of the reference decode; a misaligned
//   workspace: STRATA_E_WORKSPACE;
// - outputs: the counts of a level come from an empty view (STRATA_E_OUTPUT with the needed
//   counts); then every combination of vertex capacity {0, nv-1, nv, nv+k} and triangle
//   capacity {0, nt-1, nt, nt+k}, with 2- or 4-byte indices, the optional parent positions
//   and quantized positions in buffers of exactly the capacity: STRATA_E_OUTPUT with the
//   needed counts unless both fit (and 16-bit indices can hold the vertex count); success
//   writes exactly the counts (sentinels past them stay) and the reference mesh; a null
//   index buffer is E_OUTPUT, an index size of 3 is E_ARG;
// - the streaming decoder: init with s < exact bytes is E_WORKSPACE, with exact and exact + k
//   it decodes the stream (fed in one piece) to the state the one-shot decoder reaches, and
//   export into short buffers is E_OUTPUT; the static bound (strata_workspace_bound) of limits
//   equal to the header's counts holds it (a range-coded stream; a zstd stream passes
//   strata_check_limits only when it fits), and strata_check_limits refuses limits one short.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fuzz_check.h"
#include "strata/decoder.h"

namespace {

constexpr uint32_t kMaxCount = 1u << 16;  // many decodes per input: keep them small
constexpr uint32_t kMaxPacket = 1u << 20;

// A buffer of exactly n bytes, 16-aligned at its start, whose end ASan guards: under ASan it
// is carved from one pool reused by every input, with the bytes after it poisoned
// (__asan_poison_memory_region marks a partial last granule too, so a one-byte overrun is
// caught as with an allocation of its own), which spares the allocator tens of large
// allocations per input (its quarantine recycling was the slowest part, and under load it
// went past the 1 s timeout). Without ASan, or when the pool is full: its own allocation.
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define STRATA_SIZING_POOL 1
#endif
#endif
#if !defined(STRATA_SIZING_POOL) && defined(__SANITIZE_ADDRESS__)
#define STRATA_SIZING_POOL 1
#endif
#ifdef STRATA_SIZING_POOL
}  // namespace
#include <sanitizer/asan_interface.h>
#include <sys/mman.h>
namespace {
constexpr size_t kPoolBytes = size_t(96) << 20;  // mapped, not allocated: LeakSanitizer does not scan it
constexpr size_t kRedZone = 64;
uint8_t* g_pool = nullptr;
size_t g_top = 0;  // bytes of the pool in use (Bufs are freed last-in first-out)
void pool_reset() {
  if (!g_pool) {
    void* m = mmap(nullptr, kPoolBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    g_pool = m == MAP_FAILED ? nullptr : (uint8_t*)m;
    if (g_pool) ASAN_POISON_MEMORY_REGION(g_pool, kPoolBytes);
  }
  g_top = 0;
}
#else
void pool_reset() {}
#endif

struct Buf {
  void* p = nullptr;
  size_t n = 0;
  bool pooled = false;
  size_t top_before = 0;
  explicit Buf(size_t bytes) : n(bytes) {
#ifdef STRATA_SIZING_POOL
    if (g_pool && bytes && g_top + bytes + kRedZone + 16 <= kPoolBytes) {
      top_before = g_top;
      p = g_pool + g_top;
      ASAN_UNPOISON_MEMORY_REGION(p, bytes);
      g_top = (g_top + bytes + kRedZone + 15) & ~(size_t)15;
      pooled = true;
      return;
    }
#endif
    if (posix_memalign(&p, STRATA_WORKSPACE_ALIGN, bytes) != 0) p = nullptr;
  }
  ~Buf() {
#ifdef STRATA_SIZING_POOL
    if (pooled) {
      ASAN_POISON_MEMORY_REGION(p, n);
      if (g_top == ((top_before + n + kRedZone + 15) & ~(size_t)15)) g_top = top_before;  // the last one
      return;
    }
#endif
    std::free(p);
  }
  Buf(const Buf&) = delete;
  Buf& operator=(const Buf&) = delete;
};

struct Rng {
  uint64_t s;
  uint32_t next() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return (uint32_t)(s >> 33);
  }
};

strata_mesh_view view(void* pos, uint32_t vcap, void* idx, uint32_t isz, uint32_t tcap) {
  strata_mesh_view v;
  std::memset(&v, 0, sizeof v);
  v.positions = (float*)pos;
  v.vertex_capacity = vcap;
  v.indices = idx;
  v.index_size = isz;
  v.triangle_capacity = tcap;
  return v;
}

struct Ref {
  strata_status status;
  uint32_t nv = 0, nt = 0;
  std::vector<float> pos, parent;
  std::vector<uint32_t> idx;
  std::vector<uint16_t> q;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* input, size_t n) {
  pool_reset();
  Buf copy(n);  // the stream in an exact-size buffer
  if (!copy.p) return 0;
  if (n) std::memcpy(copy.p, input, n);
  const uint8_t* data = (const uint8_t*)copy.p;
  strata_header h;
  size_t need = 0;
  if (strata_peek_header(data, n, &h, &need) != STRATA_OK) return 0;
  if (h.output_vertex_count > kMaxCount || h.triangle_count > kMaxCount || h.max_packet_bytes > kMaxPacket) return 0;
  uint64_t hash = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) hash = (hash ^ data[i]) * 1099511628211ull;
  Rng rng{hash};

  size_t exact = 0;
  FUZZ_CHECK(strata_workspace_size(&h, &exact) == STRATA_OK && exact > 64);

  // The reference: the chosen level with allow_partial, exact workspace, 4-byte indices.
  const uint32_t level = rng.next() % 4 == 0 ? STRATA_ALL_LEVELS : rng.next() % h.level_count;
  const strata_decode_options opt{level, 1};
  Ref ref;
  {
    Buf ws(exact);
    if (!ws.p) return 0;
    float dp[3];
    uint32_t di[3];
    strata_mesh_view v = view(dp, 0, di, 4, 0);
    ref.status = strata_decode_ex(data, n, ws.p, exact, &opt, &v, nullptr, nullptr);
    if (ref.status == STRATA_E_OUTPUT) {  // a level decodes: these are its counts
      ref.nv = v.vertex_count;
      ref.nt = v.triangle_count;
      FUZZ_CHECK(ref.nv >= 3 && ref.nv <= h.output_vertex_count && ref.nt >= 1 && ref.nt <= h.triangle_count);
      ref.pos.resize(3 * (size_t)ref.nv);
      ref.parent.resize(3 * (size_t)ref.nv);
      ref.q.resize(3 * (size_t)ref.nv);
      ref.idx.resize(3 * (size_t)ref.nt);
      v = view(ref.pos.data(), ref.nv, ref.idx.data(), 4, ref.nt);
      v.parent_positions = ref.parent.data();
      ref.status = strata_decode_ex(data, n, ws.p, exact, &opt, &v, ref.q.data(), nullptr);
      FUZZ_CHECK(ref.status == STRATA_OK);
    } else {
      FUZZ_CHECK(strata_is_error(ref.status) && ref.status != STRATA_E_WORKSPACE);
    }
  }

  // One-shot workspace sizes. The view has room for the whole finest level.
  {
    std::vector<float> pos(3 * (size_t)h.output_vertex_count);
    std::vector<uint32_t> idx(3 * (size_t)h.triangle_count);
    const size_t k = 1 + rng.next() % 64;
    const size_t sizes[] = {0, 1, 15, 16, 17, (size_t)(rng.next() % exact), exact / 2, exact - 17, exact - 16,
                            exact - 15, exact - 1, exact, exact + 1, exact + k};
    for (size_t s : sizes) {
      Buf ws(s);
      if (!ws.p && s) return 0;
      strata_mesh_view v = view(pos.data(), h.output_vertex_count, idx.data(), 4, h.triangle_count);
      const strata_status st = strata_decode_ex(data, n, ws.p, s, &opt, &v, nullptr, nullptr);
      if (s < exact) FUZZ_CHECK(st == STRATA_E_WORKSPACE);
      else FUZZ_CHECK(st == ref.status);
    }
    Buf ws(exact + 16);  // misaligned by 8
    if (!ws.p) return 0;
    strata_mesh_view v = view(pos.data(), h.output_vertex_count, idx.data(), 4, h.triangle_count);
    FUZZ_CHECK(strata_decode_ex(data, n, (uint8_t*)ws.p + 8, exact + 8, &opt, &v, nullptr, nullptr) ==
               STRATA_E_WORKSPACE);
  }

  Buf ws(exact);
  if (!ws.p) return 0;
  if (ref.status == STRATA_OK) {
    const uint32_t nv = ref.nv, nt = ref.nt;
    const uint32_t kv = 1 + rng.next() % 8, kt = 1 + rng.next() % 8;
    const uint32_t vcaps[] = {0, nv - 1, nv, nv + kv}, tcaps[] = {0, nt - 1, nt, nt + kt};
    for (uint32_t vcap : vcaps)
      for (uint32_t tcap : tcaps) {
        const uint32_t isz = (rng.next() & 1) ? 2 : 4;
        const bool with_parent = rng.next() & 1, with_q = rng.next() & 1;
        Buf pos(sizeof(float) * 3 * (size_t)vcap), idx((size_t)isz * 3 * tcap);
        Buf parent(with_parent ? sizeof(float) * 3 * (size_t)vcap : 0), q(with_q ? 6 * (size_t)vcap : 0);
        if ((vcap && !pos.p) || (tcap && !idx.p)) return 0;
        if (pos.p) std::memset(pos.p, 0xA5, pos.n);
        if (idx.p) std::memset(idx.p, 0xA5, idx.n);
        if (with_parent && parent.p) std::memset(parent.p, 0xA5, parent.n);
        if (with_q && q.p) std::memset(q.p, 0xA5, q.n);
        strata_mesh_view v = view(pos.p, vcap, idx.p, isz, tcap);
        if (with_parent) v.parent_positions = (float*)parent.p;
        const strata_status st = strata_decode_ex(data, n, ws.p, exact, &opt, &v, with_q ? (uint16_t*)q.p : nullptr, nullptr);
        const bool fits = vcap >= nv && tcap >= nt && (isz == 4 || nv <= 65536u) && pos.p && idx.p;
        if (!fits) {
          FUZZ_CHECK(st == STRATA_E_OUTPUT && v.vertex_count == nv && v.triangle_count == nt);
          continue;
        }
        FUZZ_CHECK(st == STRATA_OK && v.vertex_count == nv && v.triangle_count == nt);
        FUZZ_CHECK(std::memcmp(pos.p, ref.pos.data(), sizeof(float) * 3 * (size_t)nv) == 0);
        for (size_t i = 3 * (size_t)nv * sizeof(float); i < pos.n; ++i) FUZZ_CHECK(((uint8_t*)pos.p)[i] == 0xA5);
        for (size_t i = 0; i < 3 * (size_t)nt; ++i) {
          uint32_t x;
          if (isz == 2) {
            uint16_t y;
            std::memcpy(&y, (uint8_t*)idx.p + 2 * i, 2);
            x = y;
          } else {
            std::memcpy(&x, (uint8_t*)idx.p + 4 * i, 4);
          }
          FUZZ_CHECK(x == ref.idx[i]);
        }
        for (size_t i = (size_t)isz * 3 * nt; i < idx.n; ++i) FUZZ_CHECK(((uint8_t*)idx.p)[i] == 0xA5);
        if (with_parent && nv) {
          FUZZ_CHECK(std::memcmp(parent.p, ref.parent.data(), sizeof(float) * 3 * (size_t)nv) == 0);
          for (size_t i = 3 * (size_t)nv * sizeof(float); i < parent.n; ++i) FUZZ_CHECK(((uint8_t*)parent.p)[i] == 0xA5);
        }
        if (with_q && nv) {
          FUZZ_CHECK(std::memcmp(q.p, ref.q.data(), 6 * (size_t)nv) == 0);
          for (size_t i = 6 * (size_t)nv; i < q.n; ++i) FUZZ_CHECK(((uint8_t*)q.p)[i] == 0xA5);
        }
      }
    // A null index buffer, and an index size the API does not have.
    Buf pos(sizeof(float) * 3 * (size_t)nv);
    strata_mesh_view v = view(pos.p, nv, nullptr, 4, nt);
    FUZZ_CHECK(strata_decode_ex(data, n, ws.p, exact, &opt, &v, nullptr, nullptr) == STRATA_E_OUTPUT);
    Buf idx(12 * (size_t)nt);
    v = view(pos.p, nv, idx.p, 3, nt);
    FUZZ_CHECK(strata_decode_ex(data, n, ws.p, exact, &opt, &v, nullptr, nullptr) == STRATA_E_ARG);
  }

  // The streaming decoder.
  size_t dexact = 0;
  FUZZ_CHECK(strata_decoder_workspace_size(&h, &dexact) == STRATA_OK && dexact > exact);
  {
    strata_limits lim{h.output_vertex_count, h.triangle_count, h.max_packet_bytes};
    size_t bound = 0;
    FUZZ_CHECK(strata_workspace_bound(&lim, &bound) == STRATA_OK);
    FUZZ_CHECK(bound <= STRATA_WORKSPACE_BOUND(lim.max_vertices, lim.max_triangles, lim.max_packet_bytes));
    // The bound is the range profile's: a zstd stream passes the limits only if it fits.
    if (!(h.flags & STRATA_FLAG_ZSTD)) FUZZ_CHECK(bound >= dexact);
    FUZZ_CHECK(strata_check_limits(&h, &lim) == (bound >= dexact ? STRATA_OK : STRATA_E_LIMIT));
    strata_limits less = lim;
    less.max_triangles -= 1;
    FUZZ_CHECK(strata_check_limits(&h, &less) == STRATA_E_LIMIT);
  }
  const size_t dk = 1 + rng.next() % 64;
  const size_t dsizes[] = {0, 1, 16, (size_t)(rng.next() % dexact), dexact - 16, dexact - 1, dexact, dexact + dk};
  for (size_t s : dsizes) {
    Buf dws(s);
    if (!dws.p) {
      if (s) return 0;
      continue;  // posix_memalign(0) may give null; init refuses null with E_ARG
    }
    strata_decoder* d = nullptr;
    const strata_status st = strata_decoder_init(dws.p, s, &h, &d);
    if (s < dexact) {
      FUZZ_CHECK(st == STRATA_E_WORKSPACE);
      continue;
    }
    FUZZ_CHECK(st == STRATA_OK);
    // Everything, in as many feeds as the packets need, stepping to the end.
    size_t pos = 0;
    strata_status last = STRATA_NEED_INPUT;
    for (uint32_t guard = 0; guard < 4 * h.packet_count + 8; ++guard) {
      size_t used = 0;
      if (pos < n) {
        const strata_status f = strata_decoder_feed(d, data + pos, n - pos, &used);
        if (strata_is_error(f)) { last = f; break; }
        pos += used;
      }
      last = strata_decoder_step(d);
      while (last == STRATA_LEVEL_READY) last = strata_decoder_step(d);
      if (last == STRATA_END || strata_is_error(last) || (last == STRATA_NEED_INPUT && pos >= n)) break;
    }
    strata_progress p;
    strata_decoder_progress(d, &p);
    if (strata_is_error(last) || p.level == STRATA_ALL_LEVELS) continue;
    // Export into short and exact buffers.
    Ref all;
    {
      Buf ows(exact);
      if (!ows.p) return 0;
      all.pos.resize(3 * (size_t)h.output_vertex_count);
      all.idx.resize(3 * (size_t)h.triangle_count);
      strata_mesh_view v = view(all.pos.data(), h.output_vertex_count, all.idx.data(), 4, h.triangle_count);
      const strata_decode_options o{p.level, 1};
      FUZZ_CHECK(strata_decode_ex(data, n, ows.p, exact, &o, &v, nullptr, nullptr) == STRATA_OK);
      all.nv = v.vertex_count;
      all.nt = v.triangle_count;
    }
    Buf pos1(sizeof(float) * 3 * (size_t)(all.nv - 1)), idx1(12 * (size_t)(all.nt - 1));
    Buf posx(sizeof(float) * 3 * (size_t)all.nv), idxx(12 * (size_t)all.nt);
    strata_mesh_view v = view(pos1.p, all.nv - 1, idxx.p, 4, all.nt);
    FUZZ_CHECK(strata_decoder_export(d, &v, nullptr) == STRATA_E_OUTPUT && v.vertex_count == all.nv && v.triangle_count == all.nt);
    v = view(posx.p, all.nv, idx1.p, 4, all.nt - 1);
    FUZZ_CHECK(strata_decoder_export(d, &v, nullptr) == STRATA_E_OUTPUT && v.vertex_count == all.nv && v.triangle_count == all.nt);
    v = view(posx.p, all.nv, idxx.p, 4, all.nt);
    FUZZ_CHECK(strata_decoder_export(d, &v, nullptr) == STRATA_OK && v.vertex_count == all.nv && v.triangle_count == all.nt);
    FUZZ_CHECK(std::memcmp(posx.p, all.pos.data(), posx.n) == 0 && std::memcmp(idxx.p, all.idx.data(), idxx.n) == 0);
  }
  return 0;
}
