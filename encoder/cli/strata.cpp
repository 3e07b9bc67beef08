// strata: the command-line tool.
//   strata encode IN -o OUT.strata [--bits N] [--single]
//   strata decode IN.strata -o OUT.{ply,obj,off} [--level K] [--bytes N]
//   strata info IN.strata [--json]
//   strata render IN.strata -o OUT.png [--levels 0,2,last|all] [--size WxH] [--edges] [--smooth] [--view az,el]
//                 [--uv-checker N] [--stream-normals] [--morph T[,T...]]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "strata/decoder.h"
#include "strata/encoder.hpp"
#include "strata/mesh.hpp"
#include "render.hpp"
#include "format.h"

#ifdef STRATA_COUNT_DECISIONS
extern "C" unsigned long long strata_decision_counts[6];  // common/src/rc.h
#endif

namespace {

int usage(FILE* f) {
  std::fprintf(f,
               "usage:\n"
               "  strata encode IN.{off,ply,obj,stl} -o OUT.strata [--bits N] [--bits-coarse N] [--single] [--no-verify]\n"
               "                [--preserve-topology] [--base-triangles N] [--contraction-order quadric|paper]\n"
               "                [--contraction-placement vertex|centroid] [--inter-records compact|full]\n"
               "                [--count-contexts sides|previous] [--residual-priming on|off]\n"
               "                [--contraction-records compact|ring|full] [--base-priming on|off] [--contraction-batch F]\n"
               "                [--wedge-repeats on|off] [--wedge-history on|off] [--seam-contraction on|off]\n"
               "                [--removal-order error|topology] [--error-quantile Q]\n"
               "                [--error-cap E] [--error-accumulate] [--layering-stop F]\n"
               "                [--level-growth G] [--split-rounds on|off] [--max-packet-bytes N]\n"
               "                [--color-bits N] [--normal-bits N] [--uv-bits N] [--no-attributes]\n"
               "                [--coarse-normals computed|coded]\n"
               "                [--intra-predictor 0..3|auto] [--plane-residuals auto|on|off] [--attribute-predictor 0..9|auto]\n"
               "                [--zstd] [--zstd-level N]\n"
               "  strata decode IN.strata -o OUT.{ply,obj,off} [--level K] [--bytes N] [--chunk N] [--ascii]\n"
               "  strata info IN.strata [--json]\n"
               "  strata bench IN.strata [--json] [--repeat R] [--budget UNITS]\n"
               "  strata render IN.strata -o OUT.png [--levels 0,2,last|all] [--size WxH] [--edges] [--smooth]\n"
               "                [--view AZ,EL] [--uv-checker N]  (N squares per uv unit: the texture mapping and its seams)\n"
               "                [--stream-normals]  (shade with the stream's decoded normals)\n"
               "                [--morph T[,T...]]  (each level once per T in [0, 1]: its geomorph from the level before)\n");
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
  int bits_coarse = 0;  // 0: --bits
  long level = -1;           // decode: -1 = finest
  long long bytes = -1;      // decode: -1 = whole stream
  size_t chunk = 0;          // decode: feed the streaming decoder this many bytes at a time
  int repeat = 0;            // bench: decodes to time (0: about a second's worth)
  uint32_t budget = 0;       // bench: also time strata_decoder_step_budget with this many units a call
  bool json = false, ascii = false, verify = true, single = false, preserve_topology = false;
  long base_triangles = 32;  // encode: the contracted base's size at most
  long long max_packet_bytes = 0;  // encode: --max-packet-bytes (0: no bound)
  bool attributes = true;    // encode: code colors, normals and uvs when the mesh has them
  bool coarse_normals_coded = false;  // encode: --coarse-normals coded
  bool zstd = false;         // encode: the zstd entropy profile
  int zstd_level = 19;
  int intra_predictor = -1, attribute_predictor = -1;  // encode: -1 = auto
  int plane_residuals = -1;                             // encode: -1 = auto, 0 off, 1 on
  bool paper_order = false;  // encode: --contraction-order paper
  bool centroid_placement = false;  // encode: --contraction-placement centroid
  bool full_inter = false;          // encode: --inter-records full (2.4's records)
  bool previous_counts = false;     // encode: --count-contexts previous (2.5's count contexts)
  bool unprimed = false;            // encode: --residual-priming off (2.6's residual models)
  bool unprimed_base = false;       // encode: --base-priming off (2.8's base geometry)
  bool no_wedge_repeats = false;    // encode: --wedge-repeats off (2.8's wedge values)
  bool no_wedge_history = false;    // encode: --wedge-history off (2.12's corner wedges)
  bool no_seam_contraction = false;  // encode: --seam-contraction off
  int contract_records = 0;         // encode: --contraction-records compact (0), ring (1: 2.8's), full (2: 2.7's)
  bool topology_removal = false;  // encode: --removal-order topology
  double error_quantile = strata::EncodeOptions{}.error_quantile;
  bool error_accumulate = false;  // encode: --error-accumulate
  double error_cap = strata::EncodeOptions{}.error_cap, layering_stop = strata::EncodeOptions{}.layering_stop;
  double level_growth = strata::EncodeOptions{}.level_growth;  // encode: --level-growth
  double contraction_batch = strata::EncodeOptions{}.contraction_batch;  // encode: --contraction-batch
  bool no_split = false;                                       // encode: --split-rounds off
  int color_bits = strata::EncodeOptions{}.color_bits, normal_bits = strata::EncodeOptions{}.normal_bits,
      uv_bits = strata::EncodeOptions{}.uv_bits;
  strata::render::RenderOptions render;  // render
};

// The index of v among the option's names; anything else is an error naming them.
size_t parse_choice(const std::string& opt, const std::string& v, std::initializer_list<const char*> names) {
  std::string list;
  size_t i = 0;
  for (const char* n : names) {
    if (v == n) return i;
    list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string(n);
    ++i;
  }
  throw std::runtime_error(opt + " takes " + list + ", got '" + v + "'");
}

long long parse_number(const std::string& opt, const std::string& v, long long lo, long long hi) {
  char* end = nullptr;
  long long x = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || !end || *end || x < lo || x > hi)
    throw std::runtime_error(opt + " takes a number from " + std::to_string(lo) + " to " + std::to_string(hi) +
                             ", got '" + v + "'");
  return x;
}

// "WxH" for --size: two whole numbers.
void parse_size(const std::string& v, int* w, int* h) {
  const size_t x = v.find('x');
  if (x == std::string::npos) throw std::runtime_error("--size takes WxH (e.g. 1280x400), got '" + v + "'");
  *w = (int)parse_number("--size width", v.substr(0, x), 1, 16384);
  *h = (int)parse_number("--size height", v.substr(x + 1), 1, 16384);
}

