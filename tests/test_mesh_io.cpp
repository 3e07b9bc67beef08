// Tests of the mesh file readers and writers (encoder/src/mesh_io.cpp).
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "strata/mesh.hpp"

#ifndef STRATA_TEST_DATA_DIR
#error "STRATA_TEST_DATA_DIR must name tests/data"
#endif

namespace fs = std::filesystem;
using namespace strata;

namespace {

const std::string kData = STRATA_TEST_DATA_DIR;

struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("strata_mesh_io_" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  REQUIRE(f.good());
}

Mesh parse_text(const std::string& text, MeshFormat format, const std::string& name, LoadReport* report = nullptr) {
  return parse_mesh(reinterpret_cast<const uint8_t*>(text.data()), text.size(), format, name, report);
}

// The message of the MeshError `f` throws (fails the test if it throws nothing else).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const MeshError& e) {
    return e.what();
  }
  FAIL("no MeshError thrown");
  return {};
}

bool has_note(const LoadReport& r, const std::string& part) {
  for (auto& n : r.notes)
    if (n.find(part) != std::string::npos) return true;
  return false;
}

// Deterministic floats with arbitrary bits over a wide range of magnitudes.
struct Rng {
  uint64_t s;
  explicit Rng(uint64_t seed) : s(seed) {}
  uint32_t next() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<uint32_t>(s >> 33);
  }
  float unit() { return static_cast<float>(next()) / 2147483648.0f; }  // [0,1)
  float wide() {
    float m = unit() * 2 - 1;
    int e = static_cast<int>(next() % 40) - 20;
    return std::ldexp(m, e);
  }
};

enum Attrs { kNoAttrs = 0, kColors = 1, kNormals = 2, kUvs = 4, kAlpha = 8 };

// An n x n vertex grid of triangles with optional per-vertex attributes.
Mesh make_grid(int n, int attrs, uint64_t seed = 1) {
  Rng r(seed);
  Mesh m;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      m.positions.push_back(static_cast<float>(x) + r.unit() * 0.5f);
      m.positions.push_back(static_cast<float>(y) - r.unit() * 0.5f);
      m.positions.push_back(r.wide());
    }
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      uint32_t a = y * n + x, b = a + 1, c = a + n, d = c + 1;
      m.triangles.insert(m.triangles.end(), {a, b, d, a, d, c});
    }
  const size_t nv = m.vertex_count();
  if (attrs & kColors) {
    m.colors.components = (attrs & kAlpha) ? 4 : 3;
    for (size_t i = 0; i < nv * m.colors.components; ++i) m.colors.values.push_back((r.next() % 256) / 255.0f);
  }
  if (attrs & kNormals) {
    m.normals.components = 3;
    for (size_t i = 0; i < nv * 3; ++i) m.normals.values.push_back(r.unit() * 2 - 1);
  }
  if (attrs & kUvs) {
    m.uvs.components = 2;
    for (size_t i = 0; i < nv * 2; ++i) m.uvs.values.push_back(r.unit());
  }
  return m;
}

void require_same_attr(const Attribute& a, const Attribute& b) {
  REQUIRE(a.components == b.components);
  REQUIRE(a.values == b.values);
  REQUIRE(a.corners == b.corners);
}

void require_close(const std::vector<float>& a, const std::vector<float>& b, float rel) {
  REQUIRE(a.size() == b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    INFO("value " << i << ": " << a[i] << " vs " << b[i]);
    REQUIRE(std::fabs(a[i] - b[i]) <= rel * std::fabs(a[i]) + 1e-30f);
  }
}

// ---- PLY written by hand, in any of the three encodings ----------------------------------

struct PlyWriter {
  std::string format;  // ascii, binary_little_endian, binary_big_endian
  std::string body;

