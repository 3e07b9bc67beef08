// The streaming decoder: any chunking gives the one-shot result, every prefix gives the
// levels its packets complete, sizes are exact, errors are sticky until reset.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <random>
#include <string>
#include <utility>

#include "decode_util.hpp"
#include "format.h"
#include "meshgen.hpp"
#include "roundtrip_util.hpp"
#include "strata/decoder.h"
#include "strata/encoder.hpp"

namespace {

struct Out {
  std::vector<float> pos;
  std::vector<uint32_t> idx;
  strata_status status = STRATA_E_ARG;
};

struct Stream {
  std::vector<uint8_t> bytes;
  strata_header h{};
  std::vector<strata_level_info> levels;
};

Stream stream_of(std::vector<uint8_t> bytes) {
  Stream s;
  s.bytes = std::move(bytes);
  size_t need = 0;
  REQUIRE(strata_peek_header(s.bytes.data(), s.bytes.size(), &s.h, &need) == STRATA_OK);
  s.levels.resize(s.h.level_count);
  uint32_t n = 0;
  REQUIRE(strata_stream_levels(s.bytes.data(), s.bytes.size(), s.levels.data(), (uint32_t)s.levels.size(), &n) == STRATA_OK);
  REQUIRE(n == s.h.level_count);
  return s;
}

// The packets after the header: each one's type and payload bytes, and where it ends.
struct PacketAt {
  uint8_t type;
  uint32_t bytes;
  size_t end;
};
std::vector<PacketAt> packets_of(const Stream& s) {
  std::vector<PacketAt> out;
  size_t at = s.h.header_bytes;
  for (uint32_t p = 0; p < s.h.packet_count; ++p) {
    const uint8_t* q = s.bytes.data() + at;
    uint32_t len = 0;
    int shift = 0, k = 1;
    for (; q[k] & 0x80; ++k, shift += 7) len |= (uint32_t)(q[k] & 0x7F) << shift;
    len |= (uint32_t)q[k] << shift;
    at += (size_t)k + 1 + 4 + len;
    out.push_back({(uint8_t)(q[0] & 0x0F), len, at});
  }
  REQUIRE(at == s.bytes.size());
  return out;
}

// A mesh and options to encode it with, by name (the packet-bound tests).
struct Case {
  const char* name;
  const strata::Mesh* m;
  strata::EncodeOptions o;
};

Stream make_stream() {
  strata::Mesh m;
  meshgen::append(m, meshgen::sphere(16, 20));
  meshgen::append(m, meshgen::genus3(), 4, 0, 0);
  meshgen::append(m, meshgen::fins(), 0, 4, 0);
  Stream s = stream_of(strata::encode(m, strata::EncodeOptions{}));
  REQUIRE(s.h.level_count >= 3);
  return s;
}

Out export_level(strata_decoder* d, const strata_header& h) {
  Out o;
  o.pos.resize(3 * (size_t)h.vertex_count);
  o.idx.resize(3 * (size_t)h.triangle_count);
  strata_mesh_view v{};
  v.positions = o.pos.data();
  v.vertex_capacity = h.vertex_count;
  v.indices = o.idx.data();
  v.index_size = 4;
  v.triangle_capacity = h.triangle_count;
  o.status = strata_decoder_export(d, &v, nullptr);
  o.pos.resize(3 * (size_t)v.vertex_count);
  o.idx.resize(3 * (size_t)v.triangle_count);
  return o;
}

struct Decoder {
  void* mem = nullptr;
  size_t size = 0;
  strata_decoder* d = nullptr;
  explicit Decoder(const strata_header& h, size_t less = 0) {
    REQUIRE(strata_decoder_workspace_size(&h, &size) == STRATA_OK);
    size -= less;
    mem = std::aligned_alloc(STRATA_WORKSPACE_ALIGN, (size + 15) & ~(size_t)15);
  }
  ~Decoder() { std::free(mem); }
};

// Feeds the stream in the given chunk sizes; returns the levels seen and the last export.
std::vector<Out> run(const Stream& s, const std::vector<size_t>& chunks, size_t limit, strata_status* last) {
  Decoder dec(s.h);
  REQUIRE(strata_decoder_init(dec.mem, dec.size, &s.h, &dec.d) == STRATA_OK);
  std::vector<Out> seen;
  size_t pos = 0, ci = 0;
  strata_status st = STRATA_NEED_INPUT;
  for (int guard = 0; guard < 100000; ++guard) {
    st = strata_decoder_step(dec.d);
    if (st == STRATA_LEVEL_READY) {
      seen.push_back(export_level(dec.d, s.h));
      continue;
    }
    if (st != STRATA_NEED_INPUT) break;
    if (pos >= limit) break;
    size_t n = std::min(chunks[ci++ % chunks.size()], limit - pos), used = 0;
    strata_status f = strata_decoder_feed(dec.d, s.bytes.data() + pos, n, &used);
    REQUIRE(!strata_is_error(f));
    REQUIRE((used > 0 || n == 0));  // with input and room, feed takes some
    pos += used;
  }
  *last = st;
  return seen;
}

}  // namespace

TEST_CASE("any chunking gives every level and the one-shot result", "[streaming]") {
  Stream s = make_stream();
  std::vector<std::vector<size_t>> plans = {{1}, {2, 3, 5}, {4096}, {s.bytes.size()}, {7, 1, 1, 300}};
  std::mt19937 rng(3);
  for (int r = 0; r < 5; ++r) {
    std::vector<size_t> p;
    for (int i = 0; i < 20; ++i) p.push_back(1 + rng() % 200);
    plans.push_back(p);
  }
  for (const auto& plan : plans) {
    INFO("first chunk " << plan[0]);
    strata_status last;
    std::vector<Out> seen = run(s, plan, s.bytes.size(), &last);
    CHECK(last == STRATA_END);
    REQUIRE(seen.size() == s.h.level_count);
    for (uint32_t k = 0; k < s.h.level_count; ++k) {
      REQUIRE(seen[k].status == STRATA_OK);
      CHECK(seen[k].idx.size() / 3 == s.levels[k].triangle_count);
      testutil::Decoded ref = testutil::decode(s.bytes, s.bytes.size(), k);
      REQUIRE(ref.status == STRATA_OK);
      CHECK(seen[k].idx == ref.indices);
      CHECK(seen[k].pos == ref.positions);
    }
  }
}