// "AZ,EL" for --view: degrees, elevation within -89..89.
void parse_view(const std::string& v, double* az, double* el) {
  const size_t c = v.find(',');
  auto num = [&](const std::string& t, double lo, double hi, const char* what) {
    char* end = nullptr;
    double x = std::strtod(t.c_str(), &end);
    if (t.empty() || !end || *end || !(x >= lo && x <= hi))
      throw std::runtime_error(std::string("--view takes AZ,EL in degrees (") + what + "), got '" + v + "'");
    return x;
  };
  if (c == std::string::npos) throw std::runtime_error("--view takes AZ,EL in degrees (e.g. 30,20), got '" + v + "'");
  *az = num(v.substr(0, c), -360, 360, "azimuth -360 to 360");
  *el = num(v.substr(c + 1), -89, 89, "elevation -89 to 89");
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 2; i < argc; ++i) {
    std::string s = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error("option " + s + " needs a value");
      return argv[++i];
    };
    if (s == "-o" || s == "--output") a.out = value();
    else if (s == "--bits") a.bits = (int)parse_number(s, value(), 8, 16);
    else if (s == "--bits-coarse") a.bits_coarse = (int)parse_number(s, value(), 8, 16);
    else if (s == "--level") a.level = (long)parse_number(s, value(), 0, 1000000);
    else if (s == "--bytes") a.bytes = parse_number(s, value(), 0, (long long)1 << 50);
    else if (s == "--chunk") a.chunk = (size_t)parse_number(s, value(), 1, (long long)1 << 40);
    else if (s == "--repeat") a.repeat = (int)parse_number(s, value(), 1, 100000);
    else if (s == "--budget") a.budget = (uint32_t)parse_number(s, value(), 1, 0xFFFFFFFFll);
    else if (s == "--json") a.json = true;
    else if (s == "--ascii") a.ascii = true;
    else if (s == "--no-verify") a.verify = false;
    else if (s == "--single") a.single = true;
    else if (s == "--preserve-topology") a.preserve_topology = true;
    else if (s == "--base-triangles") a.base_triangles = (long)parse_number(s, value(), 1, 0x3FFFFFFF);
    else if (s == "--max-packet-bytes") a.max_packet_bytes = parse_number(s, value(), 256, 0xFFFFFFFFll);
    else if (s == "--color-bits") a.color_bits = (int)parse_number(s, value(), 1, 16);
    else if (s == "--normal-bits") a.normal_bits = (int)parse_number(s, value(), 2, 16);
    else if (s == "--uv-bits") a.uv_bits = (int)parse_number(s, value(), 1, 16);
    else if (s == "--no-attributes") a.attributes = false;
    else if (s == "--coarse-normals") a.coarse_normals_coded = parse_choice(s, value(), {"computed", "coded"}) == 1;
    else if (s == "--contraction-placement") a.centroid_placement = parse_choice(s, value(), {"vertex", "centroid"}) == 1;
    else if (s == "--inter-records") a.full_inter = parse_choice(s, value(), {"compact", "full"}) == 1;
    else if (s == "--count-contexts") a.previous_counts = parse_choice(s, value(), {"sides", "previous"}) == 1;
    else if (s == "--residual-priming") a.unprimed = parse_choice(s, value(), {"on", "off"}) == 1;
    else if (s == "--base-priming") a.unprimed_base = parse_choice(s, value(), {"on", "off"}) == 1;
    else if (s == "--wedge-repeats") a.no_wedge_repeats = parse_choice(s, value(), {"on", "off"}) == 1;
    else if (s == "--wedge-history") a.no_wedge_history = parse_choice(s, value(), {"on", "off"}) == 1;
    else if (s == "--seam-contraction") a.no_seam_contraction = parse_choice(s, value(), {"on", "off"}) == 1;
    else if (s == "--contraction-records") a.contract_records = parse_choice(s, value(), {"compact", "ring", "full"});
    else if (s == "--contraction-order") a.paper_order = parse_choice(s, value(), {"quadric", "paper"}) == 1;
    else if (s == "--removal-order") a.topology_removal = parse_choice(s, value(), {"error", "topology"}) == 1;
    else if (s == "--error-quantile") {
      const std::string v = value();
      char* end = nullptr;
      a.error_quantile = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !(a.error_quantile > 0 && a.error_quantile <= 1))
        throw std::runtime_error("--error-quantile takes a number in (0, 1], got '" + v + "'");
    }
    else if (s == "--error-cap" || s == "--layering-stop" || s == "--contraction-batch") {
      const std::string v = value();
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !(x >= 0 && x <= 1)) throw std::runtime_error(s + " takes a number in [0, 1], got '" + v + "'");
      (s == "--error-cap" ? a.error_cap : s == "--layering-stop" ? a.layering_stop : a.contraction_batch) = x;
    }
    else if (s == "--level-growth") {
      const std::string v = value();
      char* end = nullptr;
      a.level_growth = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !(a.level_growth >= 1.05 && a.level_growth <= 16))
        throw std::runtime_error("--level-growth takes a number in [1.05, 16], got '" + v + "'");
    }
    else if (s == "--split-rounds") a.no_split = parse_choice(s, value(), {"on", "off"}) == 1;
    else if (s == "--error-accumulate") a.error_accumulate = true;
    else if (s == "--zstd") a.zstd = true;
    else if (s == "--zstd-level") { a.zstd = true; a.zstd_level = (int)parse_number(s, value(), 1, 22); }
    else if (s == "--intra-predictor") { const std::string v = value(); a.intra_predictor = v == "auto" ? -1 : (int)parse_number(s, v, 0, 3); }
    else if (s == "--plane-residuals") {
      const int mode[] = {-1, 1, 0};
      a.plane_residuals = mode[parse_choice(s, value(), {"auto", "on", "off"})];
    }
    else if (s == "--attribute-predictor") { const std::string v = value(); a.attribute_predictor = v == "auto" ? -1 : (int)parse_number(s, v, 0, 9); }
    else if (s == "--levels") a.render.levels = value();
    else if (s == "--size") parse_size(value(), &a.render.width, &a.render.height);
    else if (s == "--view") parse_view(value(), &a.render.azimuth, &a.render.elevation);
    else if (s == "--edges") a.render.edges = true;
    else if (s == "--smooth") a.render.smooth = true;
    else if (s == "--uv-checker") a.render.uv_checker = (int)std::stol(value());
    else if (s == "--stream-normals") a.render.stream_normals = true;
    else if (s == "--morph") a.render.morph = strata::render::parse_morph(value());
    else if (!s.empty() && s[0] == '-') throw std::runtime_error("unknown option " + s);
    else a.pos.push_back(s);
  }
  return a;
}

