// The stream framing (format 2.0): the variable-length header, the packet headers, the level
// counts, and what the one-shot and streaming decoders make of them.
#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include "checksum.h"
#include "decode_util.hpp"
#include "format.h"
#include "meshgen.hpp"
#include "strata/decoder.h"
#include "strata/encoder.hpp"

namespace {

using testutil::AlignedBuf;
using testutil::decode;

std::vector<uint8_t> encode(const strata::Mesh& m, strata::EncodeStats* st = nullptr) {
  strata::EncodeOptions opt;
  return strata::encode(m, opt, st);
}

strata::Mesh progressive_mesh() {
  strata::Mesh m;
  meshgen::append(m, meshgen::sphere(12, 16));
  meshgen::append(m, meshgen::fins(), 0, 10, 0);
  return m;
}

struct Packet {
  size_t at, header, payload;  // offset, header bytes, payload bytes
  uint8_t type;
};

std::vector<Packet> packets(const std::vector<uint8_t>& s) {
  std::vector<Packet> out;
  size_t pos = s[6];
  while (pos < s.size()) {
    uint32_t hb = 0, n = 0;
    REQUIRE(strata::packet_header_parse(&s[pos], s.size() - pos, 0xFFFFFFFFu, &hb, &n) == STRATA_OK);
    out.push_back({pos, hb, n, (uint8_t)(s[pos] & 15)});
    pos += hb + n;
  }
  REQUIRE(pos == s.size());
  return out;
}

void reseal_header(std::vector<uint8_t>& s) {
  const size_t crc_at = s[6] - 4u;
  strata::store_le32(&s[crc_at], strata::crc32c(s.data(), crc_at));
}

void reseal_packet(std::vector<uint8_t>& s, const Packet& p) {
  uint32_t c = strata::crc32c(&s[p.at], p.header - 4);
  c = strata::crc32c(&s[p.at + p.header], p.payload, c);
  strata::store_le32(&s[p.at + p.header - 4], c);
}

// The streaming decoder on s, fed `chunk` bytes at a time: the end status and the levels.
strata_status stream(const std::vector<uint8_t>& s, size_t chunk, uint32_t* levels) {
  *levels = 0;
  strata_header h;
  size_t need = 0, ws = 0;
  strata_status st = strata_peek_header(s.data(), s.size(), &h, &need);
  if (st != STRATA_OK) return st;
  REQUIRE(strata_decoder_workspace_size(&h, &ws) == STRATA_OK);
  AlignedBuf mem(ws);
  strata_decoder* d = nullptr;
  REQUIRE(strata_decoder_init(mem.p, ws, &h, &d) == STRATA_OK);
  size_t at = 0;
  for (size_t guard = 0; guard < 4 * s.size() + 100; ++guard) {
    st = strata_decoder_step(d);
    if (st == STRATA_LEVEL_READY) {
      ++*levels;
      continue;
    }
    if (st != STRATA_NEED_INPUT || at == s.size()) return st;
    size_t used = 0;
    st = strata_decoder_feed(d, s.data() + at, std::min(chunk, s.size() - at), &used);
    if (strata_is_error(st)) return st;
    at += used;
  }
  FAIL("no progress");
  return STRATA_E_STATE;
}

}  // namespace

TEST_CASE("the header's length is its byte 6, and peek asks for exactly that", "[framing]") {
  for (const strata::Mesh& m : {meshgen::one_triangle(), progressive_mesh()}) {
    const std::vector<uint8_t> s = encode(m);
    const size_t hb = s[6];
    CHECK(hb >= strata::kMinHeaderBytes);
    CHECK(hb <= STRATA_HEADER_BYTES);
    strata::Header hd;
    REQUIRE(strata::header_read(s.data(), s.size(), &hd) == STRATA_OK);
    CHECK(s[4] == 2);  // version 2.0, or 2.4 with plane residuals (the encoder's default), 2.5 to 2.7
    CHECK((hd.flags & strata::kFlagPlaneResiduals));  // with compact inter-layer records (levels)
    CHECK(s[5] == testutil::minor_for(hd.flags, 0));
    CHECK(s[5] >= 4);
    for (size_t n = 0; n < hb; ++n) {
      INFO("prefix " << n);
      strata_header h;
      size_t need = 0;
      REQUIRE(strata_peek_header(s.data(), n, &h, &need) == STRATA_NEED_INPUT);
      CHECK(need == (n < 7 ? 7 : hb));
    }
    strata_header h;
    size_t need = 99;
    REQUIRE(strata_peek_header(s.data(), hb, &h, &need) == STRATA_OK);  // nothing past the header
    CHECK(need == 0);
    CHECK(h.header_bytes == hb);
    CHECK(h.stream_bytes == s.size());
    CHECK(h.packet_count == packets(s).size());
    // A wrong header length: the CRC is looked for in the wrong place, or the length is refused.
    std::vector<uint8_t> f = s;
    f[6] = (uint8_t)(hb + 1);
    CHECK(decode(f).status == STRATA_E_CHECKSUM);
    f[6] = (uint8_t)(strata::kMinHeaderBytes - 1);
    CHECK(decode(f).status == STRATA_E_CORRUPT);
    f[6] = (uint8_t)(STRATA_HEADER_BYTES + 1);
    CHECK(decode(f).status == STRATA_E_CORRUPT);
  }
}