namespace {

// Decodes the whole stream with strata_decoder_step_budget(budget), fed in 4 KiB chunks, and
// checks every level (mesh, attributes, geomorph starts) against the one-shot decode of that
// level. Returns the calls that left a packet half decoded.
size_t run_budget(const std::vector<uint8_t>& bytes, uint32_t budget) {
  strata_header h;
  size_t need = 0;
  REQUIRE(strata_peek_header(bytes.data(), bytes.size(), &h, &need) == STRATA_OK);
  Decoder dec(h);
  REQUIRE(strata_decoder_init(dec.mem, dec.size, &h, &dec.d) == STRATA_OK);
  const uint32_t W = h.output_vertex_count;
  std::vector<float> pos(3 * (size_t)W), col(4 * (size_t)W), nor(3 * (size_t)W), uv(2 * (size_t)W), pp(3 * (size_t)W),
      pn(3 * (size_t)W);
  std::vector<uint32_t> idx(3 * (size_t)h.triangle_count);
  strata_mesh_view v{};
  v.positions = pos.data();
  v.vertex_capacity = W;
  v.indices = idx.data();
  v.index_size = 4;
  v.triangle_capacity = h.triangle_count;
  v.parent_positions = pp.data();
  if (h.flags & STRATA_FLAG_COLORS) v.colors = col.data();
  if (h.flags & STRATA_FLAG_NORMALS) v.normals = nor.data(), v.parent_normals = pn.data();
  if (h.flags & STRATA_FLAG_UVS) v.uvs = uv.data();
  size_t at = 0, paused = 0, repeats = 0;
  uint32_t level = 0;  // the next level
  strata_status st;
  for (int guard = 0;; ++guard) {
    REQUIRE(guard < 10000000);
    st = strata_decoder_step_budget(dec.d, budget);
    REQUIRE(!strata_is_error(st));
    if (st == STRATA_END) break;
    if (st == STRATA_IN_PROGRESS) {
      ++paused;
      if (paused % 97 == 1) CHECK(strata_decoder_export(dec.d, &v, nullptr) == STRATA_E_STATE);
      continue;
    }
    if (st == STRATA_NEED_INPUT) {
      size_t used = 0;
      REQUIRE(at < bytes.size());
      REQUIRE(!strata_is_error(strata_decoder_feed(dec.d, bytes.data() + at, std::min<size_t>(4096, bytes.size() - at), &used)));
      at += used;
      continue;
    }
    REQUIRE(st == STRATA_LEVEL_READY);
    // The level reached: the next one, or (header bit 20) the finest one again, after each of
    // its normals packets. The one-shot decode of the same bytes gives the same.
    strata_progress pr{};
    REQUIRE(strata_decoder_progress(dec.d, &pr) == STRATA_OK);
    INFO("level " << pr.level << ", " << pr.bytes_consumed << " bytes");
    if (pr.level != level) {
      REQUIRE(level == h.level_count);
      REQUIRE(pr.level + 1 == h.level_count);
      REQUIRE((h.flags & STRATA_FLAG_NORMAL_PARTS) != 0);
      ++repeats;
    }
    REQUIRE(strata_decoder_export(dec.d, &v, nullptr) == STRATA_OK);
    const testutil::Decoded ref = testutil::decode(bytes, pr.bytes_consumed, pr.level, true);
    REQUIRE(ref.status == STRATA_OK);
    REQUIRE(ref.res.level == pr.level);
    const size_t nv = v.vertex_count;
    REQUIRE(nv * 3 == ref.positions.size());
    CHECK(std::equal(ref.positions.begin(), ref.positions.end(), pos.begin()));
    CHECK(std::equal(ref.indices.begin(), ref.indices.end(), idx.begin()));
    CHECK(std::equal(ref.parent_positions.begin(), ref.parent_positions.end(), pp.begin()));
    if (v.colors) CHECK(std::equal(ref.colors.begin(), ref.colors.end(), col.begin()));
    if (v.normals) CHECK(std::equal(ref.normals.begin(), ref.normals.end(), nor.begin()));
    if (v.normals) CHECK(std::equal(ref.parent_normals.begin(), ref.parent_normals.end(), pn.begin()));
    if (v.uvs) CHECK(std::equal(ref.uvs.begin(), ref.uvs.end(), uv.begin()));
    CHECK(v.first_new_vertex == ref.first_new);
    level = pr.level + 1;
  }
  CHECK(level == h.level_count);
  CHECK(repeats == h.normal_packets);
  return paused;
}

}  // namespace