struct Decoded {
  strata_header h;
  size_t workspace = 0;
  strata_decode_result res{};
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  std::vector<float> colors, normals, uvs;  // when the stream has them
  std::vector<uint32_t> sources;            // per output vertex, its stream vertex (seams)
  int color_components() const { return (h.flags & STRATA_FLAG_COLOR_ALPHA) ? 4 : 3; }
};

// An output view over buffers sized for the stream's finest level, 32-bit indices, and the
// stream's attributes.
strata_mesh_view view_of(Decoded& r) {
  const strata_header& h = r.h;
  const uint32_t nv = h.output_vertex_count;  // with seams: a vertex per wedge
  r.positions.resize(3 * (size_t)nv);
  r.indices.resize(3 * (size_t)h.triangle_count);
  r.sources.resize(nv);
  strata_mesh_view v{};
  v.positions = r.positions.data();
  v.vertex_capacity = nv;
  v.source_vertices = r.sources.data();
  v.indices = r.indices.data();
  v.index_size = 4;
  v.triangle_capacity = h.triangle_count;
  if (h.flags & STRATA_FLAG_COLORS) {
    r.colors.resize((size_t)r.color_components() * nv);
    v.colors = r.colors.data();
  }
  if (h.flags & STRATA_FLAG_NORMALS) {
    r.normals.resize(3 * (size_t)nv);
    v.normals = r.normals.data();
  }
  if (h.flags & STRATA_FLAG_UVS) {
    r.uvs.resize(2 * (size_t)nv);
    v.uvs = r.uvs.data();
  }
  return v;
}

// Trims the buffers to the counts a decode reported.
void trim(Decoded& r, const strata_mesh_view& v) {
  r.positions.resize(3 * (size_t)v.vertex_count);
  r.indices.resize(3 * (size_t)v.triangle_count);
  r.sources.resize(v.vertex_count);
  if (!r.colors.empty()) r.colors.resize((size_t)r.color_components() * v.vertex_count);
  if (!r.normals.empty()) r.normals.resize(3 * (size_t)v.vertex_count);
  if (!r.uvs.empty()) r.uvs.resize(2 * (size_t)v.vertex_count);
}

// Decodes up to `level` (-1: all) from the first `bytes` bytes (-1: all of them).
Decoded decode_stream(const std::string& path, const std::vector<uint8_t>& d, long level = -1, long long bytes = -1) {
  Decoded r;
  size_t need = 0;
  size_t n = bytes < 0 ? d.size() : (size_t)std::min<long long>(bytes, (long long)d.size());
  strata_status s = strata_peek_header(d.data(), n, &r.h, &need);
  if (s == STRATA_NEED_INPUT)
    throw std::runtime_error(path + ": the first " + std::to_string(n) + " bytes hold no complete header (" +
                             std::to_string(need) + " needed)");
  if (s != STRATA_OK) throw std::runtime_error(path + ": " + strata_status_name(s));
  s = strata_workspace_size(&r.h, &r.workspace);
  if (s != STRATA_OK) throw std::runtime_error(path + ": " + strata_status_name(s));
  std::unique_ptr<uint8_t, decltype(&std::free)> ws(
      (uint8_t*)std::aligned_alloc(STRATA_WORKSPACE_ALIGN, (r.workspace + 15) & ~(size_t)15), &std::free);
  strata_mesh_view v = view_of(r);
  strata_decode_options o{};
  o.max_level = level < 0 ? STRATA_ALL_LEVELS : (uint32_t)level;
  o.allow_partial = bytes >= 0;
  s = strata_decode_ex(d.data(), n, ws.get(), r.workspace, &o, &v, nullptr, &r.res);
  if (s != STRATA_OK) throw std::runtime_error(path + ": " + strata_status_name(s));
  trim(r, v);
  return r;
}

