// Writes the seed corpora of the fuzz targets: a few small meshes (a tetrahedron, a grid with
// a hole, a Moebius strip, two triangles sharing an edge, a triangle soup, three small spheres),
// each also contracted to 2 triangles (--base-triangles 2), as
//   OUT/fuzz_decode_oneshot/, OUT/fuzz_decode_oneshot_nocrc/, OUT/fuzz_header/
//       .strata streams from strata::encode at 8, 12 and 16 bits, progressive and single-level,
//       and (in a build with zstd) the zstd profile: progressive, single-level, contracted
//   OUT/fuzz_sizing/        the same streams
//   OUT/fuzz_decode_stream/ the same streams behind 4 PRNG seed bytes (chunking and step budget)
//   OUT/fuzz_records/       ring-mesh parameters + the level packets' sections as records
//   OUT/fuzz_roundtrip/     the byte format of roundtrip_input.h (int8 and raw-float modes)
//   OUT/fuzz_roundtrip_seams/  the same, each triangle's chart by its normal (box mapping)
//   OUT/fuzz_mesh_parsers/  a format byte + OFF, ASCII and binary PLY, OBJ, ASCII and binary STL
// Usage: make_seeds OUT
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "format.h"
#include "meshgen.hpp"
#include "roundtrip_input.h"
#include "strata/encoder.hpp"
#include "strata/mesh.hpp"

namespace {

namespace fs = std::filesystem;

// The shared test generators (tests/meshgen.hpp), plus a few seeds of our own.
using meshgen::add_tri;
using meshgen::add_vertex;

strata::Mesh tetrahedron() {
  strata::Mesh m;
  add_vertex(m, 1, 1, 1); add_vertex(m, -1, -1, 1); add_vertex(m, -1, 1, -1); add_vertex(m, 1, -1, -1);
  add_tri(m, 0, 1, 2); add_tri(m, 0, 3, 1); add_tri(m, 0, 2, 3); add_tri(m, 1, 3, 2);
  return m;
}

strata::Mesh spheres() {  // three small components with a few layers each: contraction meets them all
  strata::Mesh m;
  for (int i = 0; i < 3; ++i) meshgen::append(m, meshgen::sphere(4, 5, 0.4), 1.0 * i, 0, 0);
  return m;
}

strata::Mesh grid_with_hole(int n = 5) { return meshgen::grid_with_holes(n, {{n / 2, n / 2}}); }

strata::Mesh moebius() { return meshgen::moebius(10, 2); }

strata::Mesh two_triangles() {
  strata::Mesh m;
  add_vertex(m, 0, 0, 0); add_vertex(m, 1, 0, 0); add_vertex(m, 1, 1, 0); add_vertex(m, 0, 1, 0.25);
  add_tri(m, 0, 1, 2); add_tri(m, 0, 2, 3);
  return m;
}

strata::Mesh soup(int nv = 16, int nt = 24) {  // non-manifold, duplicated, mixed windings
  strata::Mesh m;
  uint32_t s = 12345;
  auto rnd = [&]() { s = s * 1664525u + 1013904223u; return s >> 8; };
  for (int i = 0; i < nv; ++i)
    add_vertex(m, (rnd() % 2001) / 1000.0 - 1, (rnd() % 2001) / 1000.0 - 1, (rnd() % 2001) / 1000.0 - 1);
  add_vertex(m, m.positions[0], m.positions[1], m.positions[2]);  // a duplicated position
  while ((int)m.triangle_count() < nt) {
    uint32_t a = rnd() % (nv + 1), b = rnd() % (nv + 1), c = rnd() % (nv + 1);
    if (a != b && b != c && a != c) add_tri(m, a, b, c);
  }
  add_tri(m, 0, 1, 2); add_tri(m, 2, 1, 0); add_tri(m, 0, 1, 2);  // duplicate and opposite windings
  add_tri(m, 3, 3, 4);                                              // a degenerate one (dropped)
  return m;
}

void write(const fs::path& p, const std::vector<uint8_t>& bytes) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write((const char*)bytes.data(), (std::streamsize)bytes.size());
  if (!f) throw std::runtime_error("cannot write " + p.string());
}
std::vector<uint8_t> with_format_byte(uint8_t b, const std::string& s) {
  std::vector<uint8_t> v(1 + s.size());
  v[0] = b;
  std::copy(s.begin(), s.end(), v.begin() + 1);
  return v;
}
void put_f32(std::string& s, float f) { char b[4]; std::memcpy(b, &f, 4); s.append(b, 4); }
void put_u32(std::string& s, uint32_t u) { char b[4]; std::memcpy(b, &u, 4); s.append(b, 4); }

