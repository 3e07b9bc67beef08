// Robustness sweeps over real streams: every prefix (in exact-size buffers) gives the levels
// its packets complete, every single-bit flip and thousands of random corruptions give a
// clean status or an untouched coarser level (the checksums let no corrupted packet through,
// one-shot or streaming), and every status code of common.h is reached by some input.
// (test_codec.cpp has the strict prefix, bit-flip and resealed-corruption sweeps.)
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>

#include "checksum.h"
#include "decode_util.hpp"
#include "format.h"
#include "meshgen.hpp"
#include "strata/decoder.h"
#include "strata/encoder.hpp"

namespace {

using testutil::AlignedBuf;
using testutil::decode;
using testutil::Decoded;

struct Stream {
  std::string name;
  std::vector<uint8_t> bytes;
  std::vector<strata_level_info> levels;
  std::vector<Decoded> level_decodes;  // the intact stream decoded to each level
};

Stream make(const std::string& name, const strata::Mesh& m, int bits = 12) {
  Stream s;
  s.name = name;
  strata::EncodeOptions o;
  o.position_bits = bits;
  s.bytes = strata::encode(m, o);
  strata_header h;
  size_t need = 0;
  REQUIRE(strata_peek_header(s.bytes.data(), s.bytes.size(), &h, &need) == STRATA_OK);
  s.levels.resize(h.level_count);
  uint32_t n = 0;
  REQUIRE(strata_stream_levels(s.bytes.data(), s.bytes.size(), s.levels.data(), h.level_count, &n) == STRATA_OK);
  REQUIRE(n == h.level_count);
  for (uint32_t k = 0; k < n; ++k) {
    s.level_decodes.push_back(decode(s.bytes, s.bytes.size(), k));
    REQUIRE(s.level_decodes.back().status == STRATA_OK);
  }
  return s;
}

std::vector<Stream> small_streams() {
  std::vector<Stream> v;
  v.push_back(make("one triangle", meshgen::one_triangle()));
  v.push_back(make("sphere 6x8", meshgen::sphere(6, 8), 10));
  v.push_back(make("fins", meshgen::fins()));
  v.push_back(make("moebius", meshgen::moebius(), 16));
  v.push_back(make("grid with a hole", meshgen::grid_with_holes(8, {{4, 4}}), 8));
  {
    strata::Mesh m = meshgen::sphere(5, 7);
    v.push_back(make("sphere 5x7 with colors, normals, uvs", meshgen::with_attributes(m, true, true, true, true), 10));
  }
  return v;
}

// The first level whose bytes include offset x (level_count when x lies past the last).
uint32_t level_of_offset(const Stream& s, size_t x) {
  uint32_t k = 0;
  while (k < s.levels.size() && s.levels[k].end_offset <= x) ++k;
  return k;
}

// A decode with allow_partial must be an error or an intact level below `bad` (the first level
// holding a changed byte).
void check_partial(const Stream& s, const Decoded& d, uint32_t bad) {
  if (strata_is_error(d.status)) return;
  REQUIRE(d.status == STRATA_OK);
  REQUIRE(d.res.level < bad);
  const Decoded& ref = s.level_decodes[d.res.level];
  CHECK(d.res.bytes_used == ref.res.bytes_used);
  testutil::same_decode(d, ref);
}

// strata_decode alone, with a workspace that fits any of these small streams.
strata_status strict_decode_status(const std::vector<uint8_t>& f) {
  AlignedBuf ws(1u << 20);
  std::vector<float> pos(3 * 4096);
  std::vector<uint32_t> idx(3 * 4096);
  strata_mesh_view v{};
  v.positions = pos.data();
  v.vertex_capacity = 4096;
  v.indices = idx.data();
  v.index_size = 4;
  v.triangle_capacity = 4096;
  return strata_decode(f.data(), f.size(), ws.p, 1u << 20, &v);
}

// Streams data through the streaming decoder in chunks of `chunk` bytes. Returns the levels
// it reported (each exported and compared with the intact stream's), and the end status.
strata_status stream_levels(const Stream& s, const std::vector<uint8_t>& data, size_t chunk, uint32_t* reached) {
  *reached = 0;
  strata_header h;
  size_t need = 0, ws = 0;
  strata_status st = strata_peek_header(data.data(), data.size(), &h, &need);
  if (st != STRATA_OK) return st;
  if (strata_decoder_workspace_size(&h, &ws) != STRATA_OK) return STRATA_E_LIMIT;
  AlignedBuf mem(ws);
  strata_decoder* d = nullptr;
  st = strata_decoder_init(mem.p, ws, &h, &d);
  if (st != STRATA_OK) return st;
  std::vector<float> pos(3 * (size_t)h.vertex_count);
  std::vector<uint32_t> idx(3 * (size_t)h.triangle_count);
  size_t at = 0;
  for (size_t guard = 0; guard < 4 * data.size() + 1000; ++guard) {
    st = strata_decoder_step(d);
    if (st == STRATA_LEVEL_READY) {
      REQUIRE(*reached < s.levels.size());
      strata_mesh_view v{};
      v.positions = pos.data();
      v.vertex_capacity = h.vertex_count;
      v.indices = idx.data();
      v.index_size = 4;
      v.triangle_capacity = h.triangle_count;
      REQUIRE(strata_decoder_export(d, &v, nullptr) == STRATA_OK);
      const Decoded& ref = s.level_decodes[*reached];
      REQUIRE(v.triangle_count * 3 == ref.indices.size());
      CHECK(std::equal(ref.indices.begin(), ref.indices.end(), idx.begin()));
      CHECK(std::equal(ref.positions.begin(), ref.positions.end(), pos.begin()));
      ++*reached;
      continue;
    }
    if (st != STRATA_NEED_INPUT || at >= data.size()) return st;
    size_t used = 0;
    st = strata_decoder_feed(d, data.data() + at, std::min(chunk, data.size() - at), &used);
    if (strata_is_error(st)) return st;
    at += used;
  }
  FAIL("the streaming decoder made no progress");
  return STRATA_E_STATE;
}

}  // namespace