int cmd_encode(const Args& a) {
  if (a.pos.size() != 1 || a.out.empty()) return usage(stderr);
  strata::LoadReport rep;
  auto t0 = std::chrono::steady_clock::now();
  strata::Mesh m = strata::load_mesh(a.pos[0], &rep);
  for (const std::string& n : rep.notes) {
    // The reader's notes already start with the file name.
    const std::string prefix = a.pos[0] + ": ";
    std::string text = n.compare(0, prefix.size(), prefix) == 0 ? n.substr(prefix.size()) : n;
    std::fprintf(stderr, "%s: note: %s\n", a.pos[0].c_str(), text.c_str());
  }
  if (rep.polygons_triangulated)
    std::fprintf(stderr, "%s: note: fan-triangulated %zu polygon(s)\n", a.pos[0].c_str(), rep.polygons_triangulated);
  if (rep.welded_vertices)
    std::fprintf(stderr, "%s: note: welded %zu STL corner(s) with identical positions\n", a.pos[0].c_str(), rep.welded_vertices);
  strata::EncodeOptions opt;
  opt.position_bits = a.bits;
  opt.coarse_bits = a.bits_coarse;
  opt.verify = a.verify;
  opt.progressive = !a.single;
  opt.preserve_topology = a.preserve_topology;
  opt.base_triangles = (uint32_t)a.base_triangles;
  opt.max_packet_bytes = (size_t)a.max_packet_bytes;
  opt.attributes = a.attributes;
  opt.coarse_normals_coded = a.coarse_normals_coded;
  opt.color_bits = a.color_bits;
  opt.normal_bits = a.normal_bits;
  opt.uv_bits = a.uv_bits;
  opt.intra_predictor = a.intra_predictor;
  opt.plane_residuals = a.plane_residuals;
  if (a.paper_order) opt.contraction_order = strata::EncodeOptions::ContractionOrder::paper;
  if (a.centroid_placement) opt.contraction_placement = strata::EncodeOptions::ContractionPlacement::centroid;
  opt.compact_inter = !a.full_inter;
  opt.count_contexts = !a.previous_counts;
  opt.primed_residuals = !a.unprimed;
  opt.compact_contraction = a.contract_records != 2;
  opt.star_records = a.contract_records == 0;
  opt.primed_base = !a.unprimed_base;
  opt.wedge_repeats = !a.no_wedge_repeats;
  opt.wedge_history = !a.no_wedge_history;
  opt.seam_contraction = !a.no_seam_contraction;
  opt.contraction_batch = a.contraction_batch;
  if (a.topology_removal) opt.removal_order = strata::EncodeOptions::RemovalOrder::topology;
  opt.error_quantile = a.error_quantile;
  opt.error_cap = a.error_cap;
  opt.error_accumulate = a.error_accumulate;
  opt.layering_stop = a.layering_stop;
  opt.level_growth = a.level_growth;
  opt.split_rounds = !a.no_split;
  opt.attribute_predictor = a.attribute_predictor;
  if (a.zstd) opt.entropy = strata::EncodeOptions::Entropy::zstd;
  opt.zstd_level = a.zstd_level;
  strata::EncodeStats st;
  std::vector<uint8_t> out;
  try {
    out = strata::encode(m, opt, &st);
  } catch (const strata::EncodeError& e) {
    throw std::runtime_error(a.pos[0] + ": " + e.what());  // every refusal names the file
  }
  auto t1 = std::chrono::steady_clock::now();
  for (auto& n : st.notes) std::fprintf(stderr, "%s: note: %s\n", a.pos[0].c_str(), n.c_str());
  write_file(a.out, out);
  double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  std::printf("%s: %zu triangles, %zu vertices -> %s: %zu bytes, %.2f bits/triangle "
              "(connectivity %.2f, geometry %.2f), %zu levels from %zu triangles, in %.0f ms\n",
              a.pos[0].c_str(), st.triangles, st.vertices, a.out.c_str(), st.total_bytes,
              8.0 * st.total_bytes / st.triangles, 8.0 * st.connectivity_bytes / st.triangles,
              8.0 * st.geometry_bytes / st.triangles, st.levels.size(), st.base_triangles, ms);
  if (st.zstd)
    std::printf("  zstd profile (level %d): %zu bytes against %zu range-coded (%.3fx); decompressed packets up to %zu bytes\n",
                a.zstd_level, st.total_bytes, st.range_bytes, (double)st.total_bytes / st.range_bytes, st.unpacked_bytes);
  if (a.max_packet_bytes)
    std::printf("  packets of at most %lld bytes: the largest payload %zu bytes, %zu levels (%zu encoding pass%s)\n",
                a.max_packet_bytes, st.max_packet_bytes, st.levels.size(), st.encode_passes,
                st.encode_passes == 1 ? "" : "es");
  if (st.attribute_flags)
    std::printf("  attributes:%s%s%s %zu bytes, %.2f bits/vertex\n", (st.attribute_flags & STRATA_FLAG_COLORS) ? " colors" : "",
                (st.attribute_flags & STRATA_FLAG_NORMALS) ? " normals" : "", (st.attribute_flags & STRATA_FLAG_UVS) ? " uvs" : "",
                st.attribute_bytes, 8.0 * st.attribute_bytes / st.vertices);
  if (st.contractions) {
    // The paper's estimate for a contraction's connectivity: log2 of the vertex count (the
    // survivor's index) plus a few bits per incident triangle.
    std::printf("  contraction phase: %zu contractions (%zu of holes; %zu keep the topology; %zu ring records, %zu of them star records) in %zu "
                "levels (from %zu triangles to %zu; the input's topology from level %zu, %zu triangles): connectivity "
                "%.1f bits and geometry %.1f bits per contraction (the paper's estimate: %.1f), layering packet %zu "
                "bytes\n",
                st.contractions, st.contraction_holes, st.preserving_contractions, st.contraction_ring_records,
                st.contraction_star_records, st.contraction_levels,
                st.preserving_base_triangles,
                st.base_triangles, st.topology_level, st.levels[st.topology_level].triangles,
                st.contraction_bits / st.contractions, 8.0 * st.contraction_geometry_bytes / st.contractions,
                st.contraction_paper_bits / st.contractions,
                st.layering_bytes);
  }
  return 0;
}

// The streaming path: the decoder fed `chunk` bytes at a time, up to `level` (or the finest
// level the first `bytes` bytes complete).
Decoded decode_chunked(const std::string& path, const std::vector<uint8_t>& d, size_t chunk, long level,
                       long long bytes) {
  Decoded r;
  size_t need = 0;
  const size_t n = bytes < 0 ? d.size() : (size_t)std::min<long long>(bytes, (long long)d.size());
  strata_status s = strata_peek_header(d.data(), n, &r.h, &need);
  if (s != STRATA_OK) throw std::runtime_error(path + ": " + strata_status_name(s == STRATA_NEED_INPUT ? STRATA_E_TRUNCATED : s));
  s = strata_decoder_workspace_size(&r.h, &r.workspace);
  if (s != STRATA_OK) throw std::runtime_error(path + ": " + strata_status_name(s));
  std::unique_ptr<uint8_t, decltype(&std::free)> ws(
      (uint8_t*)std::aligned_alloc(STRATA_WORKSPACE_ALIGN, (r.workspace + 15) & ~(size_t)15), &std::free);
  strata_decoder* dec = nullptr;
  s = strata_decoder_init(ws.get(), r.workspace, &r.h, &dec);
  if (s != STRATA_OK) throw std::runtime_error(path + ": " + strata_status_name(s));
  size_t pos = 0;
  bool have_level = false;
  while (true) {
    s = strata_decoder_step(dec);
    if (s == STRATA_LEVEL_READY) {
      have_level = true;
      strata_progress p;
      strata_decoder_progress(dec, &p);
      if (level >= 0 && p.level >= (uint32_t)level) break;
      continue;
    }
    if (s == STRATA_END) break;
    if (s != STRATA_NEED_INPUT) throw std::runtime_error(path + ": " + strata_status_name(s));
    if (pos >= n) {
      if (!have_level) throw std::runtime_error(path + ": " + strata_status_name(STRATA_E_TRUNCATED));
      break;
    }
    size_t used = 0;
    s = strata_decoder_feed(dec, d.data() + pos, std::min(chunk, n - pos), &used);
    if (strata_is_error(s)) throw std::runtime_error(path + ": " + strata_status_name(s));
    pos += used;
  }
  strata_mesh_view v = view_of(r);
  s = strata_decoder_export(dec, &v, nullptr);
  if (s != STRATA_OK) throw std::runtime_error(path + ": " + strata_status_name(s));
  strata_progress p;
  strata_decoder_progress(dec, &p);
  r.res.level = p.level;
  r.res.level_count = p.level_count;
  r.res.bytes_used = p.bytes_consumed;
  trim(r, v);
  return r;
}

