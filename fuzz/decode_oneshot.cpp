// fuzz_decode_oneshot (and fuzz_decode_oneshot_nocrc, the same source linked against a
// decoder built with STRATA_FUZZING_SKIP_CRC): arbitrary bytes through the C API as an
// engine would call it.
//
//   strata_peek_header -> caller limits (V, T <= 2^20) -> strata_workspace_size ->
//   malloc exactly that -> strata_decode into output buffers of exactly V*3 floats and
//   T*3 uint32, so ASan sees any overrun of the workspace or of the outputs.
//
// Invariants checked (abort on violation):
// - a header strata_peek_header refuses is refused by strata_decode too;
// - a workspace one byte short gives STRATA_E_WORKSPACE;
// - on success: the decoded counts are the header's, every index < V, no repeated index in
//   a triangle, positions finite and equal to min + q * step with q on the grid; a second
//   decode (quantized variant, 16-bit indices when V <= 65536) gives the same mesh; an
//   output one vertex or one triangle short gives STRATA_E_OUTPUT with the needed counts;
// - levels (strata_decode_ex): level 0 has the header's base counts; a level chosen from the
//   input decodes with the same checks; the stream cut one byte short, with allow_partial,
//   gives exactly the mesh of the level it reports (decoded from the full stream), or an
//   error. The cut stream is copied into an exact-size buffer, so reading past it trips ASan.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fuzz_check.h"
#include "strata/decoder.h"