TEST_CASE("any work budget per step gives every level and the one-shot result", "[streaming]") {
  std::vector<std::pair<std::string, std::vector<uint8_t>>> streams;
  streams.push_back({"positions", make_stream().bytes});
  {
    strata::Mesh m = meshgen::sphere(16, 24);
    meshgen::with_attributes(m);  // colors, normals (at the finest level), uvs
    streams.push_back({"attributes", strata::encode(m, strata::EncodeOptions{})});
    strata::EncodeOptions coded;
    coded.coarse_normals_coded = true;
    streams.push_back({"attributes, coarse normals coded", strata::encode(m, coded)});
    if (strata::encoder_has_zstd()) {
      strata::EncodeOptions z;
      z.entropy = strata::EncodeOptions::Entropy::zstd;
      streams.push_back({"attributes, zstd", strata::encode(m, z)});
    }
  }
  {
    strata::Mesh m = meshgen::sphere(12, 16);
    meshgen::with_seams(m);
    streams.push_back({"seams", strata::encode(m, strata::EncodeOptions{})});
    strata::EncodeOptions single;
    single.progressive = false;  // the whole mesh in the two base packets
    streams.push_back({"seams, single-rate", strata::encode(m, single)});
  }
  {
    strata::Mesh m = meshgen::sphere(16, 24);
    strata::EncodeOptions single;
    single.progressive = false;
    streams.push_back({"positions, single-rate", strata::encode(m, single)});
    strata::EncodeOptions topo;
    topo.preserve_topology = true;  // a base of layering levels, larger than a contracted one
    streams.push_back({"positions, topology preserved", strata::encode(m, topo)});
    meshgen::with_attributes(m);
    if (strata::encoder_has_zstd()) {
      single.entropy = strata::EncodeOptions::Entropy::zstd;
      streams.push_back({"attributes, single-rate, zstd", strata::encode(m, single)});
    }
  }
  for (const auto& st : streams) {
    INFO(st.first);
    size_t last_paused = SIZE_MAX;
    for (uint32_t budget : {1u, 3u, 50u, 1000u, 1u << 30}) {
      INFO("budget " << budget);
      const size_t paused = run_budget(st.second, budget);
      if (budget == 1) CHECK(paused > 100);  // the packets really pause
      if (budget == (1u << 30)) CHECK(paused == 0);
      CHECK(paused <= last_paused);  // more budget, fewer pauses
      last_paused = paused;
    }
  }
  strata_decoder* none = nullptr;
  CHECK(strata_decoder_step_budget(none, 10) == STRATA_E_ARG);
}

TEST_CASE("every packet pauses under a work budget of 1", "[streaming]") {
  // Fed one packet at a time, each packet decodes before the next one's bytes arrive, so every
  // pause belongs to the packet just fed: the base connectivity (a unit per vertex of a layer
  // after the first at least: its extra edges), the base geometry (a unit per vertex, then its
  // attributes), the layering packet, a level's records and its attributes (seams included), a
  // normals packet. A budget of 1 lets a call pass one pause point.
  std::vector<std::pair<std::string, Stream>> streams;
  streams.push_back({"contraction and layering", make_stream()});
  {
    strata::Mesh m = meshgen::sphere(12, 16);
    meshgen::with_seams(m);
    streams.push_back({"seams", stream_of(strata::encode(m, strata::EncodeOptions{}))});
  }
  {
    strata::Mesh m = meshgen::sphere(24, 32);
    meshgen::with_attributes(m);
    strata::EncodeOptions o;
    strata::EncodeStats su;
    strata::encode(m, o, &su);  // (a bound below the finest level's attributes, as in the packet-bound tests)
    o.max_packet_bytes = std::max<size_t>(su.levels.back().attribute_bytes / 3, 2 * su.levels[0].connectivity_bytes + 512);
    streams.push_back({"normals packets", stream_of(strata::encode(m, o))});
    REQUIRE(streams.back().second.h.normal_packets > 0);
  }
  for (const auto& named : streams) {
    INFO(named.first);
    const Stream& s = named.second;
    const std::vector<PacketAt> ps = packets_of(s);
    Decoder dec(s.h);
    REQUIRE(strata_decoder_init(dec.mem, dec.size, &s.h, &dec.d) == STRATA_OK);
    size_t at = 0;
    // Feeds [at, end), stepping with a budget of 1 whenever the decoder waits; returns the
    // pauses.
    auto feed_to = [&](size_t end) {
      size_t paused = 0;
      for (int guard = 0;; ++guard) {
        REQUIRE(guard < 1000000);
        const strata_status st = strata_decoder_step_budget(dec.d, 1);
        REQUIRE(!strata_is_error(st));
        if (st == STRATA_IN_PROGRESS) ++paused;
        if (st == STRATA_END) break;
        if (st == STRATA_NEED_INPUT) {
          if (at == end) break;
          size_t used = 0;
          REQUIRE(!strata_is_error(strata_decoder_feed(dec.d, s.bytes.data() + at, end - at, &used)));
          at += used;
        }
      }
      return paused;
    };
    CHECK(feed_to(s.h.header_bytes) == 0);
    for (size_t i = 0; i < ps.size(); ++i) {
      INFO("packet " << i << " of type " << (int)ps[i].type << ", " << ps[i].bytes << " bytes");
      const size_t paused = feed_to(ps[i].end);
      const uint32_t vb = s.h.base_vertex_count;
      if (i == 0) CHECK(paused + 2 >= vb);  // (the seed of each component has no extra-edge unit)
      else if (i == 1) CHECK(paused + 1 >= vb);
      else CHECK(paused > 0);
    }
    CHECK(at == s.bytes.size());
  }
}

