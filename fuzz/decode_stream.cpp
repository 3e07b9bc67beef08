// fuzz_decode_stream: the streaming decoder (strata_decoder_init / feed / step / export /
// progress / reset) against the one-shot decoder, on the same bytes. Linked against
// strata_decoder_nocrc, so mutations get past the checksums.
//
// Input: 4 bytes that seed a small PRNG, then the stream. The PRNG draws the chunk sizes fed
// (1 byte to the whole rest, skewed small), how many step calls follow each feed (0 to 3), and
// for each call strata_decoder_step or strata_decoder_step_budget with a work budget of 1 to
// 2^15 units (a level packet then pauses: STRATA_IN_PROGRESS, and the calls go on until the
// packet is done; export in between must say E_STATE).
//
// Invariants checked (abort on violation):
// - a header peek refuses: the one-shot decode refuses too;
// - strata_decoder_init refuses a workspace one byte short (E_WORKSPACE), accepts the exact one;
// - export before level 0 is complete gives E_STATE;
// - progress: level only grows, bytes_consumed is what feed reported, bytes_needed is 0 only
//   once the stream is complete or while a complete packet waits for step;
// - no stall: a feed with input, room and no error takes at least one byte, or a complete
//   packet is waiting and the next step makes progress; the loop is bounded by a few
//   iterations per input byte (a stall aborts);
// - every level reported (LEVEL_READY) is exported with the counts and bytes of the one-shot
//   decode of that level (strata_decode_ex, max_level = that level);
// - the end state matches the one-shot decode of the same bytes:
//     END               <=> the one-shot strict decode succeeds, when every input byte was fed
//                           and the header's stream_bytes is the input size (else the
//                           one-shot refuses with E_CORRUPT: trailing or missing bytes);
//     an error E        =>  the one-shot decode with allow_partial fails with the same E;
//     NEED_INPUT        =>  the one-shot with allow_partial gives the last complete level (the
//                           one the streaming decoder reached), or E_TRUNCATED before level 0
//                           (feed and the one-shot reader judge an incomplete packet's header
//                           with the same code, from its first 6 bytes);
// - errors are sticky: feed (consuming nothing), step, export and progress all return it;
// - reset clears it, and the whole input fed again in one chunk ends in the same state.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fuzz_check.h"
#include "strata/decoder.h"