  void value(const char* type, double v) {
    if (format == "ascii") {
      if (!body.empty() && body.back() != '\n') body += ' ';
      char b[40];
      if (!std::strcmp(type, "float") || !std::strcmp(type, "double"))
        std::snprintf(b, sizeof b, "%.17g", v);
      else
        std::snprintf(b, sizeof b, "%lld", static_cast<long long>(v));
      body += b;
      return;
    }
    uint8_t bytes[8];
    int n = 0;
    if (!std::strcmp(type, "uchar")) {
      bytes[0] = static_cast<uint8_t>(v);
      n = 1;
    } else if (!std::strcmp(type, "short")) {
      int16_t x = static_cast<int16_t>(v);
      std::memcpy(bytes, &x, 2);
      n = 2;
    } else if (!std::strcmp(type, "int")) {
      int32_t x = static_cast<int32_t>(v);
      std::memcpy(bytes, &x, 4);
      n = 4;
    } else if (!std::strcmp(type, "uint")) {
      uint32_t x = static_cast<uint32_t>(v);
      std::memcpy(bytes, &x, 4);
      n = 4;
    } else if (!std::strcmp(type, "float")) {
      float x = static_cast<float>(v);
      std::memcpy(bytes, &x, 4);
      n = 4;
    } else if (!std::strcmp(type, "double")) {
      std::memcpy(bytes, &v, 8);
      n = 8;
    } else {
      FAIL("bad type");
    }
    uint16_t probe = 1;
    const bool host_le = *reinterpret_cast<uint8_t*>(&probe) == 1;
    if (host_le != (format == "binary_little_endian")) std::reverse(bytes, bytes + n);
    body.append(reinterpret_cast<char*>(bytes), n);
  }
  void end_item() {
    if (format == "ascii") body += '\n';
  }
};

struct HandVertex {
  double x, y, z;
  float nx, ny, nz;
  int r, g, b, a;
  float u, v;
};

const HandVertex kHand[4] = {
    {0.1, -2.5, 3.25, 0, 0, 1, 255, 0, 0, 255, 0.0f, 0.0f},
    {1.0 / 3, 1e-3, -7, 0, 1, 0, 0, 255, 0, 128, 1.0f, 0.0f},
    {1e20, 0, 0.5, 1, 0, 0, 0, 0, 255, 0, 1.0f, 1.0f},
    {-1, -1, -1, 0.6f, 0.8f, 0, 10, 20, 30, 40, 0.125f, 0.75f},
};

// Four vertices with double positions, float normals, uchar RGBA, texture_u/v, an
// ignored scalar and an ignored list; a quad and a triangle with an ignored leading
// scalar and an ignored texcoord list; an ignored trailing element with a list.
std::string hand_ply(const std::string& format) {
  PlyWriter w{format, {}};
  for (const HandVertex& v : kHand) {
    w.value("double", v.x);
    w.value("double", v.y);
    w.value("double", v.z);
    w.value("int", 42);  // quality
    w.value("float", v.nx);
    w.value("float", v.ny);
    w.value("float", v.nz);
    w.value("uchar", v.r);
    w.value("uchar", v.g);
    w.value("uchar", v.b);
    w.value("uchar", v.a);
    w.value("uchar", 2);  // list with two items
    w.value("short", -5);
    w.value("short", 7);
    w.value("float", v.u);
    w.value("float", v.v);
    w.end_item();
  }
  auto face = [&](std::vector<int> idx) {
    w.value("uchar", 1);  // flags
    w.value("uchar", static_cast<double>(idx.size()));
    for (int i : idx) w.value("uint", i);
    w.value("uchar", static_cast<double>(idx.size() * 2));
    for (size_t i = 0; i < idx.size() * 2; ++i) w.value("float", 0.5);
    w.end_item();
  };
  face({0, 1, 2, 3});
  face({3, 2, 1});
  w.value("uchar", 3);
  w.value("int", 1);
  w.value("int", 2);
  w.value("int", 3);
  w.end_item();
  std::string h = "ply\nformat " + format + " 1.0\ncomment hand-written\n";
  h += "element vertex 4\nproperty double x\nproperty double y\nproperty double z\nproperty int quality\n";
  h += "property float nx\nproperty float ny\nproperty float nz\n";
  h += "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
  h += "property list uchar short extra\nproperty float texture_u\nproperty float texture_v\n";
  h += "element face 2\nproperty uchar flags\nproperty list uchar uint vertex_indices\n";
  h += "property list uchar float texcoord\n";
  h += "element polyline 1\nproperty list uchar int vertices\nend_header\n";
  return h + w.body;
}

// ---- STL written by hand -----------------------------------------------------------------