TEST_CASE("a seamed level's attribute section pauses under a work budget of 1", "[streaming]") {
  // Every level codes the wedge of every corner whose vertex has more than one: a unit each,
  // and the pass pauses between triangles. So with a budget of 1 a level's packet pauses at
  // least once per triangle that has such a corner, besides at least once per new vertex in
  // its records and once more in its values (each channel a unit per vertex).
  strata::Mesh m = meshgen::sphere(12, 16);
  meshgen::with_seams(m);
  const Stream s = stream_of(strata::encode(m, strata::EncodeOptions{}));
  REQUIRE((s.h.flags & STRATA_FLAG_WEDGES) != 0);
  Decoder dec(s.h);
  REQUIRE(strata_decoder_init(dec.mem, dec.size, &s.h, &dec.d) == STRATA_OK);
  const uint32_t W = s.h.output_vertex_count;
  std::vector<float> pos(3 * (size_t)W);
  std::vector<uint32_t> idx(3 * (size_t)s.h.triangle_count), src(W);
  strata_mesh_view v{};
  v.positions = pos.data();
  v.vertex_capacity = W;
  v.indices = idx.data();
  v.index_size = 4;
  v.triangle_capacity = s.h.triangle_count;
  v.source_vertices = src.data();
  size_t at = 0, paused = 0, checked = 0, prev_vertices = 0;
  for (int guard = 0;; ++guard) {
    REQUIRE(guard < 1000000);
    const strata_status st = strata_decoder_step_budget(dec.d, 1);
    REQUIRE(!strata_is_error(st));
    if (st == STRATA_END) break;
    if (st == STRATA_IN_PROGRESS) ++paused;
    if (st == STRATA_NEED_INPUT) {
      size_t used = 0;
      REQUIRE(at < s.bytes.size());
      REQUIRE(!strata_is_error(strata_decoder_feed(dec.d, s.bytes.data() + at, s.bytes.size() - at, &used)));
      at += used;
    }
    if (st != STRATA_LEVEL_READY) continue;
    REQUIRE(strata_decoder_export(dec.d, &v, nullptr) == STRATA_OK);
    std::vector<uint32_t> wedges(s.h.vertex_count, 0);
    for (uint32_t o = 0; o < v.vertex_count; ++o) ++wedges[src[o]];
    size_t seamed = 0;  // triangles with a corner whose vertex has several wedges
    for (uint32_t t = 0; t < v.triangle_count; ++t)
      seamed += wedges[src[idx[3 * t]]] > 1 || wedges[src[idx[3 * t + 1]]] > 1 || wedges[src[idx[3 * t + 2]]] > 1;
    const size_t vertices = (size_t)std::count_if(wedges.begin(), wedges.end(), [](uint32_t n) { return n > 0; });
    strata_progress pr{};
    REQUIRE(strata_decoder_progress(dec.d, &pr) == STRATA_OK);
    INFO("level " << pr.level << ": " << paused << " pauses, " << seamed << " triangles with seamed corners, "
                  << vertices - prev_vertices << " new vertices");
    if (pr.level > 0) {
      CHECK(paused >= seamed + 2 * (vertices - prev_vertices));
      ++checked;
    }
    paused = 0;
    prev_vertices = vertices;
  }
  CHECK(checked + 1 == s.h.level_count);
}

namespace {

// The prefixes of s, every byte at first and then every 1 / `sparse` of the way, fed in chunks:
// each gives the levels its packets complete (and the finest level again after each of its
// normals packets, header bit 20), and waits for more input until the end.
void check_prefixes(const Stream& s, size_t chunk, size_t sparse) {
  const std::vector<PacketAt> ps = packets_of(s);
  for (size_t n = 0; n <= s.bytes.size(); n += 1 + n / sparse) {
    INFO("prefix " << n);
    strata_status last;
    std::vector<Out> seen = run(s, {chunk}, n, &last);
    uint32_t expect = 0;
    for (const auto& l : s.levels) expect += l.end_offset <= n;
    for (const PacketAt& p : ps) expect += p.type == 6 && p.end <= n;
    CHECK(seen.size() == expect);
    CHECK(last == (n == s.bytes.size() ? STRATA_END : STRATA_NEED_INPUT));
  }
}

}  // namespace

TEST_CASE("every prefix gives the levels its packets complete", "[streaming]") { check_prefixes(make_stream(), 97, 64); }

TEST_CASE("the streaming workspace is exact", "[streaming]") {
  Stream s = make_stream();
  Decoder tight(s.h, 1);
  strata_decoder* d = nullptr;
  CHECK(strata_decoder_init(tight.mem, tight.size, &s.h, &d) == STRATA_E_WORKSPACE);
  Decoder ok(s.h);
  CHECK(strata_decoder_init(ok.mem, ok.size, &s.h, &d) == STRATA_OK);
  CHECK(strata_decoder_init((uint8_t*)ok.mem + 8, ok.size - 8, &s.h, &d) == STRATA_E_WORKSPACE);
}

TEST_CASE("streaming errors are sticky until reset", "[streaming]") {
  Stream s = make_stream();
  std::vector<uint8_t> bad = s.bytes;
  bad[s.levels[0].end_offset + 20] ^= 0x10;  // inside the first level packet
  Decoder dec(s.h);
  REQUIRE(strata_decoder_init(dec.mem, dec.size, &s.h, &dec.d) == STRATA_OK);
  size_t pos = 0;
  strata_status st = STRATA_NEED_INPUT;
  while (pos < bad.size()) {
    size_t used = 0;
    st = strata_decoder_feed(dec.d, bad.data() + pos, bad.size() - pos, &used);
    if (strata_is_error(st)) break;
    pos += used;
    st = strata_decoder_step(dec.d);
    while (st == STRATA_LEVEL_READY) st = strata_decoder_step(dec.d);
    if (strata_is_error(st)) break;
  }
  CHECK(st == STRATA_E_CHECKSUM);
  size_t used = 0;
  CHECK(strata_decoder_feed(dec.d, bad.data(), 1, &used) == STRATA_E_CHECKSUM);
  CHECK(strata_decoder_step(dec.d) == STRATA_E_CHECKSUM);
  strata_progress p;
  CHECK(strata_decoder_progress(dec.d, &p) == STRATA_E_CHECKSUM);
  CHECK(p.level == 0);
  // Reset, then the good stream decodes to the end.
  REQUIRE(strata_decoder_reset(dec.d) == STRATA_OK);
  pos = 0;
  for (int guard = 0; guard < 10000 && st != STRATA_END; ++guard) {
    st = strata_decoder_step(dec.d);
    if (st == STRATA_NEED_INPUT) {
      REQUIRE(strata_decoder_feed(dec.d, s.bytes.data() + pos, s.bytes.size() - pos, &used) == STRATA_OK);
      pos += used;
    }
  }
  CHECK(st == STRATA_END);
  CHECK(strata_decoder_progress(dec.d, &p) == STRATA_OK);
  CHECK(p.level + 1 == s.h.level_count);
  CHECK(p.bytes_consumed == s.bytes.size());
  CHECK(p.bytes_needed == 0);
  Out o = export_level(dec.d, s.h);
  CHECK(o.status == STRATA_OK);
  CHECK(o.idx.size() / 3 == s.h.triangle_count);
}

