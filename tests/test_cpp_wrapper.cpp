// The header-only C++17 wrapper strata/decoder.hpp: Status mirrors strata_status, and
// decode<Index> maps onto strata_decode with index_size = sizeof(Index).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "meshgen.hpp"
#include "strata/decoder.hpp"
#include "strata/encoder.hpp"

namespace {

// The scoped enum carries the C values exactly.
static_assert(static_cast<int32_t>(strata::Status::ok) == STRATA_OK, "");
static_assert(static_cast<int32_t>(strata::Status::need_input) == STRATA_NEED_INPUT, "");
static_assert(static_cast<int32_t>(strata::Status::level_ready) == STRATA_LEVEL_READY, "");
static_assert(static_cast<int32_t>(strata::Status::end) == STRATA_END, "");
static_assert(static_cast<int32_t>(strata::Status::e_arg) == STRATA_E_ARG, "");
static_assert(static_cast<int32_t>(strata::Status::e_state) == STRATA_E_STATE, "");
static_assert(static_cast<int32_t>(strata::Status::e_magic) == STRATA_E_MAGIC, "");
static_assert(static_cast<int32_t>(strata::Status::e_version) == STRATA_E_VERSION, "");
static_assert(static_cast<int32_t>(strata::Status::e_corrupt) == STRATA_E_CORRUPT, "");
static_assert(static_cast<int32_t>(strata::Status::e_checksum) == STRATA_E_CHECKSUM, "");
static_assert(static_cast<int32_t>(strata::Status::e_limit) == STRATA_E_LIMIT, "");
static_assert(static_cast<int32_t>(strata::Status::e_workspace) == STRATA_E_WORKSPACE, "");
static_assert(static_cast<int32_t>(strata::Status::e_output) == STRATA_E_OUTPUT, "");
static_assert(static_cast<int32_t>(strata::Status::e_truncated) == STRATA_E_TRUNCATED, "");
static_assert(static_cast<int32_t>(strata::Status::e_unsupported) == STRATA_E_UNSUPPORTED, "");
static_assert(!strata::is_error(strata::Status::ok) && !strata::is_error(strata::Status::end), "");
static_assert(strata::is_error(strata::Status::e_output) && strata::is_error(strata::Status::e_unsupported), "");
static_assert(sizeof(strata::MeshView<uint16_t>) > 0 && sizeof(strata::MeshView<uint32_t>) > 0, "");

// A workspace aligned to STRATA_WORKSPACE_ALIGN, with room to misalign it on purpose.
struct Workspace {
  std::vector<unsigned char> bytes;
  explicit Workspace(size_t n) : bytes(n + 2 * STRATA_WORKSPACE_ALIGN) {}
  void* aligned(size_t offset = 0) {
    uintptr_t p = (uintptr_t)bytes.data();
    p = (p + STRATA_WORKSPACE_ALIGN - 1) & ~(uintptr_t)(STRATA_WORKSPACE_ALIGN - 1);
    return (void*)(p + offset);
  }
};

struct Stream {
  std::vector<uint8_t> bytes;
  strata::Header h{};
  size_t ws_size = 0;
};

Stream make_stream(const strata::Mesh& mesh) {
  Stream s;
  s.bytes = strata::encode(mesh, strata::EncodeOptions{});
  size_t need = 0;
  REQUIRE(strata::peek_header(s.bytes.data(), s.bytes.size(), s.h, need) == strata::Status::ok);
  REQUIRE(strata::workspace_size(s.h, s.ws_size) == strata::Status::ok);
  return s;
}

template <class Index>
struct Output {
  std::vector<float> positions;
  std::vector<Index> indices;
  strata::MeshView<Index> view;
  Output(uint32_t vertices, uint32_t triangles) : positions(3 * (size_t)vertices), indices(3 * (size_t)triangles) {
    view.positions = positions.data();
    view.vertex_capacity = vertices;
    view.indices = indices.data();
    view.triangle_capacity = triangles;
  }
};

// The C API's result for the same stream, as the reference.
struct Reference {
  std::vector<float> positions;
  std::vector<uint32_t> indices;
};
Reference decode_c(Stream& s) {
  Reference r;
  r.positions.resize(3 * (size_t)s.h.vertex_count);
  r.indices.resize(3 * (size_t)s.h.triangle_count);
  Workspace ws(s.ws_size);
  strata_mesh_view v{};
  v.positions = r.positions.data();
  v.vertex_capacity = s.h.vertex_count;
  v.indices = r.indices.data();
  v.index_size = 4;
  v.triangle_capacity = s.h.triangle_count;
  REQUIRE(strata_decode(s.bytes.data(), s.bytes.size(), ws.aligned(), s.ws_size, &v) == STRATA_OK);
  return r;
}

template <class Index>
void check_decode(Stream& s, const Reference& ref) {
  Workspace ws(s.ws_size);
  Output<Index> out(s.h.vertex_count, s.h.triangle_count);
  REQUIRE(strata::decode(s.bytes.data(), s.bytes.size(), ws.aligned(), s.ws_size, out.view) == strata::Status::ok);
  CHECK(out.view.vertex_count == s.h.vertex_count);
  CHECK(out.view.triangle_count == s.h.triangle_count);
  CHECK(out.positions == ref.positions);
  std::vector<uint32_t> widened(out.indices.begin(), out.indices.end());
  CHECK(widened == ref.indices);
}

}  // namespace