int cmd_decode(const Args& a) {
  if (a.pos.size() != 1 || a.out.empty()) return usage(stderr);
  std::vector<uint8_t> d = read_file(a.pos[0]);
  auto t0 = std::chrono::steady_clock::now();
  Decoded r = a.chunk ? decode_chunked(a.pos[0], d, a.chunk, a.level, a.bytes) : decode_stream(a.pos[0], d, a.level, a.bytes);
  auto t1 = std::chrono::steady_clock::now();
  if (a.level >= 0 && (uint32_t)a.level >= r.h.level_count)
    std::fprintf(stderr, "%s: note: the stream has %u levels; decoded the finest (%u)\n", a.pos[0].c_str(),
                 r.h.level_count, r.res.level);
  strata::Mesh m;
  if (r.h.flags & STRATA_FLAG_WEDGES) {
    // Seams: one position per stream vertex, the normals and uvs per corner (OBJ's vn/vt
    // indices; formats without per-corner attributes get the positions and say what they drop).
    uint32_t nv = 0;
    for (uint32_t s : r.sources) nv = std::max(nv, s + 1);
    m.positions.assign(3 * (size_t)nv, 0.0f);
    for (size_t o = 0; o < r.sources.size(); ++o)
      for (int k = 0; k < 3; ++k) m.positions[3 * (size_t)r.sources[o] + k] = r.positions[3 * o + k];
    m.triangles.resize(r.indices.size());
    for (size_t c = 0; c < r.indices.size(); ++c) m.triangles[c] = r.sources[r.indices[c]];
    if (!r.colors.empty()) {  // colors are per vertex: the first wedge's
      m.colors.components = r.color_components();
      m.colors.values.assign((size_t)m.colors.components * nv, 0.0f);
      for (size_t o = r.sources.size(); o-- > 0;)
        for (int k = 0; k < m.colors.components; ++k)
          m.colors.values[(size_t)m.colors.components * r.sources[o] + k] = r.colors[(size_t)m.colors.components * o + k];
    }
    if (!r.normals.empty()) m.normals.components = 3, m.normals.values = std::move(r.normals), m.normals.corners = r.indices;
    if (!r.uvs.empty()) m.uvs.components = 2, m.uvs.values = std::move(r.uvs), m.uvs.corners = r.indices;
  } else {
    m.positions = std::move(r.positions);
    m.triangles = std::move(r.indices);
    if (!r.colors.empty()) m.colors.components = r.color_components(), m.colors.values = std::move(r.colors);
    if (!r.normals.empty()) m.normals.components = 3, m.normals.values = std::move(r.normals);
    if (!r.uvs.empty()) m.uvs.components = 2, m.uvs.values = std::move(r.uvs);
  }
  strata::save_mesh(a.out, m, a.ascii);
  std::printf("%s: level %u of %u (%zu triangles, %zu vertices, %llu bytes used) -> %s (decode %.2f ms, workspace %zu bytes)\n",
              a.pos[0].c_str(), r.res.level, r.h.level_count - 1, m.triangle_count(), m.vertex_count(),
              (unsigned long long)r.res.bytes_used, a.out.c_str(),
              std::chrono::duration<double, std::milli>(t1 - t0).count(), r.workspace);
  return 0;
}