TEST_CASE("a stream whose header differs from the decoder's is refused", "[streaming]") {
  Stream s = make_stream();
  size_t used = 0;
  // Any field the decoder uses: the sizes, the level and triangle counts of the base, the grid.
  const std::vector<std::pair<const char*, void (*)(strata_header&)>> changes = {
      {"stream_bytes", [](strata_header& x) { x.stream_bytes += 1; }},
      {"level_count", [](strata_header& x) { x.level_count -= 1; }},
      {"base_triangle_count", [](strata_header& x) { x.base_triangle_count -= 1; }},
      {"position_bits", [](strata_header& x) { x.position_bits -= 1; }},
      {"position_step", [](strata_header& x) { x.position_step *= 2; }},
      {"position_min", [](strata_header& x) { x.position_min[2] += 1; }},
  };
  for (const auto& c : changes) {
    INFO(c.first);
    strata_header other = s.h;
    c.second(other);
    Decoder dec(other);
    REQUIRE(strata_decoder_init(dec.mem, dec.size, &other, &dec.d) == STRATA_OK);
    REQUIRE(strata_decoder_feed(dec.d, s.bytes.data(), s.bytes.size(), &used) == STRATA_OK);
    CHECK(strata_decoder_step(dec.d) == STRATA_E_ARG);
  }
  // The same packet count split otherwise: one normals packet fewer, one layering part more.
  strata::Mesh m;
  meshgen::append(m, meshgen::sphere(40, 60));
  meshgen::append(m, meshgen::genus3(), 4, 0, 0);
  meshgen::with_attributes(m, false, true, false);
  strata::EncodeOptions o;
  o.max_packet_bytes = 300;
  const Stream b = stream_of(strata::encode(m, o));
  REQUIRE((b.h.flags & STRATA_FLAG_NORMAL_PARTS) != 0);
  REQUIRE((b.h.flags & STRATA_FLAG_LAYERING_PARTS) != 0);
  REQUIRE(b.h.normal_packets >= 2);
  strata_header shifted = b.h;
  shifted.normal_packets -= 1;
  Decoder d2(shifted);
  REQUIRE(strata_decoder_init(d2.mem, d2.size, &shifted, &d2.d) == STRATA_OK);
  REQUIRE(strata_decoder_feed(d2.d, b.bytes.data(), b.bytes.size(), &used) == STRATA_OK);
  CHECK(strata_decoder_step(d2.d) == STRATA_E_ARG);
}

TEST_CASE("a static workspace sized from limits decodes every stream within them", "[streaming]") {
  Stream s = make_stream();
  strata_limits lim{s.h.vertex_count, s.h.triangle_count, s.h.max_packet_bytes};
  size_t bound = 0, exact = 0;
  REQUIRE(strata_workspace_bound(&lim, &bound) == STRATA_OK);
  REQUIRE(strata_decoder_workspace_size(&s.h, &exact) == STRATA_OK);
  CHECK(exact <= bound);
  CHECK(bound <= STRATA_WORKSPACE_BOUND(lim.max_vertices, lim.max_triangles, lim.max_packet_bytes));
  CHECK(strata_check_limits(&s.h, &lim) == STRATA_OK);
  {
    // A stream with seams and the wedge history (format 2.13: 3T more bytes) is within the
    // bound of its own counts too.
    strata::Mesh m = meshgen::sphere(12, 16);
    meshgen::with_seams(m);
    const Stream w = stream_of(strata::encode(m, strata::EncodeOptions{}));
    REQUIRE((w.h.flags & STRATA_FLAG_WEDGE_HISTORY) != 0);
    strata_limits wl{w.h.output_vertex_count, w.h.triangle_count, w.h.max_packet_bytes};
    size_t wb = 0, we = 0;
    REQUIRE(strata_workspace_bound(&wl, &wb) == STRATA_OK);
    REQUIRE(strata_decoder_workspace_size(&w.h, &we) == STRATA_OK);
    CHECK(we <= wb);
    // And the stream's header with every count the limits allow at its largest.
    strata_header big = w.h;
    big.vertex_count = big.base_vertex_count = big.contour_count = big.base_contour_count = wl.max_vertices;
    big.base_triangle_count = wl.max_triangles;
    big.extra_edges = 3 * wl.max_triangles;
    big.output_vertex_count = wl.max_vertices;
    big.flags |= STRATA_FLAG_COLORS | STRATA_FLAG_COLOR_ALPHA | STRATA_FLAG_UVS;
    REQUIRE((big.flags & STRATA_FLAG_NORMALS_LAST) != 0);  // (4V: the normals of the level before)
    size_t wbig = 0;
    REQUIRE(strata_decoder_workspace_size(&big, &wbig) == STRATA_OK);
    CHECK(wbig <= wb);
  }
  strata_limits small = lim;
  small.max_triangles -= 1;
  CHECK(strata_check_limits(&s.h, &small) == STRATA_E_LIMIT);
  // The compile-time bound holds over a range of sizes.
  for (uint32_t v = 3; v < (1u << 22); v = v * 3 + 1)
    for (uint32_t k = 1; k <= 3; ++k) {
      strata_limits l{v, 2 * v * k, 1u << 16};
      size_t b = 0;
      REQUIRE(strata_workspace_bound(&l, &b) == STRATA_OK);
      CHECK(b <= STRATA_WORKSPACE_BOUND(l.max_vertices, l.max_triangles, l.max_packet_bytes));
    }
  // A decoder in a buffer of exactly the bound decodes the stream to the end.
  void* mem = std::aligned_alloc(STRATA_WORKSPACE_ALIGN, (bound + 15) & ~(size_t)15);
  strata_decoder* d = nullptr;
  REQUIRE(strata_decoder_init(mem, bound, &s.h, &d) == STRATA_OK);
  size_t used = 0;
  REQUIRE(strata_decoder_feed(d, s.bytes.data(), s.bytes.size(), &used) == STRATA_OK);
  size_t pos = used;
  strata_status st = STRATA_OK;
  for (int guard = 0; guard < 10000; ++guard) {
    st = strata_decoder_step(d);
    if (st == STRATA_END || strata_is_error(st)) break;
    if (st == STRATA_NEED_INPUT) {
      REQUIRE(strata_decoder_feed(d, s.bytes.data() + pos, s.bytes.size() - pos, &used) == STRATA_OK);
      pos += used;
    }
  }
  CHECK(st == STRATA_END);
  std::free(mem);
}