TEST_CASE("a later minor version may append header fields, 2.0 to 2.13 may not", "[framing]") {
  const std::vector<uint8_t> s = encode(progressive_mesh());
  strata::Header h;
  REQUIRE(strata::header_read(s.data(), s.size(), &h) == STRATA_OK);
  auto with_extra = [&](uint8_t minor) {
    // One byte more before the CRC, and stream_bytes one more.
    strata::Header g = h;
    g.version_minor = minor;
    g.stream_bytes = s.size() + 1;
    std::vector<uint8_t> head(strata::kMaxHeaderBytes);
    const size_t n = strata::header_write(g, head.data());
    head.resize(n);
    head.insert(head.end() - 4, 0x5A);
    head[6] = (uint8_t)(n + 1);
    std::vector<uint8_t> f = head;
    f.insert(f.end(), s.begin() + s[6], s.end());
    reseal_header(f);
    return f;
  };
  const testutil::Decoded later = decode(with_extra(14));
  REQUIRE(later.status == STRATA_OK);
  CHECK(later.h.version_minor == 14);
  CHECK(later.indices == decode(s).indices);
  uint32_t levels = 0;
  CHECK(stream(with_extra(14), 1, &levels) == STRATA_END);
  CHECK(levels == h.level_count);
  CHECK(decode(with_extra(0)).status == STRATA_E_CORRUPT);
  CHECK(decode(with_extra(1)).status == STRATA_E_CORRUPT);  // 2.1's fields fill its header too
  CHECK(decode(with_extra(2)).status == STRATA_E_CORRUPT);  // and 2.2's
  CHECK(decode(with_extra(3)).status == STRATA_E_CORRUPT);  // and 2.3's
  CHECK(decode(with_extra(4)).status == STRATA_E_CORRUPT);  // and 2.4's
  CHECK(decode(with_extra(5)).status == STRATA_E_CORRUPT);  // and 2.5's
  CHECK(decode(with_extra(6)).status == STRATA_E_CORRUPT);  // and 2.6's
  CHECK(decode(with_extra(7)).status == STRATA_E_CORRUPT);  // and 2.7's
  CHECK(decode(with_extra(8)).status == STRATA_E_CORRUPT);  // and 2.8's
  CHECK(decode(with_extra(9)).status == STRATA_E_CORRUPT);  // and 2.9's
  CHECK(decode(with_extra(10)).status == STRATA_E_CORRUPT);  // and 2.10's
  CHECK(decode(with_extra(11)).status == STRATA_E_CORRUPT);  // and 2.11's
  CHECK(decode(with_extra(12)).status == STRATA_E_CORRUPT);  // and 2.12's
  CHECK(decode(with_extra(13)).status == STRATA_E_CORRUPT);  // and 2.13's
}

TEST_CASE("packet headers: one type/flags byte, the shortest LEB128 length, a CRC", "[framing]") {
  strata::EncodeStats st;
  const std::vector<uint8_t> s = encode(progressive_mesh(), &st);
  const std::vector<Packet> ps = packets(s);
  REQUIRE(ps.size() >= 4);
  size_t framing = s[6];
  for (const Packet& p : ps) {
    CHECK(p.header == 5 + strata::leb_size(p.payload));
    framing += p.header;
  }
  // The level counts: three LEB128 values at the head of every level packet.
  strata_header h;
  size_t need = 0;
  REQUIRE(strata_peek_header(s.data(), s.size(), &h, &need) == STRATA_OK);
  uint32_t v = h.base_vertex_count, t = h.base_triangle_count;
  for (const Packet& p : ps) {
    if (p.type != strata::kPacketLevel && p.type != strata::kPacketContraction) continue;
    strata::LevelPrefix lp;
    REQUIRE(strata::level_prefix_read(&s[p.at + p.header], (uint32_t)p.payload, v, t, h.vertex_count, h.triangle_count,
                                      (h.flags & strata::kFlagAttributes) != 0, &lp) == STRATA_OK);
    CHECK(lp.bytes <= 9);
    framing += lp.bytes;
    v = lp.vertex_count;
    t = lp.triangle_count;
  }
  CHECK(v == h.vertex_count);
  CHECK(t == h.triangle_count);
  CHECK(st.header_bytes == framing);  // what the encoder reports is what is in the stream
  CHECK(st.total_bytes == s.size());

  // A longer encoding of the same length (one more byte, 0x80-continued then 0) is corrupt for
  // both decoders, however the stream is chunked.
  const Packet& p = ps[1];
  std::vector<uint8_t> f(s.begin(), s.begin() + p.at);
  f.push_back(s[p.at]);
  uint8_t len[5];
  const size_t ln = strata::leb_put(len, p.payload);
  len[ln - 1] |= 0x80;
  f.insert(f.end(), len, len + ln);
  f.push_back(0);
  f.insert(f.end(), s.begin() + p.at + 1 + ln, s.end());
  // Keep the stream otherwise consistent: the CRC over the new header bytes.
  const Packet q{p.at, p.header + 1, p.payload, p.type};
  reseal_packet(f, q);
  CHECK(decode(f, f.size(), STRATA_ALL_LEVELS, true).status == STRATA_E_CORRUPT);
  for (size_t chunk : {(size_t)1, (size_t)5, f.size()}) {
    uint32_t levels = 0;
    CHECK(stream(f, chunk, &levels) == STRATA_E_CORRUPT);
    CHECK(levels == 0);
  }
  // The same stream cut within that packet's first 6 bytes is only truncated, for both.
  for (size_t cut = p.at; cut < p.at + strata::kMinPacketHeaderBytes; ++cut) {
    std::vector<uint8_t> c(f.begin(), f.begin() + cut);
    CHECK(decode(c, c.size(), STRATA_ALL_LEVELS, true).status == STRATA_E_TRUNCATED);
  }
}

