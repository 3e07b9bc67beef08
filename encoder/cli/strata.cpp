// strata: the command-line tool.
//   strata encode IN -o OUT.strata [--bits N]
//   strata decode IN.strata -o OUT.{ply,obj,off}
//   strata info IN.strata [--json]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "strata/decoder.h"
#include "strata/encoder.hpp"
#include "strata/mesh.hpp"

namespace {

int usage(FILE* f) {
  std::fprintf(f,
               "usage:\n"
               "  strata encode IN.{off,ply,obj,stl} -o OUT.strata [--bits N] [--no-verify]\n"
               "  strata decode IN.strata -o OUT.{ply,obj,off} [--ascii]\n"
               "  strata info IN.strata [--json]\n");
  return f == stderr ? 2 : 0;
}

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open");
  std::vector<uint8_t> d((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return d;
}

void write_file(const std::string& path, const std::vector<uint8_t>& d) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  f.write((const char*)d.data(), (std::streamsize)d.size());
  if (!f) throw std::runtime_error(path + ": write failed");
}

struct Args {
  std::vector<std::string> pos;
  std::string out;
  int bits = 12;
  bool json = false, ascii = false, verify = true;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 2; i < argc; ++i) {
    std::string s = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error("option " + s + " needs a value");
      return argv[++i];
    };
    if (s == "-o" || s == "--output") a.out = value();
    else if (s == "--bits") {
      std::string v = value();
      char* end = nullptr;
      long b = std::strtol(v.c_str(), &end, 10);
      if (!end || *end || b < 8 || b > 16) throw std::runtime_error("--bits takes a number from 8 to 16, got '" + v + "'");
      a.bits = (int)b;
    } else if (s == "--json") a.json = true;
    else if (s == "--ascii") a.ascii = true;
    else if (s == "--no-verify") a.verify = false;
    else if (!s.empty() && s[0] == '-') throw std::runtime_error("unknown option " + s);
    else a.pos.push_back(s);
  }
  return a;
}

struct Decoded {
  strata_header h;
  size_t workspace = 0;
  std::vector<float> positions;
  std::vector<uint32_t> indices;
};

Decoded decode_stream(const std::string& path, const std::vector<uint8_t>& d) {
  Decoded r;
  size_t need = 0;
  strata_status s = strata_peek_header(d.data(), d.size(), &r.h, &need);
  if (s != STRATA_OK) throw std::runtime_error(path + ": " + strata_status_name(s == STRATA_NEED_INPUT ? STRATA_E_TRUNCATED : s));
  s = strata_workspace_size(&r.h, &r.workspace);
  if (s != STRATA_OK) throw std::runtime_error(path + ": " + strata_status_name(s));
  std::unique_ptr<uint8_t, decltype(&std::free)> ws(
      (uint8_t*)std::aligned_alloc(STRATA_WORKSPACE_ALIGN, (r.workspace + 15) & ~(size_t)15), &std::free);
  r.positions.resize(3 * (size_t)r.h.vertex_count);
  r.indices.resize(3 * (size_t)r.h.triangle_count);
  strata_mesh_view v{};
  v.positions = r.positions.data();
  v.vertex_capacity = r.h.vertex_count;
  v.indices = r.indices.data();
  v.index_size = 4;
  v.triangle_capacity = r.h.triangle_count;
  s = strata_decode(d.data(), d.size(), ws.get(), r.workspace, &v);
  if (s != STRATA_OK) throw std::runtime_error(path + ": " + strata_status_name(s));
  return r;
}

int cmd_encode(const Args& a) {
  if (a.pos.size() != 1 || a.out.empty()) return usage(stderr);
  strata::LoadReport rep;
  auto t0 = std::chrono::steady_clock::now();
  strata::Mesh m = strata::load_mesh(a.pos[0], &rep);
  for (auto& n : rep.notes) std::fprintf(stderr, "%s: note: %s\n", a.pos[0].c_str(), n.c_str());
  if (rep.polygons_triangulated)
    std::fprintf(stderr, "%s: note: fan-triangulated %zu polygon(s)\n", a.pos[0].c_str(), rep.polygons_triangulated);
  if (rep.welded_vertices)
    std::fprintf(stderr, "%s: note: welded %zu STL corner(s) with identical positions\n", a.pos[0].c_str(), rep.welded_vertices);
  strata::EncodeOptions opt;
  opt.position_bits = a.bits;
  opt.verify = a.verify;
  strata::EncodeStats st;
  std::vector<uint8_t> out = strata::encode(m, opt, &st);
  auto t1 = std::chrono::steady_clock::now();
  for (auto& n : st.notes) std::fprintf(stderr, "%s: note: %s\n", a.pos[0].c_str(), n.c_str());
  write_file(a.out, out);
  double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  std::printf("%s: %zu triangles, %zu vertices -> %s: %zu bytes, %.2f bits/triangle "
              "(connectivity %.2f, geometry %.2f) in %.0f ms\n",
              a.pos[0].c_str(), st.triangles, st.vertices, a.out.c_str(), st.total_bytes,
              8.0 * st.total_bytes / st.triangles, 8.0 * st.connectivity_bytes / st.triangles,
              8.0 * st.geometry_bytes / st.triangles, ms);
  return 0;
}