TEST_CASE("every prefix, in an exact-size buffer, gives the levels its packets complete", "[robustness]") {
  for (const Stream& s : small_streams()) {
    INFO(s.name << ", " << s.bytes.size() << " bytes, " << s.levels.size() << " levels");
    for (size_t n = 0; n < s.bytes.size(); ++n) {
      INFO("prefix " << n);
      std::vector<uint8_t> cut(s.bytes.begin(), s.bytes.begin() + n);  // allocates exactly n bytes
      const Decoded strict = decode(cut);
      if (n < s.bytes[6]) {  // byte 6: the header's length
        CHECK(strict.status == STRATA_NEED_INPUT);  // from strata_peek_header
        continue;
      }
      CHECK(strict.status == STRATA_E_TRUNCATED);
      const Decoded part = decode(cut, n, STRATA_ALL_LEVELS, true);
      const uint32_t complete = level_of_offset(s, n);  // levels 0 .. complete-1 lie in the prefix
      if (complete == 0) {
        CHECK(part.status == STRATA_E_TRUNCATED);
      } else {
        REQUIRE(part.status == STRATA_OK);
        CHECK(part.res.level == complete - 1);
        check_partial(s, part, complete);
      }
    }
  }
}

TEST_CASE("every single-bit flip is refused or gives an intact coarser level", "[robustness]") {
  for (const Stream& s : small_streams()) {
    if (s.bytes.size() > 2000) continue;  // keep the sweep to the small ones
    INFO(s.name << ", " << s.bytes.size() << " bytes");
    for (size_t i = 0; i < s.bytes.size(); ++i)
      for (int b = 0; b < 8; ++b) {
        INFO("byte " << i << " bit " << b);
        std::vector<uint8_t> f = s.bytes;
        f[i] ^= (uint8_t)(1u << b);
        const uint32_t bad = level_of_offset(s, i);
        const Decoded strict = decode(f);
        if (i == 6 && strict.status == STRATA_NEED_INPUT) {
          // The header's length byte, flipped past the end of this small stream: the header
          // asks for bytes that never come (strata_decode alone says E_TRUNCATED).
          CHECK(f[6] > f.size());
          CHECK(strict_decode_status(f) == STRATA_E_TRUNCATED);
          continue;
        }
        CHECK(strata_is_error(strict.status));  // strict: every byte is covered by a CRC
        check_partial(s, decode(f, f.size(), STRATA_ALL_LEVELS, true), bad);
        uint32_t reached = 0;
        const strata_status st = stream_levels(s, f, 64, &reached);
        CHECK(reached <= bad);  // no level holding the flipped bit is reported
        CHECK(st != STRATA_END);
      }
  }
}