TEST_CASE("the wrapper decodes with 16- and 32-bit indices", "[wrapper]") {
  strata::Mesh mesh = meshgen::sphere(10, 14);
  Stream s = make_stream(mesh);
  CHECK(s.h.vertex_count == mesh.vertex_count());
  CHECK(s.h.triangle_count == mesh.triangle_count());
  Reference ref = decode_c(s);
  check_decode<uint16_t>(s, ref);
  check_decode<uint32_t>(s, ref);
}

TEST_CASE("the wrapper copies the quantized positions out", "[wrapper]") {
  Stream s = make_stream(meshgen::genus3());
  Reference ref = decode_c(s);
  Workspace ws(s.ws_size);
  Output<uint16_t> out(s.h.vertex_count, s.h.triangle_count);
  std::vector<uint16_t> q(3 * (size_t)s.h.vertex_count);
  REQUIRE(strata::decode_quantized(s.bytes.data(), s.bytes.size(), ws.aligned(), s.ws_size, out.view, q.data()) ==
          strata::Status::ok);
  CHECK(out.positions == ref.positions);
  for (size_t i = 0; i < q.size(); ++i)
    CHECK(out.positions[i] == s.h.position_min[i % 3] + (float)q[i] * s.h.position_step);
}

TEST_CASE("the wrapper reports STRATA_E_OUTPUT and STRATA_E_WORKSPACE as Status values", "[wrapper]") {
  Stream s = make_stream(meshgen::grid_with_holes(6, {{2, 3}}));
  const uint32_t V = s.h.vertex_count, T = s.h.triangle_count;
  Workspace ws(s.ws_size);

  SECTION("one triangle too few") {
    Output<uint32_t> out(V, T - 1);
    strata::Status st = strata::decode(s.bytes.data(), s.bytes.size(), ws.aligned(), s.ws_size, out.view);
    CHECK(st == strata::Status::e_output);
    CHECK(strata::is_error(st));
    CHECK(std::string(strata::status_name(st)) == "STRATA_E_OUTPUT");
    CHECK(out.view.vertex_count == V);  // the counts that are needed
    CHECK(out.view.triangle_count == T);
  }
  SECTION("one vertex too few") {
    Output<uint16_t> out(V - 1, T);
    CHECK(strata::decode(s.bytes.data(), s.bytes.size(), ws.aligned(), s.ws_size, out.view) == strata::Status::e_output);
    CHECK(out.view.vertex_count == V);
    CHECK(out.view.triangle_count == T);
  }
  SECTION("no index buffer") {
    Output<uint16_t> out(V, T);
    out.view.indices = nullptr;
    CHECK(strata::decode(s.bytes.data(), s.bytes.size(), ws.aligned(), s.ws_size, out.view) == strata::Status::e_output);
  }
  SECTION("a workspace one byte too small") {
    Output<uint32_t> out(V, T);
    strata::Status st = strata::decode(s.bytes.data(), s.bytes.size(), ws.aligned(), s.ws_size - 1, out.view);
    CHECK(st == strata::Status::e_workspace);
    CHECK(std::string(strata::status_name(st)) == "STRATA_E_WORKSPACE");
    CHECK(strata::decode(s.bytes.data(), s.bytes.size(), ws.aligned(), s.ws_size, out.view) == strata::Status::ok);
  }
  SECTION("a misaligned workspace") {
    Output<uint16_t> out(V, T);
    CHECK(strata::decode(s.bytes.data(), s.bytes.size(), ws.aligned(4), s.ws_size, out.view) ==
          strata::Status::e_workspace);
  }
}