TEST_CASE("a packet bound cuts the levels until every packet fits", "[streaming][packets]") {
  strata::Mesh shapes;
  meshgen::append(shapes, meshgen::sphere(40, 60));
  meshgen::append(shapes, meshgen::genus3(), 4, 0, 0);
  meshgen::append(shapes, meshgen::fins(), 0, 4, 0);
  strata::Mesh attr = meshgen::sphere(40, 60);
  meshgen::with_attributes(attr);  // colors, normals, uvs
  std::vector<Case> cases;
  cases.push_back({"positions", &shapes, {}});
  const strata::Mesh sphere = meshgen::sphere(40, 60);
  cases.push_back({"layering levels only", &sphere, {}});
  cases.back().o.preserve_topology = true;
  cases.push_back({"attributes, coarse normals coded", &attr, {}});
  cases.back().o.coarse_normals_coded = true;
  if (strata::encoder_has_zstd()) {
    cases.push_back({"attributes, zstd", &attr, cases.back().o});
    cases.back().o.entropy = strata::EncodeOptions::Entropy::zstd;
  }
  size_t layering_cut = 0;  // cases whose layering packet the bound cut
  for (Case& c : cases) {
    INFO(c.name);
    strata::EncodeStats su, sb;
    const Stream u = stream_of(strata::encode(*c.m, c.o, &su));
    REQUIRE(su.max_packet_bytes == u.h.max_packet_bytes);
    // A third of the largest packet, above the base packets.
    size_t floor_bytes = 256, layering_bytes = 0;
    {
      for (const PacketAt& p : packets_of(u)) {
        if (p.type == 1 || p.type == 2) floor_bytes = std::max<size_t>(floor_bytes, p.bytes);  // the base
        if (p.type == 5) layering_bytes = p.bytes;
      }
      // and above what the encoder cannot cut: a level of one record
      for (const strata::LevelStats& l : su.levels)
        if (l.records == 1)
          floor_bytes = std::max(floor_bytes, l.connectivity_bytes + l.geometry_bytes + l.attribute_bytes + 40);
    }
    const size_t N = std::max<size_t>(floor_bytes + 64, su.max_packet_bytes / 3);
    INFO("bound " << N << ", unbounded largest packet " << su.max_packet_bytes);
    REQUIRE(N < su.max_packet_bytes);
    c.o.max_packet_bytes = N;
    const Stream b = stream_of(testutil::check_round_trip(*c.m, c.o, &sb));  // the finest level exact
    CHECK(b.h.max_packet_bytes <= N);
    // A layering packet over the bound comes in parts (format 2.11).
    CHECK(((b.h.flags & STRATA_FLAG_LAYERING_PARTS) != 0) == (layering_bytes > N));
    if (layering_bytes > N) CHECK(b.h.packet_count > 2 + b.h.level_count);
    CHECK(b.h.version_minor == ((b.h.flags & STRATA_FLAG_LAYERING_PARTS) ? 11u : u.h.version_minor));
    layering_cut += layering_bytes > N;
    // With preserve_topology the bound cuts an inter-layer round into parts too.
    size_t inter_u = 0, inter_b = 0;
    for (const strata::LevelStats& l : su.levels) inter_u += l.inter_rounds;
    for (const strata::LevelStats& l : sb.levels) inter_b += l.inter_rounds;
    if (c.o.preserve_topology) CHECK(inter_b > inter_u);
    CHECK(sb.max_packet_bytes == b.h.max_packet_bytes);
    CHECK(b.h.level_count > u.h.level_count);
    CHECK(b.h.triangle_count == u.h.triangle_count);
    // The cost: the framing of the extra levels, and with zstd their frames' headers and
    // smaller windows.
    const bool z = c.o.entropy == strata::EncodeOptions::Entropy::zstd;
    INFO(c.name << ": " << u.h.level_count << " -> " << b.h.level_count << " levels, " << u.bytes.size() << " -> "
                << b.bytes.size() << " bytes");
    CHECK((double)b.bytes.size() <= (double)u.bytes.size() * (z ? 1.12 : 1.04));
    // Streaming: every prefix gives the levels its packets complete, and every level equals
    // its one-shot decode under a small work budget.
    check_prefixes(b, 61, 12);
    run_budget(b.bytes, 50);
  }
  CHECK(layering_cut >= 1);
}