std::string to_off(const strata::Mesh& m) {
  std::ostringstream o;
  o << "OFF\n" << m.vertex_count() << ' ' << m.triangle_count() << " 0\n";
  for (size_t i = 0; i < m.vertex_count(); ++i) o << m.positions[3 * i] << ' ' << m.positions[3 * i + 1] << ' ' << m.positions[3 * i + 2] << '\n';
  for (size_t t = 0; t < m.triangle_count(); ++t) o << "3 " << m.triangles[3 * t] << ' ' << m.triangles[3 * t + 1] << ' ' << m.triangles[3 * t + 2] << '\n';
  return o.str();
}
std::string to_obj(const strata::Mesh& m) {
  std::ostringstream o;
  o << "# seed\no mesh\n";
  for (size_t i = 0; i < m.vertex_count(); ++i) o << "v " << m.positions[3 * i] << ' ' << m.positions[3 * i + 1] << ' ' << m.positions[3 * i + 2] << '\n';
  o << "vt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n";
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    o << 'f';
    for (int k = 0; k < 3; ++k) o << ' ' << m.triangles[3 * t + k] + 1 << '/' << k + 1 << "/1";
    o << '\n';
  }
  return o.str();
}
std::string ply_header(const strata::Mesh& m, const char* format) {
  std::ostringstream o;
  o << "ply\nformat " << format << " 1.0\nelement vertex " << m.vertex_count()
    << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
    << "element face " << m.triangle_count() << "\nproperty list uchar int vertex_indices\nend_header\n";
  return o.str();
}
std::string to_ply_ascii(const strata::Mesh& m) {
  std::ostringstream o;
  o << ply_header(m, "ascii");
  for (size_t i = 0; i < m.vertex_count(); ++i)
    o << m.positions[3 * i] << ' ' << m.positions[3 * i + 1] << ' ' << m.positions[3 * i + 2] << ' ' << (i * 37) % 256 << " 128 " << (i * 11) % 256 << '\n';
  for (size_t t = 0; t < m.triangle_count(); ++t) o << "3 " << m.triangles[3 * t] << ' ' << m.triangles[3 * t + 1] << ' ' << m.triangles[3 * t + 2] << '\n';
  return o.str();
}
std::string to_ply_binary(const strata::Mesh& m) {
  std::string s = ply_header(m, "binary_little_endian");
  for (size_t i = 0; i < m.vertex_count(); ++i) {
    for (int k = 0; k < 3; ++k) put_f32(s, m.positions[3 * i + k]);
    s += (char)(i * 37); s += (char)128; s += (char)(i * 11);
  }
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    s += (char)3;
    for (int k = 0; k < 3; ++k) put_u32(s, m.triangles[3 * t + k]);
  }
  return s;
}
std::string to_stl_ascii(const strata::Mesh& m) {
  std::ostringstream o;
  o << "solid seed\n";
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    o << " facet normal 0 0 1\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const float* p = &m.positions[3 * m.triangles[3 * t + k]];
      o << "   vertex " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
    }
    o << "  endloop\n endfacet\n";
  }
  o << "endsolid seed\n";
  return o.str();
}
std::string to_stl_binary(const strata::Mesh& m) {
  std::string s(80, ' ');
  s.replace(0, 11, "binary seed");
  put_u32(s, (uint32_t)m.triangle_count());
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) put_f32(s, 0.0f);
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) put_f32(s, m.positions[3 * m.triangles[3 * t + k] + a]);
    s += std::string(2, '\0');
  }
  return s;
}

// fuzz_roundtrip input: int8 coordinates (the mesh scaled into [-100, 100], scale 1/64), or
// the raw floats. charts (fuzz_roundtrip_seams): each triangle's first index byte also names
// a chart by its normal (box mapping), and with normals the second one asks for normals.
std::vector<uint8_t> to_roundtrip(const strata::Mesh& m, int bits, bool raw, bool charts = false, bool normals = false) {
  if (m.vertex_count() > (size_t)fuzz_roundtrip::kMaxVertices) throw std::runtime_error("seed mesh too large for fuzz_roundtrip");
  float lim = 0;
  for (float p : m.positions) lim = std::max(lim, std::fabs(p));
  std::vector<uint8_t> v;
  v.push_back((uint8_t)(bits - 8 + 9 * 4));  // 4 simplification rounds
  v.push_back((uint8_t)(1 | (raw ? 2 : 0) | (1 << 2)));  // verify, scale index 1 (1/64), offset 0
  v.push_back((uint8_t)(m.vertex_count() - 1));
  for (float p : m.positions) {
    if (raw) {
      uint32_t u;
      std::memcpy(&u, &p, 4);
      for (int k = 0; k < 4; ++k) v.push_back((uint8_t)(u >> (8 * k)));
    } else {
      v.push_back((uint8_t)(int8_t)std::lround(lim > 0 ? p / lim * 100 : 0));
    }
  }
  const uint32_t nv = (uint32_t)m.vertex_count();
  for (size_t c = 0; c < m.triangles.size(); ++c) {
    uint32_t b = m.triangles[c];
    if (charts && c % 3 == 0) {
      const float* p[3];
      for (int j = 0; j < 3; ++j) p[j] = &m.positions[3 * (size_t)m.triangles[c + j]];
      double e[3], f[3];
      for (int k = 0; k < 3; ++k) e[k] = (double)p[1][k] - p[0][k], f[k] = (double)p[2][k] - p[0][k];
      const double n[3] = {e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]};
      int ax = 0;
      for (int k = 1; k < 3; ++k)
        if (std::fabs(n[k]) > std::fabs(n[ax])) ax = k;
      b += nv * (uint32_t)((2 * ax + (n[ax] > 0)) % 4);
    }
    if (normals && c == 1) b += nv;
    v.push_back((uint8_t)b);
  }
  return v;
}