TEST_CASE("random corruptions with checksums on never pass a corrupted packet", "[robustness]") {
  strata::Mesh m;
  meshgen::append(m, meshgen::genus3());
  meshgen::append(m, meshgen::sphere(12, 16), 10, 0, 0);
  meshgen::append(m, meshgen::fins(), 0, 10, 0);
  const Stream s = make("genus 3 + sphere + fins", m);
  REQUIRE(s.levels.size() >= 3);
  std::mt19937 rng(11);
  std::map<strata_status, int> statuses;
  int coarser = 0;
  for (int iter = 0; iter < 2000; ++iter) {
    std::vector<uint8_t> f = s.bytes;
    const int changes = 1 + (int)(rng() % 6);
    for (int k = 0; k < changes; ++k) {
      const size_t i = rng() % f.size();
      switch (rng() % 3) {
        case 0: f[i] ^= (uint8_t)(1u << (rng() % 8)); break;
        case 1: f[i] = (uint8_t)rng(); break;
        default: f[i] = (uint8_t)(f[i] + 1); break;
      }
    }
    // The first byte that differs in the end (a later change may put an earlier one back).
    size_t first = 0;
    while (first < f.size() && f[first] == s.bytes[first]) ++first;
    if (first == f.size()) continue;  // nothing changed
    INFO("iteration " << iter << ", first changed byte " << first);
    const uint32_t bad = level_of_offset(s, first);
    const Decoded strict = decode(f);
    CHECK(strata_is_error(strict.status));
    ++statuses[strict.status];
    const Decoded part = decode(f, f.size(), STRATA_ALL_LEVELS, true);
    check_partial(s, part, bad);
    coarser += part.status == STRATA_OK;
    uint32_t reached = 0;
    const strata_status st = stream_levels(s, f, 1 + rng() % 700, &reached);
    CHECK(reached <= bad);
    CHECK(st != STRATA_END);
  }
  for (const auto& kv : statuses) UNSCOPED_INFO(strata_status_name(kv.first) << ": " << kv.second);
  UNSCOPED_INFO(coarser << " partial decodes gave an intact coarser level");
  CHECK(statuses.count(STRATA_E_CHECKSUM) == 1);  // the checksums did the catching
}

TEST_CASE("the library says its version, the headers' one", "[robustness]") {
  CHECK(strata_version_number() == STRATA_VERSION_NUMBER);
  CHECK(STRATA_VERSION_NUMBER == STRATA_VERSION_MAJOR * 10000 + STRATA_VERSION_MINOR * 100 + STRATA_VERSION_PATCH);
  CHECK(STRATA_VERSION_MINOR < 100);
  CHECK(STRATA_VERSION_PATCH < 100);
}