// The calling thread's CPU time in ms: a step call's own work, without the time the machine
// gives other processes (wall time where the clock is missing).
double thread_ms() {
#if defined(CLOCK_THREAD_CPUTIME_ID)
  timespec t;
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) == 0) return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
#endif
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Decodes the whole stream in process, repeatedly, into buffers allocated once.
int cmd_bench(const Args& a) {
  if (a.pos.size() != 1) return usage(stderr);
  std::vector<uint8_t> d = read_file(a.pos[0]);
  strata_header h;
  size_t need = 0, wsz = 0;
  strata_status s = strata_peek_header(d.data(), d.size(), &h, &need);
  if (s == STRATA_OK) s = strata_workspace_size(&h, &wsz);
  if (s != STRATA_OK) throw std::runtime_error(a.pos[0] + ": " + strata_status_name(s));
  std::unique_ptr<uint8_t, decltype(&std::free)> ws(
      (uint8_t*)std::aligned_alloc(STRATA_WORKSPACE_ALIGN, (wsz + 15) & ~(size_t)15), &std::free);
  Decoded r;
  r.h = h;
  auto once = [&]() {
    strata_mesh_view v = view_of(r);
    auto t0 = std::chrono::steady_clock::now();
    strata_status st = strata_decode(d.data(), d.size(), ws.get(), wsz, &v);
    auto t1 = std::chrono::steady_clock::now();
    if (st != STRATA_OK) throw std::runtime_error(a.pos[0] + ": " + strata_status_name(st));
    return std::chrono::duration<double, std::milli>(t1 - t0).count();
  };
#ifdef STRATA_COUNT_DECISIONS
  for (unsigned long long& n : strata_decision_counts) n = 0;
#endif
  std::vector<double> ms{once()};  // also the warm-up
#ifdef STRATA_COUNT_DECISIONS
  const unsigned long long n_decisions = strata_decision_counts[0], n_direct = strata_decision_counts[1],
                           n_uints = strata_decision_counts[2], n_prefix = strata_decision_counts[3],
                           n_hi = strata_decision_counts[4], n_sign = strata_decision_counts[5];
#endif
  int reps = a.repeat ? a.repeat : std::max(5, std::min(200, (int)(1000.0 / std::max(ms[0], 0.01))));
  ms.clear();
  for (int i = 0; i < reps; ++i) ms.push_back(once());
  std::sort(ms.begin(), ms.end());
  const double med = ms[ms.size() / 2];
  const double mtris = h.triangle_count / (med * 1000.0);
  // Per level: the streaming decoder, the whole stream fed, each step (one packet) timed; a
  // packet that completes no level (the layering packet) counts towards the next level. The
  // export of the finest level is timed apart. Medians over the repeats.
  size_t dws = 0;
  if (strata_decoder_workspace_size(&h, &dws) != STRATA_OK) throw std::runtime_error(a.pos[0] + ": decoder workspace");
  std::unique_ptr<uint8_t, decltype(&std::free)> dmem(
      (uint8_t*)std::aligned_alloc(STRATA_WORKSPACE_ALIGN, (dws + 15) & ~(size_t)15), &std::free);
  std::vector<std::vector<double>> level_ms(h.level_count);
  std::vector<uint32_t> level_tris(h.level_count, 0);
  std::vector<double> export_ms, longest_step;
  for (int i = 0; i < reps; ++i) {
    strata_decoder* dec = nullptr;
    if (strata_decoder_init(dmem.get(), dws, &h, &dec) != STRATA_OK) throw std::runtime_error(a.pos[0] + ": decoder init");
    size_t at = 0;
    double pending = 0, longest = 0;
    std::vector<double> t(h.level_count, 0.0);
    for (;;) {
      auto t0 = std::chrono::steady_clock::now();
      const double c0 = thread_ms();
      const strata_status st = strata_decoder_step(dec);
      const double c1 = thread_ms();
      auto t1 = std::chrono::steady_clock::now();
      pending += std::chrono::duration<double, std::milli>(t1 - t0).count();
      longest = std::max(longest, c1 - c0);
      if (st == STRATA_LEVEL_READY) {
        strata_progress p;
        strata_decoder_progress(dec, &p);
        if (p.level < h.level_count) t[p.level] += pending;
        pending = 0;
        continue;
      }
      if (st == STRATA_END) break;
      if (st != STRATA_NEED_INPUT) throw std::runtime_error(a.pos[0] + ": " + strata_status_name(st));
      size_t used = 0;
      const strata_status fs = strata_decoder_feed(dec, d.data() + at, d.size() - at, &used);
      if (strata_is_error(fs) || (used == 0 && at == d.size())) throw std::runtime_error(a.pos[0] + ": streaming decode");
      at += used;
    }
    strata_mesh_view v = view_of(r);
    auto e0 = std::chrono::steady_clock::now();
    if (strata_decoder_export(dec, &v, nullptr) != STRATA_OK) throw std::runtime_error(a.pos[0] + ": export");
    auto e1 = std::chrono::steady_clock::now();
    export_ms.push_back(std::chrono::duration<double, std::milli>(e1 - e0).count());
    longest_step.push_back(longest);
    for (uint32_t k = 0; k < h.level_count; ++k) level_ms[k].push_back(t[k]);
  }
  // --budget: the same streaming decode with strata_decoder_step_budget, every call timed: the
  // longest call (a frame's share) and the whole decode, medians over the repeats.
  std::vector<double> budget_total, budget_longest;
  uint64_t budget_calls = 0;
  for (int i = 0; a.budget && i < reps; ++i) {
    strata_decoder* dec = nullptr;
    if (strata_decoder_init(dmem.get(), dws, &h, &dec) != STRATA_OK) throw std::runtime_error(a.pos[0] + ": decoder init");
    size_t at = 0;
    double total = 0, longest = 0;
    uint64_t calls = 0;
    for (;;) {
      auto t0 = std::chrono::steady_clock::now();
      const double c0 = thread_ms();
      const strata_status st = strata_decoder_step_budget(dec, a.budget);
      const double c1 = thread_ms();
      auto t1 = std::chrono::steady_clock::now();
      total += std::chrono::duration<double, std::milli>(t1 - t0).count();
      longest = std::max(longest, c1 - c0);
      ++calls;
      if (st == STRATA_END) break;
      if (st == STRATA_LEVEL_READY || st == STRATA_IN_PROGRESS) continue;
      if (st != STRATA_NEED_INPUT) throw std::runtime_error(a.pos[0] + ": " + strata_status_name(st));
      size_t used = 0;
      const strata_status fs = strata_decoder_feed(dec, d.data() + at, d.size() - at, &used);
      if (strata_is_error(fs) || (used == 0 && at == d.size())) throw std::runtime_error(a.pos[0] + ": streaming decode");
      at += used;
    }
    budget_total.push_back(total);
    budget_longest.push_back(longest);
    budget_calls = calls;
  }
  {
    std::vector<strata_level_info> li(h.level_count);
    uint32_t n = 0;
    if (strata_stream_levels(d.data(), d.size(), li.data(), h.level_count, &n) == STRATA_OK)
      for (uint32_t k = 0; k < n && k < h.level_count; ++k) level_tris[k] = li[k].triangle_count;
  }
  auto median_of = [](std::vector<double> x) {
    std::sort(x.begin(), x.end());
    return x.empty() ? 0.0 : x[x.size() / 2];
  };
  const double exp_med = median_of(export_ms), step_max = median_of(longest_step);
  const double b_total = median_of(budget_total), b_max = median_of(budget_longest);
  if (a.json) {
    std::printf("{\n  \"file\": \"%s\",\n  \"triangles\": %u,\n  \"levels\": %u,\n  \"repeats\": %d,\n"
                "  \"decode_ms\": %.4f,\n  \"mtris_per_s\": %.3f,\n  \"workspace_bytes\": %zu,\n"
                "  \"export_ms\": %.4f,\n  \"step_max_call_ms\": %.4f,\n",
                a.pos[0].c_str(), h.triangle_count, h.level_count, reps, med, mtris, wsz, exp_med, step_max);
    if (a.budget)
      std::printf("  \"budget\": %u,\n  \"budget_calls\": %llu,\n  \"budget_max_call_ms\": %.4f,\n  \"budget_decode_ms\": %.4f,\n",
                  a.budget, (unsigned long long)budget_calls, b_max, b_total);
#ifdef STRATA_COUNT_DECISIONS
    std::printf("  \"adaptive_decisions\": %llu,\n  \"equiprobable_bits\": %llu,\n  \"uint_values\": %llu,\n"
                "  \"prefix_decisions\": %llu,\n  \"mantissa_decisions\": %llu,\n  \"sign_decisions\": %llu,\n",
                n_decisions, n_direct, n_uints, n_prefix, n_hi, n_sign);
#endif
    std::printf("  \"per_level\": [\n");
    for (uint32_t k = 0; k < h.level_count; ++k) {
      const uint32_t dt = level_tris[k] - (k ? level_tris[k - 1] : 0);
      const double lm = median_of(level_ms[k]);
      std::printf("    {\"level\": %u, \"triangles\": %u, \"ms\": %.4f, \"added_mtris_per_s\": %.3f}%s\n", k,
                  level_tris[k], lm, lm > 0 ? dt / (lm * 1000.0) : 0.0, k + 1 < h.level_count ? "," : "");
    }
    std::printf("  ]\n}\n");
  } else {
    std::printf("%s: %u triangles, %u levels: decode %.3f ms (median of %d), %.2f Mtriangles/s, workspace %zu bytes\n",
                a.pos[0].c_str(), h.triangle_count, h.level_count, med, reps, mtris, wsz);
    std::printf("  streaming decoder: longest strata_decoder_step call %.3f ms of thread CPU time (one packet)\n", step_max);
#ifdef STRATA_COUNT_DECISIONS
    std::printf("  range decoder (a STRATA_COUNT_DECISIONS build): %llu adaptive decisions, %llu equiprobable bits in one decode (%.1f and %.1f per triangle)\n",
                n_decisions, n_direct, (double)n_decisions / h.triangle_count, (double)n_direct / h.triangle_count);
    std::printf("    of the decisions: %llu in the length prefixes and %llu in the adaptive mantissa bits of %llu unsigned values, %llu signs, %llu other\n",
                n_prefix, n_hi, n_uints, n_sign, n_decisions - n_prefix - n_hi - n_sign);
#endif
    if (a.budget)
      std::printf("  with strata_decoder_step_budget(%u): %llu calls, the longest %.3f ms of thread CPU time, all of them %.3f ms\n",
                  a.budget, (unsigned long long)budget_calls, b_max, b_total);
    std::printf("  per level (streaming decoder, median ms; export of the finest level %.3f ms):\n", exp_med);
    std::printf("    %5s %10s %10s %16s\n", "level", "triangles", "ms", "added Mtris/s");
    for (uint32_t k = 0; k < h.level_count; ++k) {
      const uint32_t dt = level_tris[k] - (k ? level_tris[k - 1] : 0);
      const double lm = median_of(level_ms[k]);
      std::printf("    %5u %10u %10.3f %16.2f\n", k, level_tris[k], lm, lm > 0 ? dt / (lm * 1000.0) : 0.0);
    }
  }
  return 0;
}

