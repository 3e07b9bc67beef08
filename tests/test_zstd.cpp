// The zstd entropy profile (STRATA_FLAG_ZSTD): every stream decodes, level by level, to exactly
// what the range-coded stream of the same mesh decodes to (mesh, positions, attributes); cut,
// flipped and re-sealed streams, and sections whose byte form is corrupted and compressed again,
// give clean statuses. Skipped in a build without zstd (tests/no_zstd.cpp covers that one).
#include <catch2/catch.hpp>

#include <random>
#include <string>

#include "checksum.h"
#include "decode_util.hpp"
#include "format.h"
#include "meshgen.hpp"
#include "roundtrip_util.hpp"
#include "strata/decoder.h"
#include "strata/encoder.hpp"

#if STRATA_TEST_ZSTD
#include <zstd.h>
#endif

namespace {

using testutil::decode;
using testutil::Decoded;
using testutil::same_decode;

bool have_zstd() { return strata::encoder_has_zstd() && (strata_supported_flags() & STRATA_FLAG_ZSTD); }

strata::EncodeOptions zopt(strata::EncodeOptions o) {
  o.entropy = strata::EncodeOptions::Entropy::zstd;
  return o;
}


// Both profiles of one mesh: the zstd stream round-trips and every level of it decodes to the
// range stream's. Returns the zstd stream.
std::vector<uint8_t> compare_profiles(const strata::Mesh& m, const strata::EncodeOptions& o) {
  strata::EncodeStats rs, zs;
  const std::vector<uint8_t> r = strata::encode(m, o, &rs);
  const std::vector<uint8_t> z = testutil::check_round_trip(m, zopt(o), &zs);
  CHECK(zs.zstd);
  CHECK(zs.range_bytes == r.size());
  CHECK(zs.total_bytes == z.size());
  CHECK(zs.levels.size() == rs.levels.size());
  const Decoded rd = decode(r), zd = decode(z);
  // A range stream stays 2.0, the zstd one is 2.1, unless the attributes use 2.2's distance
  // predictor or 2.3's normals at the finest level; both then say so.
  const uint32_t attrs = STRATA_FLAG_NORMALS | STRATA_FLAG_COLORS | STRATA_FLAG_UVS;
  CHECK((rd.h.version_minor == 0 || (rd.h.version_minor == 2 && (rd.h.flags & attrs)) ||
         (rd.h.version_minor == 3 && (rd.h.flags & STRATA_FLAG_NORMALS_LAST)) ||
         (rd.h.version_minor >= 4 &&
          rd.h.version_minor == testutil::minor_for(rd.h.flags, 0, rs.attribute_max_predictor))));
  CHECK(!(rd.h.flags & STRATA_FLAG_ZSTD));
  CHECK(zd.h.version_minor == (rd.h.version_minor >= 2 ? rd.h.version_minor : 1));
  CHECK(zd.h.flags == (rd.h.flags | STRATA_FLAG_ZSTD));
  CHECK(zd.h.unpacked_bytes == zs.unpacked_bytes);
  CHECK(zd.h.level_count == rd.h.level_count);
  CHECK(zd.h.packet_count == rd.h.packet_count);
  for (uint32_t k = 0; k < rd.h.level_count; ++k) {
    INFO("level " << k);
    same_decode(decode(r, r.size(), k), decode(z, z.size(), k));
  }
  // strata_stream_levels: the same levels, the zstd sections' sizes as the encoder reports them.
  std::vector<strata_level_info> li(zd.h.level_count);
  uint32_t n = 0;
  REQUIRE(strata_stream_levels(z.data(), z.size(), li.data(), (uint32_t)li.size(), &n) == STRATA_OK);
  REQUIRE(n == zd.h.level_count);
  for (uint32_t k = 0; k < n; ++k) {
    CHECK(li[k].vertex_count == zs.levels[k].vertices);
    CHECK(li[k].triangle_count == zs.levels[k].triangles);
    CHECK(li[k].connectivity_bytes == zs.levels[k].connectivity_bytes);
    CHECK(li[k].geometry_bytes == zs.levels[k].geometry_bytes);
    CHECK(li[k].end_offset == zs.levels[k].bytes);
  }
  return z;
}

// The packets of a stream, and the stream rebuilt from edited ones (the header's sizes, the
// packet headers and every CRC written anew).
struct Packet {
  uint8_t type_flags;
  std::vector<uint8_t> payload;
};
std::vector<Packet> split(const std::vector<uint8_t>& s) {
  std::vector<Packet> v;
  size_t pos = s[6];
  while (pos < s.size()) {
    strata::PacketView pk;
    size_t used = 0;
    REQUIRE(strata::packet_read(&s[pos], s.size() - pos, 0xFFFFFFFFu, &pk, &used) == STRATA_OK);
    v.push_back({s[pos], std::vector<uint8_t>(pk.payload, pk.payload + pk.payload_bytes)});
    pos += used;
  }
  return v;
}
std::vector<uint8_t> join(const std::vector<uint8_t>& s, const std::vector<Packet>& ps, uint32_t unpacked) {
  strata::Header h;
  REQUIRE(strata::header_read(s.data(), s.size(), &h) == STRATA_OK);
  h.unpacked_bytes = unpacked;
  size_t rest = 0, maxp = 1;
  for (const Packet& p : ps) {
    rest += strata::packet_header_size((uint32_t)p.payload.size()) + p.payload.size();
    maxp = std::max(maxp, p.payload.size());
  }
  h.max_packet_bytes = (uint32_t)maxp;
  h.stream_bytes = rest;
  while (h.stream_bytes != rest + strata::header_size(h)) h.stream_bytes = rest + strata::header_size(h);
  std::vector<uint8_t> o(strata::kMaxHeaderBytes);
  o.resize(strata::header_write(h, o.data()));
  for (const Packet& p : ps) {
    uint8_t ph[strata::kMaxPacketHeaderBytes];
    const size_t n = strata::packet_header_write(p.type_flags & 15, p.type_flags >> 4, p.payload.data(),
                                                 (uint32_t)p.payload.size(), ph);
    o.insert(o.end(), ph, ph + n);
    o.insert(o.end(), p.payload.begin(), p.payload.end());
  }
  return o;
}

}  // namespace