namespace {

constexpr uint32_t kMaxCount = 1u << 20;  // the caller's limits: bounded memory per input

struct Freer {
  void* p;
  ~Freer() { std::free(p); }
};

strata_mesh_view view(float* pos, uint32_t vcap, void* idx, uint32_t isz, uint32_t tcap) {
  strata_mesh_view v;
  std::memset(&v, 0, sizeof v);
  v.positions = pos;
  v.vertex_capacity = vcap;
  v.indices = idx;
  v.index_size = isz;
  v.triangle_capacity = tcap;
  return v;
}

// The checks every decoded mesh must pass.
void check_mesh(const strata_header& h, const float* pos, const uint32_t* idx, uint32_t nv, uint32_t nt) {
  for (size_t i = 0; i < 3 * (size_t)nt; i += 3) {
    const uint32_t a = idx[i], b = idx[i + 1], c = idx[i + 2];
    FUZZ_CHECK(a < nv && b < nv && c < nv);
    FUZZ_CHECK(a != b && b != c && a != c);  // the format holds no degenerate triangle
  }
  (void)h;
  for (size_t i = 0; i < 3 * (size_t)nv; ++i) FUZZ_CHECK(std::isfinite(pos[i]));
}

struct Level {
  strata_status status;
  strata_decode_result res;
  std::vector<float> pos;
  std::vector<uint32_t> idx;
};

// strata_decode_ex: ask for the counts with an empty output, then decode into exact buffers.
Level decode_level(const uint8_t* data, size_t size, void* ws, size_t ws_size, uint32_t max_level, bool partial) {
  Level l;
  std::memset(&l.res, 0, sizeof l.res);
  strata_decode_options opt;
  opt.max_level = max_level;
  opt.allow_partial = partial;
  float dummy_pos[3];
  uint32_t dummy_idx[3];
  strata_mesh_view v = view(dummy_pos, 0, dummy_idx, 4, 0);
  l.status = strata_decode_ex(data, size, ws, ws_size, &opt, &v, nullptr, &l.res);
  if (l.status != STRATA_E_OUTPUT) {
    FUZZ_CHECK(strata_is_error(l.status));  // an empty output cannot hold a mesh
    return l;
  }
  FUZZ_CHECK(v.vertex_count >= 3 && v.triangle_count >= 1);
  l.pos.resize(3 * (size_t)v.vertex_count);
  l.idx.resize(3 * (size_t)v.triangle_count);
  strata_mesh_view w = view(l.pos.data(), v.vertex_count, l.idx.data(), 4, v.triangle_count);
  l.status = strata_decode_ex(data, size, ws, ws_size, &opt, &w, nullptr, &l.res);
  FUZZ_CHECK(l.status == STRATA_OK);  // the same call, with the room it asked for
  FUZZ_CHECK(w.vertex_count == v.vertex_count && w.triangle_count == v.triangle_count);
  return l;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  strata_header h;
  size_t need = 12345;
  const strata_status ps = strata_peek_header(data, size, &h, &need);
  if (ps != STRATA_OK) {
    FUZZ_CHECK(strata_is_error(ps) || ps == STRATA_NEED_INPUT);
    // NEED_INPUT: below 7 bytes (need 7), or below the header's length, its byte 6.
    if (ps == STRATA_NEED_INPUT)
      FUZZ_CHECK(size < 7 ? need == 7 : (size < data[6] && need == data[6] && data[6] <= STRATA_HEADER_BYTES));
    // strata_decode must refuse it too.
    float p[9];
    uint32_t t[3];
    alignas(16) unsigned char ws[64];
    strata_mesh_view v = view(p, 3, t, 4, 1);
    FUZZ_CHECK(strata_is_error(strata_decode(data, size, ws, sizeof ws, &v)));
    return 0;
  }
  // Output vertices: with seams one per wedge (>= the stream's vertices).
  FUZZ_CHECK(h.output_vertex_count >= h.vertex_count);
  FUZZ_CHECK((h.flags & STRATA_FLAG_WEDGES) || h.output_vertex_count == h.vertex_count);
  const uint32_t V = h.output_vertex_count, T = h.triangle_count;
  FUZZ_CHECK(V >= 3 && T >= 1 && (uint64_t)V <= 3ull * T && h.level_count >= 1);
  FUZZ_CHECK(h.base_vertex_count <= V && h.base_triangle_count <= T);
  if (V > kMaxCount || T > kMaxCount) return 0;  // the caller-limits role

  size_t ws_size = 0;
  FUZZ_CHECK(strata_workspace_size(&h, &ws_size) == STRATA_OK);
  FUZZ_CHECK(ws_size > 0);
  Freer ws{std::malloc(ws_size)};
  Freer pos_mem{std::malloc(sizeof(float) * 3 * (size_t)V)};
  Freer idx_mem{std::malloc(sizeof(uint32_t) * 3 * (size_t)T)};
  if (!ws.p || !pos_mem.p || !idx_mem.p) return 0;
  float* const pos = (float*)pos_mem.p;
  uint32_t* const idx = (uint32_t*)idx_mem.p;
  if (((uintptr_t)ws.p & (STRATA_WORKSPACE_ALIGN - 1)) != 0) {
    // malloc gives 16-byte alignment on the hosts we fuzz on; if it did not, the decoder
    // must say so rather than use the buffer.
    strata_mesh_view v = view(pos, V, idx, 4, T);
    FUZZ_CHECK(strata_decode(data, size, ws.p, ws_size, &v) == STRATA_E_WORKSPACE);
    return 0;
  }
  {
    strata_mesh_view v = view(pos, V, idx, 4, T);
    FUZZ_CHECK(strata_decode(data, size, ws.p, ws_size - 1, &v) == STRATA_E_WORKSPACE);
  }

  strata_mesh_view out = view(pos, V, idx, 4, T);
  const strata_status s = strata_decode(data, size, ws.p, ws_size, &out);
  if (s != STRATA_OK) {
    FUZZ_CHECK(strata_is_error(s));
    FUZZ_CHECK(s != STRATA_E_WORKSPACE && s != STRATA_E_OUTPUT && s != STRATA_E_ARG);
    return 0;
  }
  FUZZ_CHECK(out.vertex_count == V && out.triangle_count == T);
  FUZZ_CHECK(size == h.stream_bytes);
  check_mesh(h, pos, idx, V, T);

  // With attributes: a decode that exports them and their geomorph parents, in exact-size
  // buffers. Colors lie in [0, 1], normals and parent normals are unit vectors, uvs are
  // finite; the mesh is the same. A parent buffer without its value buffer is E_OUTPUT.
  if (h.flags & (STRATA_FLAG_COLORS | STRATA_FLAG_NORMALS | STRATA_FLAG_UVS)) {
    const size_t cc = (h.flags & STRATA_FLAG_COLOR_ALPHA) ? 4 : 3;
    const bool hc = (h.flags & STRATA_FLAG_COLORS) != 0, hn = (h.flags & STRATA_FLAG_NORMALS) != 0,
               hu = (h.flags & STRATA_FLAG_UVS) != 0;
    std::vector<float> pos3(3 * (size_t)V), col(hc ? cc * V : 0), pcol(col.size()), nor(hn ? 3 * (size_t)V : 0),
        pnor(nor.size()), uv(hu ? 2 * (size_t)V : 0), puv(uv.size()), ppos(3 * (size_t)V);
    std::vector<uint32_t> idx3(3 * (size_t)T);
    strata_mesh_view a = view(pos3.data(), V, idx3.data(), 4, T);
    a.parent_positions = ppos.data();
    if (hc) a.colors = col.data(), a.parent_colors = pcol.data();
    if (hn) a.normals = nor.data(), a.parent_normals = pnor.data();
    if (hu) a.uvs = uv.data(), a.parent_uvs = puv.data();
    FUZZ_CHECK(strata_decode(data, size, ws.p, ws_size, &a) == STRATA_OK);
    FUZZ_CHECK(std::memcmp(pos, pos3.data(), sizeof(float) * 3 * (size_t)V) == 0);
    for (size_t i = 0; i < col.size(); ++i) FUZZ_CHECK(col[i] >= 0.0f && col[i] <= 1.0f && pcol[i] >= 0.0f && pcol[i] <= 1.0f);
    for (size_t v = 0; v < nor.size() / 3; ++v)
      for (const float* n : {&nor[3 * v], &pnor[3 * v]}) {
        const double l2 = (double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2];
        FUZZ_CHECK(l2 > 0.999 && l2 < 1.001);
      }
    for (size_t i = 0; i < uv.size(); ++i) FUZZ_CHECK(std::isfinite(uv[i]) && std::isfinite(puv[i]));
    strata_mesh_view b = view(pos3.data(), V, idx3.data(), 4, T);
    float* only = hc ? pcol.data() : hn ? pnor.data() : puv.data();
    (hc ? b.parent_colors : hn ? b.parent_normals : b.parent_uvs) = only;
    FUZZ_CHECK(strata_decode(data, size, ws.p, ws_size, &b) == STRATA_E_OUTPUT);
  }

  // Second decode: quantized positions out, 16-bit indices when they fit. Same mesh.
  {
    const bool small = V <= 65536u;
    const uint32_t isz = small ? 2 : 4;
    std::vector<float> pos2(3 * (size_t)V);
    std::vector<uint8_t> idx2((size_t)isz * 3 * T);
    std::vector<uint16_t> q(3 * (size_t)V);
    strata_mesh_view out2 = view(pos2.data(), V, idx2.data(), isz, T);
    FUZZ_CHECK(strata_decode_quantized(data, size, ws.p, ws_size, &out2, q.data()) == STRATA_OK);
    FUZZ_CHECK(out2.vertex_count == V && out2.triangle_count == T);
    FUZZ_CHECK(std::memcmp(pos, pos2.data(), sizeof(float) * 3 * (size_t)V) == 0);
    for (size_t i = 0; i < 3 * (size_t)T; ++i) {
      uint32_t x;
      if (small) {
        uint16_t y;
        std::memcpy(&y, &idx2[2 * i], 2);
        x = y;
      } else {
        std::memcpy(&x, &idx2[4 * i], 4);
      }
      FUZZ_CHECK(x == idx[i]);
    }
    const uint32_t maxq = (1u << h.position_bits) - 1;
    for (size_t v = 0; v < V; ++v)
      for (int k = 0; k < 3; ++k) {
        FUZZ_CHECK(q[3 * v + k] <= maxq);
        // The float evaluation of min + q * step, up to its two roundings.
        const double mn = h.position_min[k], off = (double)q[3 * v + k] * (double)h.position_step;
        FUZZ_CHECK(std::fabs((double)pos[3 * v + k] - (mn + off)) <= 1e-6 * (std::fabs(mn) + off) + 4e-45);
      }
  }

  // Outputs one short: refused, with the needed counts.
  {
    strata_mesh_view v = view(pos, V - 1, idx, 4, T);
    FUZZ_CHECK(strata_decode(data, size, ws.p, ws_size, &v) == STRATA_E_OUTPUT);
    FUZZ_CHECK(v.vertex_count == V && v.triangle_count == T);
    v = view(pos, V, idx, 4, T - 1);
    FUZZ_CHECK(strata_decode(data, size, ws.p, ws_size, &v) == STRATA_E_OUTPUT);
    FUZZ_CHECK(v.vertex_count == V && v.triangle_count == T);
  }

  // Levels.
  const Level base = decode_level(data, size, ws.p, ws_size, 0, false);
  FUZZ_CHECK(base.status == STRATA_OK && base.res.level == 0 && base.res.level_count == h.level_count);
  FUZZ_CHECK((h.flags & STRATA_FLAG_WEDGES) ? base.pos.size() >= 3 * (size_t)h.base_vertex_count
                                            : base.pos.size() == 3 * (size_t)h.base_vertex_count);
  FUZZ_CHECK(base.idx.size() == 3 * (size_t)h.base_triangle_count);
  FUZZ_CHECK(base.res.bytes_used <= size && (h.level_count > 1 || base.res.bytes_used == size));
  check_mesh(h, base.pos.data(), base.idx.data(), (uint32_t)(base.pos.size() / 3), h.base_triangle_count);

  const uint32_t pick = data[size / 2] % h.level_count;
  const Level mid = decode_level(data, size, ws.p, ws_size, pick, false);
  FUZZ_CHECK(mid.status == STRATA_OK && mid.res.level == pick && mid.res.bytes_used <= size);
  FUZZ_CHECK(mid.res.bytes_used >= base.res.bytes_used);
  check_mesh(h, mid.pos.data(), mid.idx.data(), (uint32_t)(mid.pos.size() / 3), (uint32_t)(mid.idx.size() / 3));
  if (pick + 1 == h.level_count) {
    FUZZ_CHECK(mid.res.bytes_used == size && mid.pos.size() == 3 * (size_t)V && mid.idx.size() == 3 * (size_t)T);
    FUZZ_CHECK(std::memcmp(mid.pos.data(), pos, sizeof(float) * 3 * (size_t)V) == 0);
    FUZZ_CHECK(std::memcmp(mid.idx.data(), idx, sizeof(uint32_t) * 3 * (size_t)T) == 0);
  }

  // The stream cut one byte short, in an exact-size copy: a partial decode gives a whole level.
  {
    Freer cut{std::malloc(size - 1)};
    if (!cut.p) return 0;
    std::memcpy(cut.p, data, size - 1);
    const Level part = decode_level((const uint8_t*)cut.p, size - 1, ws.p, ws_size, STRATA_ALL_LEVELS, true);
    if (part.status == STRATA_OK) {
      // (With normals packets, header bit 20, the finest level comes before its last one.)
      const bool finest = part.res.level + 1 == h.level_count;
      FUZZ_CHECK((!finest || (h.flags & STRATA_FLAG_NORMAL_PARTS)) && part.res.bytes_used <= size - 1);
      check_mesh(h, part.pos.data(), part.idx.data(), (uint32_t)(part.pos.size() / 3), (uint32_t)(part.idx.size() / 3));
      const Level ref = decode_level(data, size, ws.p, ws_size, part.res.level, false);
      FUZZ_CHECK(ref.status == STRATA_OK && ref.res.level == part.res.level &&
                 (finest ? ref.res.bytes_used > part.res.bytes_used : ref.res.bytes_used == part.res.bytes_used));
      FUZZ_CHECK(ref.pos == part.pos && ref.idx == part.idx);
    } else {
      FUZZ_CHECK(strata_is_error(part.status));
    }
  }
  return 0;
}