TEST_CASE("every status code is reached by some input", "[robustness]") {
  const Stream s = make("sphere 6x8", meshgen::sphere(6, 8));
  const std::vector<uint8_t>& b = s.bytes;
  strata_header h;
  size_t need = 0, ws = 0;
  REQUIRE(strata_peek_header(b.data(), b.size(), &h, &need) == STRATA_OK);
  REQUIRE(strata_workspace_size(&h, &ws) == STRATA_OK);
  std::map<int, std::string> reached;  // status -> the input that gave it
  auto got = [&](strata_status st, const char* what) {
    if (!reached.count((int)st)) reached[(int)st] = what;
  };
  // A header with its CRC recomputed after an edit.
  auto resealed = [&](size_t at, uint8_t value) {
    std::vector<uint8_t> f = b;
    f[at] = value;
    const size_t crc_at = f[6] - 4u;  // byte 6: the header's length, CRC included
    strata::store_le32(&f[crc_at], strata::crc32c(f.data(), crc_at));
    return f;
  };

  got(decode(b).status, "the intact stream");
  got(strata_peek_header(b.data(), 10, &h, &need), "strata_peek_header on 10 bytes");
  got(strata_decode(nullptr, 0, nullptr, 0, nullptr), "strata_decode with null pointers");
  {
    std::vector<uint8_t> f = b;
    f[0] = 'X';
    got(decode(f).status, "magic 'XTRA'");
  }
  got(decode(resealed(4, 9)).status, "major version 9");
  {
    // A flag no version has (bit 22), in a header written with the format's own writer.
    strata::Header hh;
    REQUIRE(strata::header_read(b.data(), b.size(), &hh) == STRATA_OK);
    hh.flags |= 4194304;
    std::vector<uint8_t> f(strata::kMaxHeaderBytes);
    for (int pass = 0; pass < 2; ++pass) {  // the flags' LEB128 may grow: stream_bytes follows
      f.resize(strata::kMaxHeaderBytes);
      const size_t n = strata::header_write(hh, f.data());
      f.resize(n);
      hh.stream_bytes = n + (b.size() - b[6]);
    }
    f.insert(f.end(), b.begin() + b[6], b.end());
    got(decode(f).status, "header flag bit 22, a feature this version lacks");
  }
  {
    std::vector<uint8_t> f = b;
    f.push_back(0);
    got(decode(f).status, "a trailing byte");
  }
  {
    std::vector<uint8_t> f = b;
    f[f.size() - 1] ^= 1;
    got(decode(f).status, "the last payload byte flipped");
  }
  {
    std::vector<uint8_t> f(b.begin(), b.end() - 1);
    got(decode(f).status, "the stream one byte short");
  }
  {
    strata_header big = h;
    big.vertex_count = 0x40000000u;
    got(strata_workspace_size(&big, &ws), "strata_workspace_size with 2^30 vertices");
    REQUIRE(strata_workspace_size(&h, &ws) == STRATA_OK);
  }
  {
    AlignedBuf buf(ws);
    std::vector<float> pos(3 * (size_t)h.vertex_count);
    std::vector<uint32_t> idx(3 * (size_t)h.triangle_count);
    strata_mesh_view v{};
    v.positions = pos.data();
    v.vertex_capacity = h.vertex_count;
    v.indices = idx.data();
    v.index_size = 4;
    v.triangle_capacity = h.triangle_count;
    got(strata_decode(b.data(), b.size(), buf.p, ws - 1, &v), "a workspace one byte short");
    v.triangle_capacity = h.triangle_count - 1;
    got(strata_decode(b.data(), b.size(), buf.p, ws, &v), "room for one triangle too few");
  }
  {
    size_t dws = 0;
    REQUIRE(strata_decoder_workspace_size(&h, &dws) == STRATA_OK);
    AlignedBuf mem(dws);
    strata_decoder* d = nullptr;
    REQUIRE(strata_decoder_init(mem.p, dws, &h, &d) == STRATA_OK);
    got(strata_decoder_step(d), "strata_decoder_step before any input");
    std::vector<float> pos(3 * (size_t)h.vertex_count);
    std::vector<uint32_t> idx(3 * (size_t)h.triangle_count);
    strata_mesh_view v{};
    v.positions = pos.data();
    v.vertex_capacity = h.vertex_count;
    v.indices = idx.data();
    v.index_size = 4;
    v.triangle_capacity = h.triangle_count;
    got(strata_decoder_export(d, &v, nullptr), "strata_decoder_export before level 0");
    size_t used = 0, at = 0;
    for (int guard = 0; guard < 10000 && at < b.size(); ++guard) {
      REQUIRE(!strata_is_error(strata_decoder_feed(d, b.data() + at, b.size() - at, &used)));
      at += used;
      strata_status st;
      while ((st = strata_decoder_step(d)) == STRATA_LEVEL_READY) got(st, "strata_decoder_step after a whole packet");
      if (st == STRATA_END) got(st, "strata_decoder_step after the whole stream");
    }
    // A budget of one unit leaves a level packet half decoded.
    REQUIRE(strata_decoder_reset(d) == STRATA_OK);
    got(strata_decoder_step_budget(d, 0), "strata_decoder_step_budget with no budget");
    REQUIRE(!strata_is_error(strata_decoder_feed(d, b.data(), b.size(), &used)));
    for (size_t at2 = used;;) {
      const strata_status st = strata_decoder_step_budget(d, 1);
      REQUIRE(!strata_is_error(st));
      if (st == STRATA_IN_PROGRESS) {
        got(st, "strata_decoder_step_budget(1) inside a level packet");
        got(strata_decoder_export(d, &v, nullptr), "strata_decoder_export while a packet is half decoded");
        break;
      }
      REQUIRE(!strata_is_error(strata_decoder_feed(d, b.data() + at2, b.size() - at2, &used)));
      at2 += used;
      REQUIRE(st != STRATA_END);
    }
  }

  // Every code common.h names, with the input that reached it. -11 is retired (it was
  // E_NO_PROGRESS, returned by no function): no function may return it.
  const int retired = -11;
  std::string table;
  for (int c = STRATA_E_UNSUPPORTED; c <= STRATA_IN_PROGRESS; ++c)
    table += std::string(strata_status_name((strata_status)c)) + ": " + (reached.count(c) ? reached[c] : "(not reached)") + "\n";
  INFO(table);
  for (int c = STRATA_E_UNSUPPORTED; c <= STRATA_IN_PROGRESS; ++c) {
    INFO("status " << c);
    if (c == retired) {
      CHECK(std::string(strata_status_name((strata_status)c)) == "STRATA_E_UNKNOWN");
      CHECK(reached.count(c) == 0);
      continue;
    }
    REQUIRE(std::string(strata_status_name((strata_status)c)) != "STRATA_E_UNKNOWN");  // every other number in the range is a code
    CHECK(reached.count(c) == 1);
  }
  CHECK(reached.size() + 1 == (size_t)(STRATA_IN_PROGRESS - STRATA_E_UNSUPPORTED + 1));
}