TEST_CASE("zstd profile: every level decodes to the range coder's, mesh and attributes", "[zstd]") {
  if (!have_zstd()) {
    WARN("built without zstd: skipped");
    return;
  }
  strata::EncodeOptions o;
  SECTION("progressive with contraction") {
    strata::Mesh m = meshgen::sphere(16, 24);
    meshgen::append(m, meshgen::genus3(), 3, 0, 0);
    compare_profiles(m, o);
  }
  SECTION("progressive, topology preserved") {
    o.preserve_topology = true;
    strata::Mesh m = meshgen::sphere(16, 24);
    meshgen::append(m, meshgen::genus3(), 3, 0, 0);
    compare_profiles(m, o);
  }
  SECTION("single-rate") {
    o.progressive = false;
    compare_profiles(meshgen::sphere(12, 16), o);
    compare_profiles(meshgen::moebius(), o);
  }
  SECTION("non-manifold and odd meshes") {
    compare_profiles(meshgen::fins(), o);
    compare_profiles(meshgen::moebius(), o);
    compare_profiles(meshgen::one_triangle(), o);
    compare_profiles(meshgen::isolated_and_duplicated(), o);
    compare_profiles(meshgen::soup(60, 90, 3), o);
    compare_profiles(meshgen::spheres_joined(), o);
  }
  SECTION("attributes") {
    strata::Mesh m = meshgen::sphere(14, 20);
    compare_profiles(meshgen::with_attributes(m, true, true, true, true), o);
    strata::Mesh m2 = meshgen::genus3();
    compare_profiles(meshgen::with_attributes(m2, true, false, true, false), o);
    o.progressive = false;
    strata::Mesh m3 = meshgen::sphere(8, 10);
    compare_profiles(meshgen::with_attributes(m3, false, true, false, false), o);
  }
  SECTION("every zstd level") {
    for (int level : {1, 3, 22}) {
      o.zstd_level = level;
      compare_profiles(meshgen::sphere(10, 12), o);
    }
  }
}

TEST_CASE("zstd profile: the encoder refuses a bad level", "[zstd]") {
  if (!have_zstd()) return;
  strata::EncodeOptions o = zopt({});
  o.zstd_level = 0;
  CHECK_THROWS_AS(strata::encode(meshgen::sphere(4, 6), o), strata::EncodeError);
  o.zstd_level = 23;
  CHECK_THROWS_AS(strata::encode(meshgen::sphere(4, 6), o), strata::EncodeError);
}