int cmd_decode(const Args& a) {
  if (a.pos.size() != 1 || a.out.empty()) return usage(stderr);
  std::vector<uint8_t> d = read_file(a.pos[0]);
  auto t0 = std::chrono::steady_clock::now();
  Decoded r = decode_stream(a.pos[0], d);
  auto t1 = std::chrono::steady_clock::now();
  strata::Mesh m;
  m.positions = std::move(r.positions);
  m.triangles = std::move(r.indices);
  strata::save_mesh(a.out, m, a.ascii);
  std::printf("%s: %u triangles, %u vertices -> %s (decode %.2f ms, workspace %zu bytes)\n", a.pos[0].c_str(),
              r.h.triangle_count, r.h.vertex_count, a.out.c_str(),
              std::chrono::duration<double, std::milli>(t1 - t0).count(), r.workspace);
  return 0;
}

int cmd_info(const Args& a) {
  if (a.pos.size() != 1) return usage(stderr);
  std::vector<uint8_t> d = read_file(a.pos[0]);
  Decoded r = decode_stream(a.pos[0], d);  // a full decode: info only reports valid streams
  // Section sizes from the packet headers (FORMAT.md: 80-byte header, 12-byte packet headers).
  size_t pos = STRATA_HEADER_BYTES, sect[3] = {0, 0, 0};
  for (uint32_t i = 0; i < r.h.packet_count && pos + 12 <= d.size(); ++i) {
    uint32_t n = (uint32_t)d[pos + 4] | ((uint32_t)d[pos + 5] << 8) | ((uint32_t)d[pos + 6] << 16) | ((uint32_t)d[pos + 7] << 24);
    uint8_t type = d[pos];
    if (type >= 1 && type <= 2) sect[type] += n;
    pos += 12 + n;
  }
  const double T = r.h.triangle_count;
  size_t header = d.size() - sect[1] - sect[2];
  double cbits = 8.0 * sect[1] / T, gbits = 8.0 * sect[2] / T;
  if (a.json) {
    std::printf("{\n  \"file\": \"%s\",\n  \"version\": \"%u.%u\",\n  \"vertices\": %u,\n  \"triangles\": %u,\n"
                "  \"bytes\": %zu,\n  \"header_bytes\": %zu,\n  \"connectivity_bytes\": %zu,\n  \"geometry_bytes\": %zu,\n"
                "  \"bits_per_triangle\": %.4f,\n  \"connectivity_bits\": %.4f,\n  \"geometry_bits\": %.4f,\n"
                "  \"position_bits\": %u,\n  \"packets\": %u,\n  \"max_packet_bytes\": %u,\n"
                "  \"workspace_bytes\": %zu,\n  \"workspace_bytes_per_triangle\": %.2f,\n"
                "  \"levels\": [\n    {\"level\": 0, \"vertices\": %u, \"triangles\": %u, \"bytes\": %zu}\n  ]\n}\n",
                a.pos[0].c_str(), r.h.version_major, r.h.version_minor, r.h.vertex_count, r.h.triangle_count,
                d.size(), header, sect[1], sect[2], 8.0 * d.size() / T, cbits, gbits, r.h.position_bits,
                r.h.packet_count, r.h.max_packet_bytes, r.workspace, r.workspace / T, r.h.vertex_count,
                r.h.triangle_count, d.size());
  } else {
    std::printf("%s: Strata stream version %u.%u\n", a.pos[0].c_str(), r.h.version_major, r.h.version_minor);
    std::printf("  vertices       %u\n  triangles      %u\n  position bits  %u (step %g)\n", r.h.vertex_count,
                r.h.triangle_count, r.h.position_bits, (double)r.h.position_step);
    std::printf("  bytes          %zu (%.2f bits/triangle)\n", d.size(), 8.0 * d.size() / T);
    std::printf("    header+framing %6zu\n    connectivity   %6zu (%.2f bits/triangle)\n    geometry       %6zu (%.2f bits/triangle)\n",
                header, sect[1], cbits, sect[2], gbits);
    std::printf("  packets        %u (largest payload %u bytes)\n", r.h.packet_count, r.h.max_packet_bytes);
    std::printf("  workspace      %zu bytes (%.1f bytes/triangle)\n", r.workspace, r.workspace / T);
    std::printf("  levels         1\n    level 0: %u vertices, %u triangles, %zu bytes\n", r.h.vertex_count,
                r.h.triangle_count, d.size());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage(stderr);
  std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help" || cmd == "help") return usage(stdout);
  try {
    Args a = parse(argc, argv);
    if (cmd == "encode") return cmd_encode(a);
    if (cmd == "decode") return cmd_decode(a);
    if (cmd == "info") return cmd_info(a);
    std::fprintf(stderr, "strata: unknown command '%s'\n", cmd.c_str());
    return usage(stderr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "strata: error: %s\n", e.what());
    return 1;
  }
}