// Draws the chosen levels side by side into one PNG.
int cmd_render(const Args& a) {
  if (a.pos.size() != 1 || a.out.empty()) return usage(stderr);
  std::vector<uint8_t> d = read_file(a.pos[0]);
  std::vector<strata::render::LevelMesh> lv;
  strata::render::Image img;
  try {
    img = strata::render::render_stream(d.data(), d.size(), a.render, &lv);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(a.pos[0] + ": " + e.what());
  }
  strata::render::write_png(a.out, img);
  std::printf("%s: %zu level(s) (", a.pos[0].c_str(), lv.size());
  for (size_t i = 0; i < lv.size(); ++i)
    std::printf("%s%u: %u triangles, %llu bytes", i ? "; " : "", lv[i].level, lv[i].triangles,
                (unsigned long long)lv[i].bytes);
  std::printf(") -> %s (%dx%d)\n", a.out.c_str(), img.width, img.height);
  return 0;
}

// The framing bytes of a valid stream: its header, the packet headers and the level counts.
size_t stream_framing(const std::string& path, const std::vector<uint8_t>& d) {
  strata::Header h;
  if (strata::header_read(d.data(), d.size(), &h) != STRATA_OK) throw std::runtime_error(path + ": bad header");
  size_t pos = h.header_bytes, framing = h.header_bytes;
  uint32_t v = h.base_vertex_count, t = h.base_triangle_count;
  while (pos < d.size()) {
    strata::PacketView pk;
    size_t used = 0;
    if (strata::packet_read(d.data() + pos, d.size() - pos, h.max_packet_bytes, &pk, &used) != STRATA_OK)
      throw std::runtime_error(path + ": bad packet");
    framing += used - pk.payload_bytes;
    const bool attrs = (h.flags & strata::kFlagAttributes) != 0;
    if (pk.type == strata::kPacketBaseGeometry && attrs) {  // the geometry section's size
      uint64_t g = 0;
      size_t n = 0;
      if (strata::leb_get(pk.payload, pk.payload_bytes, 32, &g, &n) != STRATA_OK)
        throw std::runtime_error(path + ": bad base geometry packet");
      framing += n;
    }
    if (pk.type == strata::kPacketLevel || pk.type == strata::kPacketContraction) {
      strata::LevelPrefix lp;
      if (strata::level_prefix_read(pk.payload, pk.payload_bytes, v, t, h.vertex_count, h.triangle_count, attrs, &lp) !=
          STRATA_OK)
        throw std::runtime_error(path + ": bad level counts");
      framing += lp.bytes;
      v = lp.vertex_count;
      t = lp.triangle_count;
    }
    pos += used;
  }
  return framing;
}

const char* kind_name(uint32_t k) {
  return k == STRATA_LEVEL_BASE ? "base" : k == STRATA_LEVEL_CONTRACTION ? "expand" : "refine";
}