TEST_CASE("zstd profile: prefixes, bit flips and re-sealed corruption give clean statuses", "[zstd][robustness]") {
  if (!have_zstd()) return;
  strata::Mesh m = meshgen::sphere(6, 8);
  meshgen::with_attributes(m, true, true, false, false);
  const std::vector<uint8_t> s = compare_profiles(m, {});
  const Decoded full = decode(s);
  std::vector<strata_level_info> li(full.h.level_count);
  uint32_t nl = 0;
  REQUIRE(strata_stream_levels(s.data(), s.size(), li.data(), (uint32_t)li.size(), &nl) == STRATA_OK);
  auto complete = [&](size_t n) {
    uint32_t k = 0;
    while (k < nl && li[k].end_offset <= n) ++k;
    return k;
  };
  for (size_t n = 0; n < s.size(); ++n) {
    INFO("prefix " << n);
    std::vector<uint8_t> cut(s.begin(), s.begin() + n);
    const Decoded d = decode(cut);
    CHECK(d.status == (n < s[6] ? STRATA_NEED_INPUT : STRATA_E_TRUNCATED));
    if (n < s[6]) continue;
    const Decoded p = decode(cut, n, STRATA_ALL_LEVELS, true);
    const uint32_t k = complete(n);
    if (k == 0) {
      CHECK(p.status == STRATA_E_TRUNCATED);
    } else {
      REQUIRE(p.status == STRATA_OK);
      CHECK(p.res.level == k - 1);
      same_decode(p, decode(s, s.size(), k - 1));
    }
  }
  for (size_t i = 0; i < s.size(); ++i)
    for (int b = 0; b < 8; ++b) {
      std::vector<uint8_t> f = s;
      f[i] ^= (uint8_t)(1u << b);
      const Decoded d = decode(f);
      if (i == 6 && d.status == STRATA_NEED_INPUT) continue;  // the header asks for more than there is
      INFO("byte " << i << " bit " << b);
      CHECK(strata_is_error(d.status));
    }
  // Payload bytes flipped and the CRCs recomputed: the zstd frames and the byte decoder see
  // hostile data.
  std::mt19937 rng(11);
  const size_t start = s[6];
  int errors = 0;
  for (int iter = 0; iter < 2000; ++iter) {
    std::vector<Packet> ps = split(s);
    Packet& p = ps[rng() % ps.size()];
    if (p.payload.empty()) continue;
    for (int k = 1 + (int)(rng() % 4); k-- > 0;) p.payload[rng() % p.payload.size()] ^= (uint8_t)(1u << (rng() % 8));
    const Decoded d = decode(join(s, ps, full.h.unpacked_bytes));
    if (strata_is_error(d.status)) ++errors;
    else
      for (uint32_t x : d.indices) REQUIRE(x < d.h.vertex_count);
  }
  CHECK(errors > 1500);
  (void)start;
}