namespace {

constexpr uint32_t kMaxCount = 1u << 16;  // caller limits: lower than fuzz_decode_oneshot's 2^20, since
                                          // this harness zeroes full-size buffers for every level it compares
constexpr uint32_t kMaxPacket = 1u << 24;

struct Rng {  // xorshift32
  uint32_t s;
  uint32_t next() {
    s ^= s << 13;
    s ^= s >> 17;
    s ^= s << 5;
    return s;
  }
};

struct Mesh {
  strata_status status = STRATA_E_ARG;
  uint32_t level = 0;
  uint64_t bytes_used = 0;
  std::vector<float> pos;
  std::vector<uint32_t> idx;
  std::vector<uint16_t> q;
};

strata_mesh_view view_of(Mesh& m, uint32_t V, uint32_t T) {
  m.pos.assign(3 * (size_t)V, 0.0f);
  m.idx.assign(3 * (size_t)T, 0);
  m.q.assign(3 * (size_t)V, 0);
  strata_mesh_view v;
  std::memset(&v, 0, sizeof v);
  v.positions = m.pos.data();
  v.vertex_capacity = V;
  v.indices = m.idx.data();
  v.index_size = 4;
  v.triangle_capacity = T;
  return v;
}
void trim(Mesh& m, const strata_mesh_view& v) {
  m.pos.resize(3 * (size_t)v.vertex_count);
  m.idx.resize(3 * (size_t)v.triangle_count);
  m.q.resize(3 * (size_t)v.vertex_count);
}

Mesh oneshot(const uint8_t* d, size_t n, void* ws, size_t ws_size, const strata_header& h, uint32_t max_level,
             bool partial) {
  Mesh m;
  strata_mesh_view v = view_of(m, h.output_vertex_count, h.triangle_count);
  strata_decode_options o{max_level, partial ? 1u : 0u};
  strata_decode_result r{};
  m.status = strata_decode_ex(d, n, ws, ws_size, &o, &v, m.q.data(), &r);
  if (m.status == STRATA_OK) {
    trim(m, v);
    m.level = r.level;
    m.bytes_used = r.bytes_used;
  }
  return m;
}

Mesh do_export(strata_decoder* dec, const strata_header& h) {
  Mesh m;
  strata_mesh_view v = view_of(m, h.output_vertex_count, h.triangle_count);
  m.status = strata_decoder_export(dec, &v, m.q.data());
  if (m.status == STRATA_OK) trim(m, v);
  return m;
}

bool same_mesh(const Mesh& a, const Mesh& b) { return a.pos == b.pos && a.idx == b.idx && a.q == b.q; }

struct Run {
  strata_status end = STRATA_E_ARG;   // the last step status
  uint32_t level = STRATA_ALL_LEVELS;  // progress.level at the end
  uint64_t fed = 0;                    // bytes feed accepted
  std::vector<Mesh> levels;            // exported at every LEVEL_READY, in order
  Mesh final_export;                   // export at the end (when a level was reached)
};

// Feeds data[0, n) in chunks drawn from rng (or all at once when rng is null).
Run stream(strata_decoder* dec, const strata_header& h, const uint8_t* data, size_t n, Rng* rng) {
  Run r;
  size_t pos = 0;
  uint32_t last_level = STRATA_ALL_LEVELS;
  strata_status st = STRATA_NEED_INPUT;
  // Each iteration feeds a byte or steps through a staged packet: at most 2 per byte plus a
  // few per packet. Anything beyond that is a stall.
  const uint64_t max_iter = 4 * (uint64_t)n + 4 * (uint64_t)h.packet_count + 16;
  bool done = false, stalled = false;
  for (uint64_t iter = 0; !done; ++iter) {
    FUZZ_CHECK(iter <= max_iter);  // no infinite no-progress loop
    // Feed one chunk.
    if (pos < n) {
      size_t want = n - pos;
      if (rng) {
        const uint32_t x = rng->next();
        const size_t cap = (x & 3) == 0 ? want : (x & 3) == 1 ? 1 + (x >> 8) % 512 : 1 + (x >> 8) % 16;
        if (cap < want) want = cap;
      }
      strata_progress before;
      const strata_status pb = strata_decoder_progress(dec, &before);
      size_t used = 12345;
      const strata_status f = strata_decoder_feed(dec, data + pos, want, &used);
      FUZZ_CHECK(f == STRATA_OK || f == STRATA_END || strata_is_error(f));
      FUZZ_CHECK(used <= want);
      if (strata_is_error(f)) {
        FUZZ_CHECK(f == STRATA_E_CORRUPT || f == pb);  // feed only finds a malformed or oversized packet length
      } else if (f == STRATA_END) {
        FUZZ_CHECK(used == 0 && before.bytes_needed == 0);
      } else if (used == 0) {
        // No room: a complete packet waits for step.
        FUZZ_CHECK(pb == STRATA_OK && before.bytes_needed == 0);
      }
      stalled = used == 0;
      pos += used;
      r.fed += used;
      strata_progress after;
      strata_decoder_progress(dec, &after);
      FUZZ_CHECK(after.bytes_consumed == r.fed);
    }
    // Then a budget of step calls (all of them when the input is exhausted).
    uint32_t budget = rng ? rng->next() % 4 : 1000000;
    if (budget == 0 && stalled) budget = 1;  // a waiting packet gets its step
    for (uint32_t k = 0; k < budget || pos >= n; ++k) {
      const uint32_t x = rng ? rng->next() : 0;
      st = (x & 1) ? strata_decoder_step_budget(dec, 1u << ((x >> 1) % 16)) : strata_decoder_step(dec);
      if (st == STRATA_IN_PROGRESS) {  // a packet half decoded: no level to export, go on
        FUZZ_CHECK(x & 1);
        if ((x >> 8) % 16 == 0) FUZZ_CHECK(do_export(dec, h).status == STRATA_E_STATE);
        strata_progress p;
        FUZZ_CHECK(strata_decoder_progress(dec, &p) == STRATA_OK && p.bytes_needed == 0);
        --k;  // not a call of the budget: the packet is finished first
        continue;
      }
      strata_progress p;
      const strata_status ps = strata_decoder_progress(dec, &p);
      FUZZ_CHECK(ps == (strata_is_error(st) ? st : STRATA_OK));
      FUZZ_CHECK(p.level_count == h.level_count);
      FUZZ_CHECK(last_level == STRATA_ALL_LEVELS || (p.level != STRATA_ALL_LEVELS && p.level >= last_level));
      if (st == STRATA_LEVEL_READY) {
        FUZZ_CHECK(p.level != STRATA_ALL_LEVELS && p.level < h.level_count);
        // No level skipped; the finest one again after each normals packet (header bit 20).
        const bool again = (h.flags & STRATA_FLAG_NORMAL_PARTS) && last_level + 1 == h.level_count && p.level == last_level;
        FUZZ_CHECK(again || p.level == (last_level == STRATA_ALL_LEVELS ? 0 : last_level + 1));
        last_level = p.level;
        Mesh m = do_export(dec, h);
        FUZZ_CHECK(m.status == STRATA_OK);
        m.level = p.level;
        m.bytes_used = p.bytes_consumed;  // (the packet that completed the level ends here)
        r.levels.push_back(std::move(m));
        continue;
      }
      if (p.level == STRATA_ALL_LEVELS && !strata_is_error(st)) {
        Mesh m = do_export(dec, h);
        FUZZ_CHECK(m.status == STRATA_E_STATE);  // nothing to export before level 0
      }
      if (st == STRATA_NEED_INPUT) {
        FUZZ_CHECK(p.bytes_needed > 0);
        if (pos >= n) done = true;  // the input is exhausted
        break;
      }
      FUZZ_CHECK(st == STRATA_END || strata_is_error(st));
      if (st == STRATA_END) FUZZ_CHECK(p.bytes_needed == 0 && p.level + 1 == h.level_count);
      done = true;
      break;
    }
  }
  strata_progress p;
  strata_decoder_progress(dec, &p);
  r.end = st;
  r.level = p.level;
  if (!strata_is_error(st) && r.level != STRATA_ALL_LEVELS) r.final_export = do_export(dec, h);
  return r;
}

struct Freer {
  void* p;
  ~Freer() { std::free(p); }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* input, size_t input_size) {
  if (input_size < 4) return 0;
  Rng rng{(uint32_t)input[0] | (uint32_t)input[1] << 8 | (uint32_t)input[2] << 16 | (uint32_t)input[3] << 24};
  if (rng.s == 0) rng.s = 0x9E3779B9u;
  const size_t n = input_size - 4;
  // The stream in an exact-size copy, so a read past its end trips ASan.
  Freer copy{std::malloc(n ? n : 1)};
  if (!copy.p) return 0;
  std::memcpy(copy.p, input + 4, n);
  const uint8_t* data = (const uint8_t*)copy.p;

  strata_header h;
  size_t need = 0;
  const strata_status ps = strata_peek_header(data, n, &h, &need);
  if (ps != STRATA_OK) {
    float p[9];
    uint32_t t[3];
    alignas(16) unsigned char ws[64];
    strata_mesh_view v;
    std::memset(&v, 0, sizeof v);
    v.positions = p;
    v.vertex_capacity = 3;
    v.indices = t;
    v.index_size = 4;
    v.triangle_capacity = 1;
    FUZZ_CHECK(strata_is_error(strata_decode(data, n, ws, sizeof ws, &v)));
    return 0;
  }
  if (h.vertex_count > kMaxCount || h.triangle_count > kMaxCount || h.max_packet_bytes > kMaxPacket) return 0;

  size_t one_ws = 0, dec_ws = 0;
  FUZZ_CHECK(strata_workspace_size(&h, &one_ws) == STRATA_OK);
  FUZZ_CHECK(strata_decoder_workspace_size(&h, &dec_ws) == STRATA_OK);
  FUZZ_CHECK(dec_ws > one_ws);
  void* wsp = nullptr;
  if (posix_memalign(&wsp, STRATA_WORKSPACE_ALIGN, dec_ws) != 0) return 0;
  Freer ws{wsp};
  void* owsp = nullptr;
  if (posix_memalign(&owsp, STRATA_WORKSPACE_ALIGN, one_ws) != 0) return 0;
  Freer ows{owsp};

  strata_decoder* dec = nullptr;
  FUZZ_CHECK(strata_decoder_init(ws.p, dec_ws - 1, &h, &dec) == STRATA_E_WORKSPACE && dec == nullptr);
  FUZZ_CHECK(strata_decoder_init(ws.p, dec_ws, &h, &dec) == STRATA_OK && dec != nullptr);
  {
    strata_progress p;
    FUZZ_CHECK(strata_decoder_progress(dec, &p) == STRATA_OK);
    FUZZ_CHECK(p.level == STRATA_ALL_LEVELS && p.bytes_consumed == 0 && p.bytes_needed == 7);  // the header's length is its byte 6
  }

  const Run r = stream(dec, h, data, n, &rng);

  // Every level the streaming decoder reported is the one-shot decode of that level, from the
  // bytes it had then (with normals packets, header bit 20, the finest level is reported after
  // each: a later one may be corrupt).
  for (const Mesh& m : r.levels) {
    const Mesh ref = oneshot(data, (size_t)m.bytes_used, ows.p, one_ws, h, m.level, true);
    FUZZ_CHECK(ref.status == STRATA_OK && ref.level == m.level && ref.bytes_used == m.bytes_used);
    FUZZ_CHECK(same_mesh(ref, m));
  }
  if (r.level != STRATA_ALL_LEVELS && !strata_is_error(r.end)) {
    FUZZ_CHECK(!r.levels.empty() && r.levels.back().level == r.level);
    FUZZ_CHECK(r.final_export.status == STRATA_OK && same_mesh(r.final_export, r.levels.back()));
  }

  const Mesh strict = oneshot(data, n, ows.p, one_ws, h, STRATA_ALL_LEVELS, false);
  const Mesh partial = oneshot(data, n, ows.p, one_ws, h, STRATA_ALL_LEVELS, true);
  if (r.end == STRATA_END) {
    FUZZ_CHECK(r.level + 1 == h.level_count);
    FUZZ_CHECK(partial.status == STRATA_OK && partial.level == r.level && same_mesh(partial, r.final_export));
    if (r.fed == n && n == h.stream_bytes) {
      FUZZ_CHECK(strict.status == STRATA_OK && same_mesh(strict, r.final_export));
    } else {
      FUZZ_CHECK(strict.status == STRATA_E_CORRUPT);  // trailing bytes, or packets short of stream_bytes
    }
  } else if (strata_is_error(r.end)) {
    FUZZ_CHECK(partial.status == r.end);
    FUZZ_CHECK(strict.status == r.end);
  } else {
    FUZZ_CHECK(r.end == STRATA_NEED_INPUT && r.fed == n);
    FUZZ_CHECK(strata_is_error(strict.status));
    if (partial.status == STRATA_OK) {
      FUZZ_CHECK(r.level != STRATA_ALL_LEVELS && partial.level == r.level);
      FUZZ_CHECK(same_mesh(partial, r.final_export));
      FUZZ_CHECK(strict.status == STRATA_E_TRUNCATED);
    } else if (partial.status == STRATA_E_TRUNCATED) {
      FUZZ_CHECK(r.level == STRATA_ALL_LEVELS);  // the base mesh is incomplete
    } else {
      // Nothing else: an incomplete packet whose header feed accepted is truncated for the
      // one-shot reader too (packet_header_parse decides for both).
      FUZZ_CHECK(false);
    }
  }

  if (strata_is_error(r.end)) {
    // Sticky until reset.
    size_t used = 99;
    FUZZ_CHECK(strata_decoder_feed(dec, data, n, &used) == r.end && used == 0);
    FUZZ_CHECK(strata_decoder_step(dec) == r.end);
    Mesh m = do_export(dec, h);
    FUZZ_CHECK(m.status == r.end);
    strata_progress p;
    FUZZ_CHECK(strata_decoder_progress(dec, &p) == r.end);
  }
  if (strata_is_error(r.end) || (rng.next() & 3) == 0) {
    // Reset, then everything at once: the same end.
    FUZZ_CHECK(strata_decoder_reset(dec) == STRATA_OK);
    strata_progress p;
    FUZZ_CHECK(strata_decoder_progress(dec, &p) == STRATA_OK && p.bytes_consumed == 0);
    const Run again = stream(dec, h, data, n, nullptr);
    FUZZ_CHECK(again.end == r.end && again.level == r.level && again.levels.size() == r.levels.size());
    if (!strata_is_error(again.end) && again.level != STRATA_ALL_LEVELS)
      FUZZ_CHECK(same_mesh(again.final_export, r.final_export));
  }
  return 0;
}