// fuzz_records input (records.cpp): mode, ring parameters, then one segment per level packet
// of the stream: its connectivity and geometry sections as the c and g bytes (at most 255
// each), so the record decoders start from real coder output.
std::vector<uint8_t> records_seed(const std::vector<uint8_t>& s, int bits, uint32_t salt) {
  std::vector<uint8_t> v = {(uint8_t)(((bits - 8) << 4) | (salt & 7)), (uint8_t)(salt * 7), 5, 6, 7, 9, 11, 13};
  size_t pos = s[6];  // the header's length
  for (int packet = 0; pos < s.size(); ++packet) {
    strata::PacketView pk;
    size_t used = 0;
    if (strata::packet_read(&s[pos], s.size() - pos, 0xFFFFFFFFu, &pk, &used) != STRATA_OK) break;
    if (pk.type == strata::kPacketLevel || pk.type == strata::kPacketContraction) {
      // The level counts: three LEB128 values, the last the connectivity bytes.
      uint64_t f[3] = {0, 0, 0};
      size_t n = 0, k = 0;
      for (; k < 3; ++k) {
        size_t u = 0;
        if (strata::leb_get(pk.payload + n, pk.payload_bytes - n, 32, &f[k], &u) != STRATA_OK) break;
        n += u;
      }
      if (k == 3) {
        const uint8_t* p = pk.payload + n;
        const uint32_t len = pk.payload_bytes - (uint32_t)n;
        const uint32_t cb = f[2] < len ? (uint32_t)f[2] : len;
        const uint32_t gb = len - cb, c = cb < 255 ? cb : 255, g = gb < 255 ? gb : 255;
        v.push_back((uint8_t)(packet * 5));
        v.push_back((uint8_t)c);
        v.insert(v.end(), p, p + c);
        v.push_back((uint8_t)g);
        v.insert(v.end(), p + cb, p + cb + g);
      }
    }
    pos += used;
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  try {
    const fs::path out = argv[1];
    const char* stream_targets[] = {"fuzz_decode_oneshot", "fuzz_decode_oneshot_nocrc", "fuzz_header", "fuzz_sizing"};
    for (const char* t : {"fuzz_decode_oneshot", "fuzz_decode_oneshot_nocrc", "fuzz_header", "fuzz_sizing",
                          "fuzz_decode_stream", "fuzz_records", "fuzz_roundtrip", "fuzz_roundtrip_seams",
                          "fuzz_mesh_parsers"}) {
      fs::remove_all(out / t);  // no stale seeds from an older generator
      fs::create_directories(out / t);
    }
    const std::pair<const char*, strata::Mesh> meshes[] = {
        {"tetrahedron", tetrahedron()}, {"grid_hole", grid_with_hole()}, {"moebius", moebius()},
        {"two_triangles", two_triangles()}, {"soup", soup()}, {"spheres", spheres()}};
    size_t files = 0;
    for (const auto& nm : meshes) {
      const std::string name = nm.first;
      const strata::Mesh& m = nm.second;
      for (int bits : {8, 12, 16})
        for (int mode = 0; mode < 12; ++mode) {
          // progressive, single-level, contracted to 2 triangles; with colors, normals and
          // uvs: progressive, single-level; the zstd profile: progressive with attributes,
          // single-level, contracted to 2 triangles
          // attribute seams (per-corner uvs and normals): progressive, contracted to 2 triangles;
          // attributes with every level's normals coded (--coarse-normals coded: no bit 8);
          // seams without the wedge history (--wedge-history off: 2.12's corner wedges)
          if (mode >= 5 && mode <= 7 && !strata::encoder_has_zstd()) continue;
          const bool progressive = mode != 1 && mode != 4 && mode != 6;
          strata::EncodeOptions opt;
          opt.position_bits = bits;
          opt.progressive = progressive;
          if (mode == 2 || mode == 7 || mode == 9) opt.base_triangles = 2;  // the small seeds reach the contraction phase too
          if (mode >= 5 && mode <= 7) opt.entropy = strata::EncodeOptions::Entropy::zstd;
          strata::Mesh ma = m;
          if (mode == 3 || mode == 4 || mode == 5 || mode == 10) meshgen::with_attributes(ma, true, true, true, bits == 16);
          opt.coarse_normals_coded = mode == 10;
          opt.wedge_history = mode != 11;
          if (mode >= 8) meshgen::with_seams(ma);
          const std::vector<uint8_t> s = strata::encode(ma, opt);
          static const char* const suffix[] = {"",           "_single",      "_contracted",  "_attributes",
                                               "_single_attributes", "_zstd_attributes", "_zstd_single",
                                               "_zstd_contracted", "_seams",       "_seams_contracted",
                                               "_coded_normals", "_seams_no_history"};
          const std::string file = name + "_" + std::to_string(bits) + suffix[mode] + ".strata";
          for (const char* t : stream_targets) write(out / t / file, s), ++files;
          // fuzz_decode_stream: 4 bytes of PRNG seed first (two chunkings per stream).
          for (uint32_t seed : {0x12345678u, 0x9abcdef1u + (uint32_t)bits}) {
            std::vector<uint8_t> v = {(uint8_t)seed, (uint8_t)(seed >> 8), (uint8_t)(seed >> 16), (uint8_t)(seed >> 24)};
            v.insert(v.end(), s.begin(), s.end());
            write(out / "fuzz_decode_stream" / (std::to_string(seed) + "_" + file), v), ++files;
          }
          if (mode == 0) write(out / "fuzz_records" / file, records_seed(s, bits, (uint32_t)files)), ++files;
        }
      write(out / "fuzz_roundtrip" / (name + "_int8"), to_roundtrip(m, 12, false));
      write(out / "fuzz_roundtrip" / (name + "_raw"), to_roundtrip(m, 16, true));
      write(out / "fuzz_roundtrip_seams" / (name + "_int8"), to_roundtrip(m, 12, false, true));
      write(out / "fuzz_roundtrip_seams" / (name + "_raw_normals"), to_roundtrip(m, 16, true, true, true));
      const fs::path p = out / "fuzz_mesh_parsers";
      write(p / (name + ".off"), with_format_byte(0, to_off(m)));
      write(p / (name + "_ascii.ply"), with_format_byte(1, to_ply_ascii(m)));
      write(p / (name + "_binary.ply"), with_format_byte(1, to_ply_binary(m)));
      write(p / (name + ".obj"), with_format_byte(2, to_obj(m)));
      write(p / (name + "_ascii.stl"), with_format_byte(3, to_stl_ascii(m)));
      write(p / (name + "_binary.stl"), with_format_byte(3, to_stl_binary(m)));
      write(p / (name + "_sniffed.off"), with_format_byte(4, to_off(m)));
      files += 9;
    }
    // Streams a packet bound gave a header feature (flag): for every stream target, and for
    // fuzz_decode_stream after its 4 bytes of seed.
    auto bound_seed = [&](const strata::Mesh& m, size_t bound, uint32_t flag, const std::string& name) {
      strata::EncodeOptions opt;
      opt.max_packet_bytes = bound;
      const std::vector<uint8_t> s = strata::encode(m, opt);
      strata::Header h;
      if (strata::header_read(s.data(), s.size(), &h) != STRATA_OK || !(h.flags & flag))
        throw std::runtime_error("the seed " + name + " lacks the feature it is for");
      for (const char* t : stream_targets) write(out / t / (name + ".strata"), s), ++files;
      std::vector<uint8_t> v = {1, 2, 3, 4};
      v.insert(v.end(), s.begin(), s.end());
      write(out / "fuzz_decode_stream" / (name + ".strata"), v), ++files;
    };
    // A layering packet in parts (format 2.11): a sphere whose packets are kept within 256 bytes.
    bound_seed(meshgen::sphere(40, 60), 256, strata::kFlagLayeringParts, "sphere_layering_parts");
    {
      // The finest level's normals in normals packets (format 2.12), with colors and uvs too.
      strata::Mesh m = meshgen::sphere(24, 32);
      meshgen::with_attributes(m);
      bound_seed(m, 400, strata::kFlagNormalParts, "sphere_normal_packets");
    }
    std::printf("make_seeds: wrote %zu files under %s\n", files, out.string().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