std::string binary_stl(const std::string& header, const std::vector<std::array<float, 9>>& facets) {
  std::string s = header;
  s.resize(80, ' ');
  uint32_t n = static_cast<uint32_t>(facets.size());
  char b[4];
  for (int k = 0; k < 4; ++k) b[k] = static_cast<char>(n >> (8 * k));
  s.append(b, 4);
  for (auto& f : facets) {
    float all[12] = {0, 0, 1};
    std::copy(f.begin(), f.end(), all + 3);
    for (float v : all) {
      uint32_t u;
      std::memcpy(&u, &v, 4);
      for (int k = 0; k < 4; ++k) b[k] = static_cast<char>(u >> (8 * k));
      s.append(b, 4);
    }
    s.append("\0\0", 2);
  }
  return s;
}

}  // namespace

// ==========================================================================================

TEST_CASE("format_from_path", "[mesh_io]") {
  CHECK(format_from_path("a/b/bunny.PLY") == MeshFormat::PLY);
  CHECK(format_from_path("x.off") == MeshFormat::OFF);
  CHECK(format_from_path("x.CoFF") == MeshFormat::OFF);
  CHECK(format_from_path("x.obj") == MeshFormat::OBJ);
  CHECK(format_from_path("x.stl") == MeshFormat::STL);
  CHECK(format_from_path("x.ply.gz") == MeshFormat::Unknown);
  CHECK(format_from_path("dir.ply/mesh") == MeshFormat::Unknown);
  CHECK(format_from_path("noext") == MeshFormat::Unknown);
}

TEST_CASE("PLY binary and ascii round trip", "[mesh_io]") {
  TempDir tmp;
  for (int attrs : {int(kNoAttrs), kColors | kNormals | kUvs, kColors | kAlpha | kUvs}) {
    Mesh m = make_grid(17, attrs, 7 + attrs);
    for (bool ascii : {false, true}) {
      INFO("attrs " << attrs << " ascii " << ascii);
      const std::string path = tmp.file(ascii ? "a.ply" : "b.ply");
      save_mesh(path, m, ascii);
      LoadReport rep;
      Mesh r = load_mesh(path, &rep);
      // Binary floats are exact; ascii floats are printed in their shortest exact form.
      REQUIRE(r.positions == m.positions);
      REQUIRE(r.triangles == m.triangles);
      require_same_attr(r.colors, m.colors);  // colors are k/255, exact through uchar
      require_same_attr(r.normals, m.normals);
      require_same_attr(r.uvs, m.uvs);
      CHECK(rep.polygons_triangulated == 0);
    }
  }
}

TEST_CASE("PLY hand-written in ascii, little and big endian", "[mesh_io]") {
  for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    INFO(format);
    const std::string text = hand_ply(format);
    LoadReport rep;
    Mesh m = parse_text(text, MeshFormat::PLY, "hand.ply", &rep);
    REQUIRE(m.vertex_count() == 4);
    for (int i = 0; i < 4; ++i) {
      const HandVertex& v = kHand[i];
      CHECK(m.positions[i * 3 + 0] == static_cast<float>(v.x));
      CHECK(m.positions[i * 3 + 1] == static_cast<float>(v.y));
      CHECK(m.positions[i * 3 + 2] == static_cast<float>(v.z));
      CHECK(m.normals.values[i * 3 + 0] == v.nx);
      CHECK(m.normals.values[i * 3 + 1] == v.ny);
      CHECK(m.normals.values[i * 3 + 2] == v.nz);
      CHECK(m.colors.values[i * 4 + 0] == v.r / 255.0f);
      CHECK(m.colors.values[i * 4 + 1] == v.g / 255.0f);
      CHECK(m.colors.values[i * 4 + 2] == v.b / 255.0f);
      CHECK(m.colors.values[i * 4 + 3] == v.a / 255.0f);
      CHECK(m.uvs.values[i * 2 + 0] == v.u);
      CHECK(m.uvs.values[i * 2 + 1] == v.v);
    }
    CHECK(m.colors.components == 4);
    CHECK(m.normals.components == 3);
    CHECK(m.uvs.components == 2);
    CHECK_FALSE(m.uvs.per_corner());
    REQUIRE(m.triangles == std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 3, 2, 1});
    CHECK(rep.polygons_triangulated == 1);
    CHECK(has_note(rep, "quality"));
    CHECK(has_note(rep, "extra"));
    CHECK(has_note(rep, "flags"));
    CHECK(has_note(rep, "texcoord"));
    CHECK(has_note(rep, "polyline"));
  }
}