#if STRATA_TEST_ZSTD
TEST_CASE("zstd profile: corrupted byte forms, compressed again, give clean statuses", "[zstd][robustness]") {
  if (!have_zstd()) return;
  strata::Mesh m = meshgen::sphere(8, 10);
  meshgen::append(m, meshgen::fins(), 3, 0, 0);
  meshgen::with_attributes(m, true, false, true, false);
  const std::vector<uint8_t> s = compare_profiles(m, {});
  strata::Header h;
  REQUIRE(strata::header_read(s.data(), s.size(), &h) == STRATA_OK);
  REQUIRE((h.flags & strata::kFlagAttributes) != 0);
  std::mt19937 rng(5);
  int errors = 0, accepted = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    std::vector<Packet> ps = split(s);
    const size_t pi = rng() % ps.size();
    Packet& p = ps[pi];
    const uint8_t type = p.type_flags & 15;
    // The packet's sections: [offset, size) of each frame, and the prefix in front of them.
    std::vector<std::pair<size_t, size_t>> secs;
    size_t prefix = 0;
    uint64_t f[4] = {0, 0, 0, 0};  // a level's counts: dv, dt, C, G (the stream has attributes)
    if (type == strata::kPacketLevel || type == strata::kPacketContraction) {
      size_t used = 0;
      for (uint64_t& x : f) {
        REQUIRE(strata::leb_get(p.payload.data() + prefix, p.payload.size() - prefix, 32, &x, &used) == STRATA_OK);
        prefix += used;
      }
      secs = {{prefix, f[2]}, {prefix + f[2], f[3]}, {prefix + f[2] + f[3], p.payload.size() - prefix - f[2] - f[3]}};
    } else if (type == strata::kPacketBaseGeometry) {
      continue;  // its descriptor sits between the frames; the level packets cover the geometry coder
    } else {
      secs = {{0, p.payload.size()}};
    }
    const size_t si = rng() % secs.size();
    if (secs[si].second == 0) continue;
    const uint8_t* src = p.payload.data() + secs[si].first;
    std::vector<uint8_t> raw(ZSTD_getFrameContentSize(src, secs[si].second));
    REQUIRE(ZSTD_decompress(raw.data(), raw.size(), src, secs[si].second) == raw.size());
    switch (rng() % 4) {
      case 0: raw[rng() % raw.size()] ^= (uint8_t)(1u << (rng() % 8)); break;
      case 1: raw[rng() % raw.size()] = (uint8_t)rng(); break;
      case 2: raw.resize(rng() % raw.size()); break;
      default: raw.insert(raw.begin() + rng() % (raw.size() + 1), (uint8_t)rng()); break;
    }
    std::vector<uint8_t> z(ZSTD_compressBound(raw.size()));
    z.resize(ZSTD_compress(z.data(), z.size(), raw.data(), raw.size(), 3));
    if (raw.empty()) z.clear();
    std::vector<uint8_t> np(p.payload.begin(), p.payload.begin() + secs[si].first);
    np.insert(np.end(), z.begin(), z.end());
    np.insert(np.end(), p.payload.begin() + secs[si].first + secs[si].second, p.payload.end());
    if (prefix) {  // the counts again, with the new section sizes
      if (si == 0) f[2] = z.size();
      if (si == 1) f[3] = z.size();
      uint8_t pre[40];
      size_t n = 0;
      for (uint64_t x : f) n += strata::leb_put(&pre[n], x);
      np.erase(np.begin(), np.begin() + (long)prefix);
      np.insert(np.begin(), pre, pre + n);
    }
    p.payload = std::move(np);
    const Decoded d = decode(join(s, ps, h.unpacked_bytes + 8));
    if (strata_is_error(d.status)) {
      ++errors;
      continue;
    }
    ++accepted;
    for (uint32_t x : d.indices) REQUIRE(x < d.h.vertex_count);
  }
  INFO(accepted << " corrupted byte forms decoded to a mesh");
  CHECK(errors > 1000);
}
#endif

TEST_CASE("zstd profile: the header field and the workspace", "[zstd]") {
  if (!have_zstd()) return;
  const std::vector<uint8_t> s = strata::encode(meshgen::sphere(10, 12), zopt({}));
  strata_header h;
  size_t need = 0, ws = 0;
  REQUIRE(strata_peek_header(s.data(), s.size(), &h, &need) == STRATA_OK);
  REQUIRE(strata_workspace_size(&h, &ws) == STRATA_OK);
  CHECK(ws >= h.workspace_bytes);  // the figure the header states (sanitizer builds add red zones)
  // unpacked_bytes too small: the first section that does not fit is refused.
  strata::Header g;
  REQUIRE(strata::header_read(s.data(), s.size(), &g) == STRATA_OK);
  std::vector<Packet> ps = split(s);
  CHECK(decode(join(s, ps, g.unpacked_bytes)).status == STRATA_OK);
  CHECK(decode(join(s, ps, g.unpacked_bytes - 1)).status == STRATA_E_CORRUPT);
  CHECK(decode(join(s, ps, 1)).status == STRATA_E_CORRUPT);
  // Limits: a stream whose workspace exceeds the bound of the limits is refused.
  // (STRATA_WORKSPACE_BOUND is the range profile's: the zstd context and buffer come on top,
  // here through a larger packet limit.)
  size_t sws = 0;
  REQUIRE(strata_decoder_workspace_size(&h, &sws) == STRATA_OK);
  strata_limits lim{h.vertex_count, h.triangle_count, h.max_packet_bytes};
  CHECK(strata_check_limits(&h, &lim) == STRATA_E_LIMIT);  // the context alone exceeds the range bound
  lim.max_packet_bytes = (uint32_t)sws;
  CHECK(strata_check_limits(&h, &lim) == STRATA_OK);
  strata_header big = h;
  big.unpacked_bytes = 0x7FFFFFFFu;
  CHECK(strata_check_limits(&big, &lim) == STRATA_E_LIMIT);
}