TEST_CASE("a packet bound the encoder cannot keep is an error that names the packet", "[streaming][packets]") {
  const strata::Mesh m = meshgen::sphere(40, 60);
  strata::EncodeOptions o;
  o.max_packet_bytes = 255;
  REQUIRE_THROWS_WITH(strata::encode(m, o), Catch::Contains("at least 256"));
  o.max_packet_bytes = 256;
  o.progressive = false;  // single-rate: one base packet holds the mesh
  REQUIRE_THROWS_WITH(strata::encode(m, o), Catch::Contains("the base") && Catch::Contains("single-rate"));
  // Seams without the wedge history (2.12's corners): every level's attribute section codes the
  // wedge of each of its corners from its neighbours alone, so such a level is not cut. With the history
  // (the default) the same bound cuts the level, and every packet fits.
  strata::EncodeStats st;
  strata::Mesh s = meshgen::sphere(30, 40);
  meshgen::with_seams(s);
  strata::EncodeOptions so;
  so.coarse_normals_coded = true;
  so.wedge_history = false;
  strata::encode(s, so, &st);
  so.max_packet_bytes = st.levels.back().attribute_bytes - 64;
  REQUIRE_THROWS_WITH(strata::encode(s, so), Catch::Contains("every level codes the wedge"));
  so.wedge_history = true;
  strata::EncodeStats sh;
  const std::vector<uint8_t> cut = testutil::check_round_trip(s, so, &sh);
  for (const PacketAt& p : packets_of(stream_of(cut))) CHECK(p.bytes <= so.max_packet_bytes);
  CHECK(sh.levels.size() > st.levels.size());
}

TEST_CASE("a zstd layering packet over the bound is cut even when its range section fits", "[streaming][packets]") {
  if (!strata::encoder_has_zstd()) return;
  strata::Mesh m;
  meshgen::append(m, meshgen::sphere(40, 60));
  meshgen::append(m, meshgen::genus3(), 4, 0, 0);
  strata::EncodeOptions o;
  strata::EncodeStats sr, sz;
  strata::encode(m, o, &sr);
  o.entropy = strata::EncodeOptions::Entropy::zstd;
  strata::encode(m, o, &sz);
  // A bound whose first pass keeps the range-coded section whole (it fits 97% of the bound)
  // while the zstd frame of the same section does not fit the bound.
  const double fit = (double)sr.layering_bytes / 0.97;
  INFO("layering packet: " << sr.layering_bytes << " bytes range coded, " << sz.layering_bytes << " in zstd");
  REQUIRE((double)sz.layering_bytes > fit + 8);
  o.max_packet_bytes = (size_t)((fit + (double)sz.layering_bytes) / 2);
  REQUIRE(o.max_packet_bytes >= 256);
  strata::EncodeStats sb;
  const Stream b = stream_of(testutil::check_round_trip(m, o, &sb));
  CHECK(b.h.max_packet_bytes <= o.max_packet_bytes);
  CHECK((b.h.flags & STRATA_FLAG_LAYERING_PARTS) != 0);
  CHECK(sb.encode_passes >= 2);
}

TEST_CASE("every bound that cuts the layering packet gives a stream that decodes", "[streaming][packets]") {
  // Bounds from the layering packet's size down to the least one: the parts' rank counts
  // take many values, powers of two among them (the last part's count once needed one bit
  // more than it was given: the decoder read a count of 0).
  strata::Mesh m;
  meshgen::append(m, meshgen::sphere(40, 60));
  meshgen::append(m, meshgen::genus3(), 4, 0, 0);
  strata::EncodeOptions o;
  strata::EncodeStats su;
  strata::encode(m, o, &su);
  REQUIRE(su.layering_bytes > 400);
  size_t cut = 0;
  for (size_t N = su.layering_bytes - 1; N >= 256; N -= 3) {
    INFO("bound " << N);
    o.max_packet_bytes = N;
    strata::EncodeStats sb;
    std::vector<uint8_t> bytes;
    REQUIRE_NOTHROW(bytes = strata::encode(m, o, &sb));  // (the encoder decodes its stream to verify it)
    const Stream b = stream_of(bytes);
    CHECK(b.h.max_packet_bytes <= N);
    cut += (b.h.flags & STRATA_FLAG_LAYERING_PARTS) != 0;
  }
  CHECK(cut > 20);
}