TEST_CASE("PLY variants: u/v and s/t names, float colors, point clouds", "[mesh_io]") {
  const std::string st =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float s\nproperty float t\nproperty float red\nproperty float green\nproperty float blue\n"
      "end_header\n0 0 0 0.5 0.25 1 0.5 0\n1 0 0 1 1 0 0 0\n0 1 0 0 1 0.25 0.75 2\n";
  LoadReport rep;
  Mesh m = parse_text(st, MeshFormat::PLY, "st.ply", &rep);
  CHECK(m.triangle_count() == 0);
  REQUIRE(m.uvs.values == std::vector<float>{0.5f, 0.25f, 1, 1, 0, 1});
  REQUIRE(m.colors.components == 3);
  CHECK(m.colors.values[0] == 1.0f);
  CHECK(m.colors.values[1] == 0.5f);
  CHECK(m.colors.values[8] == 1.0f);  // 2 clamped
  CHECK(has_note(rep, "clamped 1"));

  const std::string uv =
      "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
      "property float u\r\nproperty float v\r\nproperty uchar red\r\nelement face 1\r\n"
      "property list uchar int vertex_index\r\nend_header\r\n0 0 0 0 0 9\r\n1 0 0 1 0 9\r\n0 1 0 0 1 9\r\n3 0 0 1\r\n";
  LoadReport rep2;
  Mesh m2 = parse_text(uv, MeshFormat::PLY, "uv.ply", &rep2);
  CHECK(m2.uvs.values == std::vector<float>{0, 0, 1, 0, 0, 1});
  CHECK_FALSE(m2.colors.present());           // red without green/blue
  CHECK(has_note(rep2, "'red'"));
  CHECK(m2.triangles == std::vector<uint32_t>{0, 0, 1});  // degenerate faces are kept
}

TEST_CASE("OFF round trip, COFF colors, normals and texture coordinates", "[mesh_io]") {
  TempDir tmp;
  for (int attrs : {int(kNoAttrs), int(kColors), kColors | kAlpha, kColors | kNormals | kUvs, kNormals | kUvs}) {
    INFO("attrs " << attrs);
    Mesh m = make_grid(13, attrs, 3 + attrs);
    const std::string path = tmp.file("m.off");
    save_mesh(path, m);
    Mesh r = load_mesh(path);
    REQUIRE(r.positions == m.positions);
    REQUIRE(r.triangles == m.triangles);
    require_same_attr(r.colors, m.colors);
    require_same_attr(r.normals, m.normals);
    require_same_attr(r.uvs, m.uvs);
  }
}

TEST_CASE("OFF files from the data directory", "[mesh_io]") {
  LoadReport rep;
  Mesh cube = load_mesh(kData + "/good/cube_quads.off", &rep);
  CHECK(cube.vertex_count() == 8);
  CHECK(cube.triangle_count() == 12);
  CHECK(rep.polygons_triangulated == 6);
  CHECK(std::vector<uint32_t>(cube.triangles.begin(), cube.triangles.begin() + 6) ==
        std::vector<uint32_t>{0, 3, 2, 0, 2, 1});

  LoadReport crep;
  Mesh c = load_mesh(kData + "/good/colors_255.coff", &crep);
  REQUIRE(c.colors.components == 4);
  REQUIRE(c.colors.values.size() == 16);
  CHECK(c.colors.values[0] == 1.0f);
  CHECK(c.colors.values[3] == 1.0f);                 // RGB vertex: opaque
  CHECK(c.colors.values[11] == 128 / 255.0f);        // RGBA vertex
  CHECK(c.colors.values[12] == 51 / 255.0f);
  CHECK(c.triangle_count() == 2);
  CHECK(has_note(crep, "per-face colors on 1 faces"));
  CHECK(has_note(crep, "0-255"));
}