TEST_CASE("the wrapper reports header statuses", "[wrapper]") {
  Stream s = make_stream(meshgen::one_triangle());
  strata::Header h{};
  size_t need = 0;
  CHECK(strata::peek_header(s.bytes.data(), 10, h, need) == strata::Status::need_input);
  CHECK(need > 10);
  CHECK(need <= STRATA_HEADER_BYTES);
  CHECK_FALSE(strata::is_error(strata::Status::need_input));

  std::vector<uint8_t> bad = s.bytes;
  bad[0] ^= 0xff;
  strata::Status st = strata::peek_header(bad.data(), bad.size(), h, need);
  CHECK(st == strata::Status::e_magic);
  CHECK(std::string(strata::status_name(st)) == "STRATA_E_MAGIC");

  Workspace ws(s.ws_size);
  Output<uint32_t> out(3, 1);
  CHECK(strata::decode(s.bytes.data(), s.bytes.size() - 1, ws.aligned(), s.ws_size, out.view) !=
        strata::Status::ok);
  CHECK(strata::to_status(STRATA_E_CORRUPT) == strata::Status::e_corrupt);
  CHECK(strata::to_c(strata::Status::e_limit) == STRATA_E_LIMIT);
}

TEST_CASE("the wrapper refuses 16-bit indices above 65536 vertices", "[wrapper]") {
  strata::Mesh mesh = meshgen::grid_with_holes(256, {});  // 257 * 257 = 66049 vertices
  Stream s = make_stream(mesh);
  REQUIRE(s.h.vertex_count > 65536u);
  Workspace ws(s.ws_size);
  Output<uint16_t> narrow(s.h.vertex_count, s.h.triangle_count);
  CHECK(strata::decode(s.bytes.data(), s.bytes.size(), ws.aligned(), s.ws_size, narrow.view) ==
        strata::Status::e_output);
  Output<uint32_t> wide(s.h.vertex_count, s.h.triangle_count);
  CHECK(strata::decode(s.bytes.data(), s.bytes.size(), ws.aligned(), s.ws_size, wide.view) == strata::Status::ok);
  CHECK(wide.view.vertex_count == s.h.vertex_count);
}

TEST_CASE("the wrapper streams and decodes chosen levels", "[wrapper]") {
  strata::Mesh m = meshgen::sphere(20, 24);
  std::vector<uint8_t> s = strata::encode(m, strata::EncodeOptions{});
  strata::Header h;
  size_t need = 0, ws = 0;
  REQUIRE(strata::peek_header(s.data(), s.size(), h, need) == strata::Status::ok);
  REQUIRE(strata::StreamDecoder::workspace_size(h, ws) == strata::Status::ok);
  std::vector<uint8_t> mem(ws + STRATA_WORKSPACE_ALIGN);
  void* aligned = (void*)(((uintptr_t)mem.data() + STRATA_WORKSPACE_ALIGN - 1) & ~(uintptr_t)(STRATA_WORKSPACE_ALIGN - 1));
  std::vector<float> pos(3 * (size_t)h.vertex_count);
  std::vector<uint32_t> idx(3 * (size_t)h.triangle_count);
  strata::MeshView<uint32_t> view;
  view.positions = pos.data();
  view.vertex_capacity = h.vertex_count;
  view.indices = idx.data();
  view.triangle_capacity = h.triangle_count;
  strata::StreamDecoder dec;
  REQUIRE(dec.init(aligned, ws, h) == strata::Status::ok);
  size_t fed = 0;
  uint32_t levels = 0;
  strata::Status st = strata::Status::need_input;
  for (int guard = 0; guard < 100000 && st != strata::Status::end; ++guard) {
    st = dec.step();
    if (st == strata::Status::level_ready) {
      REQUIRE(dec.export_level(view) == strata::Status::ok);
      ++levels;
    } else if (st == strata::Status::need_input) {
      size_t used = 0;
      REQUIRE(dec.feed(s.data() + fed, std::min<size_t>(100, s.size() - fed), used) == strata::Status::ok);
      fed += used;
    } else {
      REQUIRE(st == strata::Status::end);
    }
  }
  CHECK(levels == h.level_count);
  CHECK(view.triangle_count == h.triangle_count);
  // decode_level: level 1 of the same stream, one-shot.
  size_t ws1 = 0;
  REQUIRE(strata::workspace_size(h, ws1) == strata::Status::ok);
  uint32_t reached = 99;
  REQUIRE(strata::decode_level(s.data(), s.size(), aligned, ws1, 1, false, view, &reached) == strata::Status::ok);
  CHECK(reached == 1);
  CHECK(view.first_new_vertex < view.vertex_count);
}