TEST_CASE("a packet bound puts the finest level's normals into normals packets", "[streaming][packets]") {
  // Normals at the finest level (the default): the finest level's packet would hold every
  // vertex's normal. Under a bound of a third of that section, its packet shows the computed
  // normals and the coded ones come after it in normals packets (format 2.12).
  strata::Mesh normals = meshgen::sphere(40, 60);
  meshgen::with_attributes(normals, false, true, false);
  strata::Mesh all = meshgen::sphere(40, 60);
  meshgen::with_attributes(all);  // colors, normals, uvs
  std::vector<Case> cases;
  cases.push_back({"normals", &normals, {}});
  cases.push_back({"colors, normals, uvs", &all, {}});
  cases.push_back({"layering levels only", &all, {}});
  cases.back().o.preserve_topology = true;
  // A fixed uv predictor (the fit one) leaves the normals to the mean: their packets too (the
  // encoder found no predictor for them and made one packet of every normal).
  cases.push_back({"colors, normals, uvs, --attribute-predictor 9", &all, {}});
  cases.back().o.attribute_predictor = 9;
  if (strata::encoder_has_zstd()) {
    cases.push_back({"colors, normals, uvs, zstd", &all, {}});
    cases.back().o.entropy = strata::EncodeOptions::Entropy::zstd;
  }
  for (Case& c : cases) {
    INFO(c.name);
    strata::EncodeStats su, sb;
    const Stream u = stream_of(strata::encode(*c.m, c.o, &su));
    REQUIRE((u.h.flags & STRATA_FLAG_NORMALS_LAST) != 0);
    REQUIRE((u.h.flags & STRATA_FLAG_NORMAL_PARTS) == 0);
    CHECK(u.h.normal_packets == 0);
    const size_t finest = su.levels.back().attribute_bytes;
    // (zstd frames of a few hundred bytes compress little: a bound of 60% of the section there)
    const bool z = c.o.entropy == strata::EncodeOptions::Entropy::zstd;
    c.o.max_packet_bytes = std::max<size_t>(z ? finest * 3 / 5 : finest / 3, 2 * su.levels[0].connectivity_bytes + 512);
    INFO("bound " << c.o.max_packet_bytes << ", the finest level's attribute section " << finest);
    REQUIRE(c.o.max_packet_bytes < finest);
    const Stream b = stream_of(testutil::check_round_trip(*c.m, c.o, &sb));  // attributes included
    CHECK(b.h.max_packet_bytes <= c.o.max_packet_bytes);
    REQUIRE((b.h.flags & STRATA_FLAG_NORMAL_PARTS) != 0);
    CHECK(b.h.version_minor == 12);
    CHECK(b.h.normal_packets >= 3);
    CHECK(sb.normal_packets == b.h.normal_packets);
    // They come last, after the finest level's packet, and strata_level_info counts them in
    // its attributes.
    const std::vector<PacketAt> ps = packets_of(b);
    size_t normal_bytes = 0;
    for (size_t i = 0; i < ps.size(); ++i) {
      const bool tail = i + b.h.normal_packets >= ps.size();
      CHECK((ps[i].type == 6) == tail);
      if (tail) normal_bytes += ps[i].bytes;
    }
    CHECK(b.levels.back().end_offset == ps[ps.size() - 1 - b.h.normal_packets].end);
    for (size_t k = 0; k < b.levels.size(); ++k) CHECK(sb.levels[k].bytes == b.levels[k].end_offset);
    CHECK(b.levels.back().attribute_bytes > normal_bytes);
    // The cost: a count per packet and the parts' own coder ends (with zstd their frames), and
    // the levels the bound cuts.
    INFO(u.bytes.size() << " -> " << b.bytes.size() << " bytes, " << b.h.normal_packets << " normals packets");
    CHECK((double)b.bytes.size() <= (double)u.bytes.size() * (z ? 1.12 : 1.04));
    // A stream cut after the finest level's packet gives the finest level with its computed
    // normals, as a level before it shows its own; each normals packet then brings its run.
    const size_t cut = ps[ps.size() - 1 - b.h.normal_packets].end;
    const testutil::Decoded computed = testutil::decode(b.bytes, cut, STRATA_ALL_LEVELS, true);
    const testutil::Decoded coded = testutil::decode(b.bytes, b.bytes.size());
    REQUIRE(computed.status == STRATA_OK);
    REQUIRE(coded.status == STRATA_OK);
    CHECK(computed.res.level + 1 == b.h.level_count);
    CHECK(computed.indices == coded.indices);
    CHECK(computed.positions == coded.positions);
    CHECK(computed.normals != coded.normals);
    CHECK(coded.first_new == 0);  // (the first normals packet starts at vertex 0)
    check_prefixes(b, 61, 12);
    run_budget(b.bytes, 50);
  }
  // Without its last normals packet a stream is a prefix: the finest level with the normals
  // of the packets before (partial), else truncated. With the header saying one packet fewer,
  // the last one there does not end at the last vertex: corrupt.
  strata::EncodeOptions o;
  o.max_packet_bytes = 600;
  const Stream b = stream_of(strata::encode(normals, o));
  REQUIRE(b.h.normal_packets >= 2);
  const std::vector<PacketAt> ps = packets_of(b);
  std::vector<uint8_t> dropped(b.bytes.begin(), b.bytes.begin() + (long)ps[ps.size() - 2].end);
  CHECK(testutil::decode(dropped, dropped.size(), STRATA_ALL_LEVELS, true).status == STRATA_OK);
  CHECK(testutil::decode(dropped, dropped.size()).status == STRATA_E_TRUNCATED);
  strata::Header g;
  REQUIRE(strata::header_read(b.bytes.data(), b.bytes.size(), &g) == STRATA_OK);
  g.normal_packets -= 1;
  std::vector<uint8_t> fewer(strata::kMaxHeaderBytes);
  for (int pass = 0; pass < 2; ++pass) {  // stream_bytes counts the header, whose size it may change
    fewer.resize(strata::kMaxHeaderBytes);
    fewer.resize(strata::header_write(g, fewer.data()));
    g.stream_bytes = fewer.size() + (dropped.size() - b.h.header_bytes);
  }
  fewer.insert(fewer.end(), dropped.begin() + b.h.header_bytes, dropped.end());
  CHECK(testutil::decode(fewer, fewer.size()).status == STRATA_E_CORRUPT);
}

TEST_CASE("a strict decode of any level equals the decode that computes every level's normals", "[streaming][normals]") {
  // With normals at the finest level a strict one-shot decode computes the computed normals of
  // the level it exports and of the one before it only (no section reads them); a partial
  // decode, like the streaming decoder, computes every level's. The outputs must not differ.
  strata::Mesh m = meshgen::sphere(24, 32);
  meshgen::with_attributes(m);
  strata::Mesh s = meshgen::sphere(12, 16);
  meshgen::with_seams(s);
  strata::EncodeOptions bound;
  bound.max_packet_bytes = 400;
  const std::vector<std::pair<std::string, std::vector<uint8_t>>> streams = {
      {"attributes", strata::encode(m, strata::EncodeOptions{})},
      {"normals packets", strata::encode(m, bound)},
      {"seams", strata::encode(s, strata::EncodeOptions{})}};
  for (const auto& st : streams) {
    INFO(st.first);
    const Stream b = stream_of(st.second);
    REQUIRE((b.h.flags & STRATA_FLAG_NORMALS_LAST) != 0);
    REQUIRE(((b.h.flags & STRATA_FLAG_NORMAL_PARTS) != 0) == (st.first == std::string("normals packets")));
    for (uint32_t k = 0; k < b.h.level_count; ++k) {
      INFO("level " << k);
      const uint32_t fill = 0xA5A5A5A5u;
      const testutil::Decoded strict = testutil::decode(b.bytes, b.bytes.size(), k, false, &fill);
      const testutil::Decoded all = testutil::decode(b.bytes, b.bytes.size(), k, true);
      testutil::same_decode(strict, all);
    }
  }
}