int cmd_info(const Args& a) {
  if (a.pos.size() != 1) return usage(stderr);
  std::vector<uint8_t> d = read_file(a.pos[0]);
  Decoded r = decode_stream(a.pos[0], d);  // a full decode: info only reports valid streams
  std::vector<strata_level_info> lv(r.h.level_count);
  uint32_t nlev = 0;
  strata_status s = strata_stream_levels(d.data(), d.size(), lv.data(), (uint32_t)lv.size(), &nlev);
  if (s != STRATA_OK) throw std::runtime_error(a.pos[0] + ": " + strata_status_name(s));
  lv.resize(nlev);
  size_t stream_ws = 0;  // the streaming decoder's: the one-shot workspace and a packet's staging
  s = strata_decoder_workspace_size(&r.h, &stream_ws);
  if (s != STRATA_OK) throw std::runtime_error(a.pos[0] + ": " + strata_status_name(s));
  size_t csum = 0, gsum = 0, asum = 0;
  for (auto& l : lv) { csum += l.connectivity_bytes; gsum += l.geometry_bytes; asum += l.attribute_bytes; }
  const double T = r.h.triangle_count;
  // Framing: the header, every packet's header, the counts at the head of each level packet;
  // the rest is the sections, and a contracted stream's layering packet.
  const size_t header = stream_framing(a.pos[0], d);
  const size_t layering = d.size() - csum - gsum - asum - header;
  csum += layering;
  // Table 1 of the paper: C/T and (G+C)/T cumulative, and the same per added triangle.
  struct Row { double ct, gct, dct, dgct; };
  std::vector<Row> rows;
  size_t cc = 0, gg = 0, prev_t = 0, prev_c = 0, prev_g = 0;
  for (auto& l : lv) {
    cc += l.connectivity_bytes;
    gg += l.geometry_bytes;
    double dt = (double)l.triangle_count - prev_t;
    rows.push_back({8.0 * cc / l.triangle_count, 8.0 * (cc + gg) / l.triangle_count,
                    dt > 0 ? 8.0 * (cc - prev_c) / dt : 0, dt > 0 ? 8.0 * (cc + gg - prev_c - prev_g) / dt : 0});
    prev_t = l.triangle_count;
    prev_c = cc;
    prev_g = gg;
  }
  if (a.json) {
    std::printf("{\n  \"file\": \"%s\",\n  \"version\": \"%u.%u\",\n  \"profile\": \"%s\",\n  \"flags\": %u,\n  \"vertices\": %u,\n  \"triangles\": %u,\n"
                "  \"output_vertices\": %u,\n  \"bytes\": %zu,\n  \"header_bytes\": %zu,\n  \"connectivity_bytes\": %zu,\n  \"geometry_bytes\": %zu,\n"
                "  \"attribute_bytes\": %zu,\n"
                "  \"bits_per_triangle\": %.4f,\n  \"connectivity_bits\": %.4f,\n  \"geometry_bits\": %.4f,\n"
                "  \"position_bits\": %u,\n  \"refine_bits\": %u,\n  \"packets\": %u,\n  \"normal_packets\": %u,\n  \"max_packet_bytes\": %u,\n"
                "  \"workspace_bytes\": %zu,\n  \"workspace_bytes_per_triangle\": %.2f,\n"
                "  \"streaming_workspace_bytes\": %zu,\n  \"levels\": [\n",
                a.pos[0].c_str(), r.h.version_major, r.h.version_minor, (r.h.flags & STRATA_FLAG_ZSTD) ? "zstd" : "range", r.h.flags,
                r.h.vertex_count, r.h.triangle_count,
                r.h.output_vertex_count, d.size(),
                header, csum, gsum, asum, 8.0 * d.size() / T, 8.0 * csum / T, 8.0 * gsum / T, r.h.position_bits,
                r.h.refine_bits, r.h.packet_count, r.h.normal_packets, r.h.max_packet_bytes, r.workspace, r.workspace / T, stream_ws);
    for (size_t i = 0; i < lv.size(); ++i)
      std::printf("    {\"level\": %zu, \"vertices\": %u, \"triangles\": %u, \"bytes\": %llu, "
                  "\"connectivity_bytes\": %u, \"geometry_bytes\": %u, \"attribute_bytes\": %u, \"c_per_t\": %.3f, \"gc_per_t\": %.3f, "
                  "\"dc_per_dt\": %.3f, \"dgc_per_dt\": %.3f, \"kind\": \"%s\", \"changes_topology\": %s}%s\n",
                  i, lv[i].vertex_count, lv[i].triangle_count, (unsigned long long)lv[i].end_offset,
                  lv[i].connectivity_bytes, lv[i].geometry_bytes, lv[i].attribute_bytes, rows[i].ct, rows[i].gct, rows[i].dct, rows[i].dgct,
                  kind_name(lv[i].kind), lv[i].changes_topology ? "true" : "false",
                  i + 1 < lv.size() ? "," : "");
    std::printf("  ]\n}\n");
  } else {
    std::printf("%s: Strata stream version %u.%u, %s entropy profile%s%s%s%s\n", a.pos[0].c_str(), r.h.version_major,
                r.h.version_minor, (r.h.flags & STRATA_FLAG_ZSTD) ? "zstd" : "range coder",
                (r.h.flags & (STRATA_FLAG_COLORS | STRATA_FLAG_NORMALS | STRATA_FLAG_UVS)) ? ", attributes:" : "",
                (r.h.flags & STRATA_FLAG_COLORS) ? ((r.h.flags & STRATA_FLAG_COLOR_ALPHA) ? " RGBA colors" : " RGB colors") : "",
                (r.h.flags & STRATA_FLAG_NORMALS) ? " normals" : "", (r.h.flags & STRATA_FLAG_UVS) ? " uvs" : "");
    std::printf("  vertices       %u\n", r.h.vertex_count);
    if (r.h.flags & STRATA_FLAG_NORMALS_LAST)
      std::printf("  normals        coded in the last level, for every vertex; the levels before show the normals of\n"
                  "                 their own surface, computed by the decoder\n");
    if (r.h.flags & STRATA_FLAG_NORMAL_PARTS)
      std::printf("                 in %u normals packets after the last level's (which shows its computed ones)\n",
                  r.h.normal_packets);
    if (r.h.flags & STRATA_FLAG_WEDGES)
      std::printf("  seams          %u output vertices: %u wedges more than one per vertex (attribute seams)\n",
                  r.h.output_vertex_count, r.h.output_vertex_count - r.h.vertex_count);
    if (r.h.flags & STRATA_FLAG_WEDGE_HISTORY)
      std::printf("                 each level's corners with the wedge history (a corner the level left alone\n"
                  "                 costs a fraction of a bit)\n");
    std::printf("  triangles      %u\n  position bits  %u (step %g)\n", r.h.triangle_count, r.h.position_bits,
                (double)r.h.position_step);
    if (r.h.flags & STRATA_FLAG_REFINE_BITS)
      std::printf("                 %u for the vertices of the layering levels (step %g; --bits-coarse)\n", r.h.refine_bits,
                  (double)r.h.position_step * (double)(1u << (r.h.position_bits - r.h.refine_bits)));
    std::printf("  bytes          %zu (%.2f bits/triangle)\n", d.size(), 8.0 * d.size() / T);
    std::printf("    header+framing %6zu\n    connectivity   %6zu (%.2f bits/triangle)\n    geometry       %6zu (%.2f bits/triangle)\n",
                header, csum, 8.0 * csum / T, gsum, 8.0 * gsum / T);
    if (asum)
      std::printf("    attributes     %6zu (%.2f bits/vertex)\n", asum, 8.0 * asum / r.h.vertex_count);
    if (layering) {
      // Header bit 19 (2.11): the layering packet in parts, which packet_count counts.
      const uint32_t parts =
          (r.h.flags & STRATA_FLAG_LAYERING_PARTS) ? r.h.packet_count - 1 - r.h.level_count - r.h.normal_packets : 1;
      std::printf("    (connectivity includes the layering packet, %zu bytes%s: the contours of the topology-preserving base)\n",
                  layering, parts > 1 ? (" in " + std::to_string(parts) + " parts").c_str() : "");
    }
    std::printf("  packets        %u (largest payload %u bytes)\n", r.h.packet_count, r.h.max_packet_bytes);
    std::printf("  workspace      %zu bytes (%.1f bytes/triangle); the streaming decoder's %zu bytes\n", r.workspace,
                r.workspace / T, stream_ws);
    std::printf("  levels         %zu (level 0 = base mesh; bits per triangle as in the paper's Table 1)\n", lv.size());
    if (r.h.flags & STRATA_FLAG_CONTRACTION)
      std::printf("                 levels 1-%u expand contracted triangles; those marked * change the topology\n",
                  r.h.contraction_levels);
    std::printf("    %5s %6s %9s %9s %10s %7s %8s %7s %9s\n", "level", "kind", "vertices", "triangles", "bytes", "C/T",
                "(G+C)/T", "dC/dT", "d(G+C)/dT");
    for (size_t i = 0; i < lv.size(); ++i)
      std::printf("    %5zu %6s %9u %9u %10llu %7.2f %8.2f %7.2f %9.2f%s\n", i, kind_name(lv[i].kind),
                  lv[i].vertex_count, lv[i].triangle_count, (unsigned long long)lv[i].end_offset, rows[i].ct,
                  rows[i].gct, rows[i].dct, rows[i].dgct, lv[i].changes_topology ? " *" : "");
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
    if (cmd == "bench") return cmd_bench(a);
    if (cmd == "render") return cmd_render(a);
    std::fprintf(stderr, "strata: unknown command '%s'\n", cmd.c_str());
    return usage(stderr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "strata: error: %s\n", e.what());
    return 1;
  }
}