TEST_CASE("OFF variants parsed from memory", "[mesh_io]") {
  // No keyword, counts on the keyword line, float colors, a degenerate face.
  Mesh a = parse_text("3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 0 2\n", MeshFormat::OFF, "a.off");
  CHECK(a.triangles == std::vector<uint32_t>{0, 0, 2});
  Mesh b = parse_text("COFF 3 1\n0 0 0 1 0.5 0\n1 0 0 0 0 1\n0 1 0 0.25 1 1\n3 0 1 2\n", MeshFormat::OFF, "b.off");
  REQUIRE(b.colors.components == 3);
  CHECK(b.colors.values == std::vector<float>{1, 0.5f, 0, 0, 0, 1, 0.25f, 1, 1});
  Mesh c = parse_text("NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 2 1 0\n", MeshFormat::OFF, "c.off");
  CHECK(c.normals.values.size() == 9);
  CHECK(c.triangles == std::vector<uint32_t>{2, 1, 0});
  // Errors name the line.
  CHECK_THAT(error_of([] { parse_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", MeshFormat::OFF, "x.off"); }),
             Catch::Contains("x.off:6: face 0: vertex index 7 out of range (3 vertices)"));
  CHECK_THAT(error_of([] { parse_text("OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", MeshFormat::OFF, "x.off"); }),
             Catch::Contains("x.off:4: vertex 1"));
  CHECK_THAT(error_of([] { parse_text("COFF\n1 0 0\n0 0 0 1 2\n", MeshFormat::OFF, "x.off"); }),
             Catch::Contains("x.off:3: vertex 0"));
  CHECK_THAT(error_of([] { parse_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", MeshFormat::OFF, "x.off"); }),
             Catch::Contains("x.off:6: face 0: expected 4 vertex indices"));
  CHECK_THAT(error_of([] { parse_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 x\n", MeshFormat::OFF, "x.off"); }),
             Catch::Contains("x.off:6:"));
  CHECK_THAT(error_of([] { parse_text("OFF BINARY\n3 1 0\n", MeshFormat::OFF, "x.off"); }),
             Catch::Contains("binary OFF"));
}

TEST_CASE("OBJ round trip", "[mesh_io]") {
  TempDir tmp;
  for (int attrs : {int(kNoAttrs), kNormals | kUvs, kColors | kUvs}) {
    INFO("attrs " << attrs);
    Mesh m = make_grid(15, attrs, 11 + attrs);
    const std::string path = tmp.file("m.obj");
    save_mesh(path, m);
    Mesh r = load_mesh(path);
    REQUIRE(r.triangles == m.triangles);
    require_close(r.positions, m.positions, 1e-7f);  // 9 significant digits
    REQUIRE(r.colors.components == m.colors.components);
    require_close(r.colors.values, m.colors.values, 1e-7f);
    REQUIRE(r.normals.components == m.normals.components);
    CHECK_FALSE(r.normals.per_corner());
    require_close(r.normals.values, m.normals.values, 1e-7f);
    REQUIRE(r.uvs.components == m.uvs.components);
    CHECK_FALSE(r.uvs.per_corner());
    require_close(r.uvs.values, m.uvs.values, 1e-7f);
  }
}

TEST_CASE("OBJ quads with separate texture coordinate indices", "[mesh_io]") {
  LoadReport rep;
  Mesh m = load_mesh(kData + "/good/quads_seam.obj", &rep);
  REQUIRE(m.vertex_count() == 6);
  REQUIRE(m.triangles == std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 1, 4, 5, 1, 5, 2});
  CHECK(rep.polygons_triangulated == 2);
  // Vertex 1 (0-based) has vt 2 in the first quad and vt 1 in the second: per corner.
  REQUIRE(m.uvs.per_corner());
  CHECK(m.uvs.values == std::vector<float>{0, 0, 1, 0, 1, 1, 0, 1});
  CHECK(m.uvs.corners == std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 1, 2, 0, 2, 3});
  // One normal for every corner: stored per vertex.
  REQUIRE(m.normals.present());
  CHECK_FALSE(m.normals.per_corner());
  CHECK(m.normals.values.size() == 18);
  CHECK(m.normals.values[17] == 1.0f);
  CHECK(has_note(rep, "'o'"));

  // Written back with the seam intact.
  TempDir tmp;
  save_mesh(tmp.file("seam.obj"), m);
  Mesh r = load_mesh(tmp.file("seam.obj"));
  CHECK(r.triangles == m.triangles);
  require_same_attr(r.uvs, m.uvs);
  require_same_attr(r.normals, m.normals);
  // PLY cannot hold per-corner uvs: left out, and says so in its header.
  save_mesh(tmp.file("seam.ply"), m, true);
  Mesh p = load_mesh(tmp.file("seam.ply"));
  CHECK_FALSE(p.uvs.present());
  std::ifstream f(tmp.file("seam.ply"));
  std::string header((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  CHECK(header.find("per-corner uvs not written") != std::string::npos);
}

TEST_CASE("OBJ variants parsed from memory", "[mesh_io]") {
  // vt index == v index: per-vertex uvs; relative indices; an n-gon.
  const std::string a =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n"
      "f -5/-5 -4/-4 -3/-3 -2/-2 -1/-1\n";
  LoadReport rep;
  Mesh m = parse_text(a, MeshFormat::OBJ, "a.obj", &rep);
  CHECK(m.triangles == std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 3, 4});
  CHECK(rep.polygons_triangulated == 1);
  CHECK_FALSE(m.uvs.per_corner());
  CHECK(m.uvs.values == std::vector<float>{0, 0, 1, 0, 1, 1, 0, 1, 0.5f, 0.5f});

  // A polygon with more than 255 corners (tinyobjloader keeps its count in 8 bits).
  std::string big;
  const int n = 300;
  for (int i = 0; i < n; ++i)
    big += "v " + std::to_string(std::cos(i * 0.02)) + " " + std::to_string(std::sin(i * 0.02)) + " 0\n";
  big += "f";
  for (int i = 1; i <= n; ++i) big += " " + std::to_string(i);
  big += "\nl 1 2\n";
  LoadReport rep2;
  Mesh b = parse_text(big, MeshFormat::OBJ, "big.obj", &rep2);
  CHECK(b.triangle_count() == n - 2);
  CHECK(b.triangles[3 * (n - 3) + 2] == uint32_t(n - 1));
  CHECK(has_note(rep2, "'l'"));

  // Vertex colors, and uvs on only some corners (ignored with a note).
  LoadReport rep3;
  Mesh c = parse_text("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nvt 0 0\nf 1/1 2/1 3\n", MeshFormat::OBJ, "c.obj",
                      &rep3);
  REQUIRE(c.colors.components == 3);
  CHECK(c.colors.values == std::vector<float>{1, 0, 0, 0, 1, 0, 0, 0, 1});
  CHECK_FALSE(c.uvs.present());
  CHECK(has_note(rep3, "texture coordinates"));

  CHECK_THAT(error_of([] { parse_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 3 4\n", MeshFormat::OBJ, "x.obj"); }),
             Catch::Contains("x.obj:5: face 0: vertex index 4 out of range (3 vertices)"));
  CHECK_THAT(error_of([] { parse_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", MeshFormat::OBJ, "x.obj"); }),
             Catch::Contains("x.obj:4: face 0: has 2 vertices"));
  CHECK_THAT(error_of([] { parse_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/ 2 3\n", MeshFormat::OBJ, "x.obj"); }),
             Catch::Contains("x.obj:4:"));
  CHECK_THAT(error_of([] { parse_text("v 0 0\n", MeshFormat::OBJ, "x.obj"); }), Catch::Contains("x.obj:1:"));
  CHECK_THAT(error_of([] { parse_text("v 0 0 0\n\x01\x02 junk\n", MeshFormat::OBJ, "x.obj"); }),
             Catch::Contains("x.obj:2:"));
}

TEST_CASE("STL binary and ascii with welding", "[mesh_io]") {
  LoadReport rep;
  Mesh b = load_mesh(kData + "/good/tetra_solid_header.stl", &rep);  // binary, header starts with "solid"
  CHECK(b.vertex_count() == 4);
  CHECK(b.triangle_count() == 4);
  CHECK(rep.welded_vertices == 8);
  const std::vector<float> tetra = {0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1};  // in first-use order
  CHECK(b.positions == tetra);
  CHECK(b.triangles == std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 3, 1, 2, 1, 3});

  LoadReport arep;
  Mesh a = load_mesh(kData + "/good/tetra_ascii.stl", &arep);
  CHECK(a.positions == b.positions);
  CHECK(a.triangles == b.triangles);
  CHECK(arep.welded_vertices == 8);

  // Generated: exact positions, -0 and 0 are different bits, uppercase ascii, quads, two solids.
  Rng r(5);
  std::vector<std::array<float, 9>> facets;
  std::array<float, 3> pts[6];
  for (auto& p : pts) p = {r.wide(), r.wide(), r.wide()};
  pts[5] = {-0.0f, 0.0f, 0.0f};
  pts[4] = {0.0f, 0.0f, 0.0f};
  const int tri[4][3] = {{0, 1, 2}, {2, 1, 3}, {3, 4, 5}, {5, 4, 0}};
  for (auto& t : tri) {
    std::array<float, 9> f;
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j) f[k * 3 + j] = pts[t[k]][j];
    facets.push_back(f);
  }
  LoadReport grep;
  const std::string bin = binary_stl("solid name", facets);
  Mesh g = parse_mesh(reinterpret_cast<const uint8_t*>(bin.data()), bin.size(), MeshFormat::STL, "g.stl", &grep);
  CHECK(g.vertex_count() == 6);
  CHECK(grep.welded_vertices == 6);
  for (size_t t = 0; t < 4; ++t)
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j) CHECK(g.positions[g.triangles[t * 3 + k] * 3 + j] == facets[t][k * 3 + j]);

  const std::string asc =
      "SOLID one\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 0 0 0\nVERTEX 1 0 0\nVERTEX 1 1 0\nVERTEX 0 1 0\n"
      "ENDLOOP\nENDFACET\nENDSOLID one\nsolid two\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
      "vertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n";
  LoadReport qrep;
  Mesh q = parse_text(asc, MeshFormat::STL, "q.stl", &qrep);
  CHECK(q.vertex_count() == 4);
  CHECK(q.triangle_count() == 3);
  CHECK(qrep.polygons_triangulated == 1);
  CHECK(qrep.welded_vertices == 3);
  CHECK(has_note(qrep, "2 solids"));
}

TEST_CASE("Format from content when the extension is unknown", "[mesh_io]") {
  TempDir tmp;
  Mesh m = make_grid(4, kColors);
  save_mesh(tmp.file("m.ply"), m);
  save_mesh(tmp.file("m.off"), m);
  save_mesh(tmp.file("m.obj"), m);
  fs::copy_file(tmp.file("m.ply"), tmp.file("ply.mesh"));
  fs::copy_file(tmp.file("m.off"), tmp.file("off.mesh"));
  fs::copy_file(tmp.file("m.obj"), tmp.file("obj.mesh"));
  fs::copy_file(kData + "/good/tetra_solid_header.stl", tmp.file("stl.mesh"));
  fs::copy_file(kData + "/good/tetra_ascii.stl", tmp.file("astl.mesh"));
  CHECK(load_mesh(tmp.file("ply.mesh")).positions == m.positions);
  CHECK(load_mesh(tmp.file("off.mesh")).positions == m.positions);
  CHECK(load_mesh(tmp.file("obj.mesh")).triangles == m.triangles);
  CHECK(load_mesh(tmp.file("stl.mesh")).vertex_count() == 4);
  CHECK(load_mesh(tmp.file("astl.mesh")).vertex_count() == 4);
  write_file(tmp.file("junk.mesh"), "hello world\n");
  CHECK_THAT(error_of([&] { load_mesh(tmp.file("junk.mesh")); }), Catch::Contains("junk.mesh"));
}

TEST_CASE("Writers refuse unknown extensions and report I/O failures", "[mesh_io]") {
  TempDir tmp;
  Mesh m = make_grid(3, kNoAttrs);
  CHECK_THAT(error_of([&] { save_mesh(tmp.file("m.xyz"), m); }), Catch::Contains("m.xyz"));
  CHECK_THAT(error_of([&] { save_mesh(tmp.file("m.stl"), m); }), Catch::Contains("m.stl"));
  CHECK_THAT(error_of([&] { save_mesh(tmp.file("no/such/dir/m.ply"), m); }), Catch::Contains("m.ply"));
  Mesh bad = m;
  bad.triangles[4] = 99;
  CHECK_THAT(error_of([&] { save_mesh(tmp.file("bad.off"), bad); }), Catch::Contains("out of range"));
  bad = m;
  bad.colors.components = 3;  // no values
  CHECK_THAT(error_of([&] { save_mesh(tmp.file("bad.ply"), bad); }), Catch::Contains("colors"));
  CHECK_THAT(error_of([&] { load_mesh(tmp.file("missing.ply")); }), Catch::Contains("missing.ply"));
#ifdef __linux__
  if (fs::exists("/dev/full"))
    CHECK_THAT(error_of([&] {
                 Mesh big = make_grid(300, kNoAttrs);
                 // /dev/full has no extension: write through a symlink with one.
                 fs::create_symlink("/dev/full", tmp.file("full.ply"));
                 save_mesh(tmp.file("full.ply"), big);
               }),
               Catch::Contains("full.ply"));
#endif
}

TEST_CASE("Empty meshes round trip", "[mesh_io]") {
  TempDir tmp;
  Mesh empty;
  for (const char* ext : {".ply", ".off", ".obj"}) {
    INFO(ext);
    save_mesh(tmp.file(std::string("e") + ext), empty);
    if (std::string(ext) == ".obj") continue;  // an OBJ without statements is an empty file
    Mesh r = load_mesh(tmp.file(std::string("e") + ext));
    CHECK(r.vertex_count() == 0);
    CHECK(r.triangle_count() == 0);
  }
}

TEST_CASE("Malformed files are refused with a message naming the file", "[mesh_io]") {
  struct Bad {
    const char* file;
    const char* part;  // also expected in the message
  };
  const Bad bad[] = {
      {"truncated_binary.ply", "face 0: truncated"},
      {"truncated_vertices.ply", "cannot fit"},
      {"huge_vertex_count.ply", "cannot fit"},
      {"negative_index.ply", "face 0: negative vertex index -1"},
      {"huge_face_list.ply", "face 0: truncated"},
      {"garbage_token.ply", ":11: vertex 1: expected a number, got 'abc'"},
      {"inf.ply", "vertex 2: infinite coordinate"},
      {"truncated_ascii.ply", "face 1: unexpected end of file"},
      {"no_end_header.ply", "end_header"},
      {"empty.ply", "empty"},
      {"index_out_of_range.off", ":9: face 1: vertex index 9 out of range (4 vertices)"},
      {"negative_index.off", ":6: face 0: negative vertex index -1"},
      {"nan.off", ":4: vertex 1: NaN coordinate"},
      {"face_two_vertices.off", ":6: face 0: has 2 vertices"},
      {"huge_count.off", "1000000000000 vertices"},
      {"truncated.off", "vertex 3 of 4 missing"},
      {"garbage.off", ":4: vertex 1"},
      {"empty.off", "empty"},
      {"truncated_binary.stl", "claims 2 facets"},
      {"count_overflow.stl", "claims 4294967295 facets"},
      {"nan_binary.stl", "facet 0: NaN coordinate"},
      {"truncated_ascii.stl", "facet 0"},
      {"empty.stl", "empty"},
      {"out_of_range.obj", ":5: face 1: vertex index 4 out of range (3 vertices)"},
      {"relative_out_of_range.obj", ":4: face 0: vertex index -4 out of range"},
      {"zero_index.obj", ":4: face 0: index 0"},
      {"nan.obj", ":3: vertex 2: NaN coordinate"},
      {"garbage.obj", ":4: face 0: bad corner '3x'"},
      {"vt_out_of_range.obj", ":5: face 0: texture coordinate index 2 out of range (1 texture coordinate)"},
      {"empty.obj", "empty"},
  };
  for (const Bad& b : bad) {
    const std::string path = kData + "/bad/" + b.file;
    INFO(path);
    REQUIRE(fs::exists(path));
    LoadReport rep;
    const std::string msg = error_of([&] { load_mesh(path, &rep); });
    INFO(msg);
    CHECK(msg.find(b.file) != std::string::npos);
    CHECK(msg.rfind(path, 0) == 0);  // starts with the file name
    CHECK(msg.find(b.part) != std::string::npos);
    // The same bytes in memory, with and without the format.
    std::ifstream f(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const std::string m2 = error_of([&] {
      parse_mesh(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), format_from_path(path), b.file);
    });
    CHECK(m2.rfind(b.file, 0) == 0);
  }
}

TEST_CASE("Header counts are checked before allocating", "[mesh_io]") {
  // Each of these would allocate terabytes if the count were believed.
  const std::string off = "OFF\n4000000000 4000000000 0\n0 0 0\n";
  CHECK_THAT(error_of([&] { parse_text(off, MeshFormat::OFF, "c.off"); }), Catch::Contains("cannot fit"));
  const std::string ply =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 999999999999999\nproperty list uchar int vertex_indices\nend_header\n";
  CHECK_THAT(error_of([&] { parse_text(ply, MeshFormat::PLY, "c.ply"); }), Catch::Contains("cannot fit"));
  const std::string aply =
      "ply\nformat ascii 1.0\nelement vertex 999999999999\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n0 0 0\n";
  CHECK_THAT(error_of([&] { parse_text(aply, MeshFormat::PLY, "c.ply"); }), Catch::Contains("c.ply:3:"));
  const std::string empty_elem =
      "ply\nformat binary_little_endian 1.0\nelement nothing 999999999999999\nelement vertex 0\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  CHECK(parse_text(empty_elem, MeshFormat::PLY, "e.ply").vertex_count() == 0);
}