TEST_CASE("level counts that do not fit are corrupt", "[framing]") {
  const std::vector<uint8_t> s = encode(progressive_mesh());
  const std::vector<Packet> ps = packets(s);
  const Packet* lv = nullptr;
  for (const Packet& p : ps)
    if (p.type == strata::kPacketLevel || p.type == strata::kPacketContraction) lv = &p;
  REQUIRE(lv);
  // The first count (vertices added minus one) one larger: more vertices than the level adds,
  // or than the stream has.
  std::vector<uint8_t> f = s;
  uint8_t& b = f[lv->at + lv->header];  // the low 7 bits of the last level's dv
  REQUIRE((b & 0x7F) < 0x7F);
  ++b;  // dv + 1: the last level would end past V
  reseal_packet(f, *lv);
  CHECK(decode(f).status == STRATA_E_CORRUPT);
  uint32_t levels = 0;
  CHECK(stream(f, 3, &levels) == STRATA_E_CORRUPT);
  uint32_t n = 0;
  std::vector<strata_level_info> info(64);
  CHECK(strata_stream_levels(f.data(), f.size(), info.data(), 64, &n) == STRATA_E_CORRUPT);
}

TEST_CASE("the framing is smaller than format 1.0's", "[framing]") {
  // 1.0: a 96-byte header, 12 bytes per packet, 12 bytes of counts per level packet.
  for (const strata::Mesh& m : {meshgen::one_triangle(), meshgen::fins(), progressive_mesh()}) {
    strata::EncodeStats st;
    const std::vector<uint8_t> s = encode(m, &st);
    strata_header h;
    size_t need = 0;
    REQUIRE(strata_peek_header(s.data(), s.size(), &h, &need) == STRATA_OK);
    const size_t v1 = 96 + 12 * (size_t)h.packet_count + 12 * (size_t)(h.level_count - 1);
    INFO(st.header_bytes << " framing bytes, 1.0: " << v1);
    CHECK(2 * st.header_bytes <= v1);
  }
}

TEST_CASE("packets that end elsewhere than the header's stream_bytes are corrupt to every decoder", "[framing]") {
  // The header's stream_bytes and its CRC rewritten (the LEB128 may change the header's size,
  // which stream_bytes counts): the packets end `delta` bytes before or after it.
  const std::vector<uint8_t> s = encode(progressive_mesh());
  strata::Header h;
  REQUIRE(strata::header_read(s.data(), s.size(), &h) == STRATA_OK);
  uint32_t levels = 0;
  REQUIRE(stream(s, 1000, &levels) == STRATA_END);
  for (int delta : {-3, 1, 40}) {
    INFO("stream_bytes " << delta << " off");
    strata::Header g = h;
    std::vector<uint8_t> f(strata::kMaxHeaderBytes);
    for (int pass = 0; pass < 2; ++pass) {
      f.resize(strata::kMaxHeaderBytes);
      f.resize(strata::header_write(g, f.data()));
      g.stream_bytes = (uint64_t)((int64_t)(f.size() + s.size() - h.header_bytes) + delta);
    }
    f.insert(f.end(), s.begin() + h.header_bytes, s.end());
    CHECK(decode(f).status == STRATA_E_CORRUPT);
    CHECK(testutil::decode(f, f.size(), STRATA_ALL_LEVELS, true).status == STRATA_E_CORRUPT);
    for (size_t chunk : {(size_t)1, (size_t)4096}) {
      CHECK(stream(f, chunk, &levels) == STRATA_E_CORRUPT);
      CHECK(levels + 1 == h.level_count);  // every level before the last packet's
    }
  }
}
