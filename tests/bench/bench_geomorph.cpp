// strata_bench_geomorph: how far a geomorph's start is from the level before, in pictures.
//
//   strata_bench_geomorph DIR [--size WxH] [--md FILE] [--csv FILE]
//
// For every .off mesh of DIR, two streams (the default options, and --preserve-topology: the
// layering levels alone), and every level K >= 1 of each: the level before, level K with every
// vertex at its geomorph start (t = 0: the export's parent positions) and level K itself (t = 1)
// are drawn by the render tool with one camera (flat shading, no edges), and the bench counts
// the mesh pixels of the level before where the t = 0 picture differs (a channel by more than
// 3 of 255), and where level K itself does. The first is the pop a geomorph leaves when a level
// arrives; the second the pop without a geomorph. A contraction level's start is the level
// before exactly; a layering level's is close to it.
// Writes a Markdown report to stdout (and --md FILE) and one row per level to --csv FILE. Not
// used by the tests; the corpus is only read from DIR.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "render.hpp"
#include "strata/decoder.h"
#include "strata/encoder.hpp"
#include "strata/mesh.hpp"

namespace {

using strata::render::LevelMesh;

struct LevelRow {
  std::string mesh, stream;
  uint32_t level = 0, kind = 0, triangles = 0;
  double start_pct = 0, level_pct = 0;  // of the level before's mesh pixels
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<LevelRow> measure(const std::string& name, const std::string& stream_name, const std::vector<uint8_t>& s,
                              int width, int height) {
  strata_header h;
  size_t need = 0;
  if (strata_peek_header(s.data(), s.size(), &h, &need) != STRATA_OK) throw std::runtime_error("bad stream");
  std::vector<strata_level_info> info(h.level_count);
  uint32_t got = 0;
  if (strata_stream_levels(s.data(), s.size(), info.data(), h.level_count, &got) != STRATA_OK || got != h.level_count)
    throw std::runtime_error("strata_stream_levels");
  std::vector<uint32_t> all;
  for (uint32_t k = 0; k < h.level_count; ++k) all.push_back(k);
  const std::vector<LevelMesh> lv = strata::render::decode_levels(s.data(), s.size(), all);
  std::vector<LevelRow> rows;
  for (uint32_t k = 1; k < h.level_count; ++k) {
    const strata::render::GeomorphPop p = strata::render::geomorph_pop(lv, k, width, height);
    LevelRow r;
    r.mesh = name;
    r.stream = stream_name;
    r.level = k;
    r.kind = info[k].kind;
    r.triangles = info[k].triangle_count;
    r.start_pct = p.mesh ? 100.0 * (double)p.at_start / (double)p.mesh : 0;
    r.level_pct = p.mesh ? 100.0 * (double)p.at_level / (double)p.mesh : 0;
    rows.push_back(r);
  }
  return rows;
}

const char* kind_name(uint32_t k) { return k == STRATA_LEVEL_CONTRACTION ? "contraction" : "layering"; }

}  // namespace

int main(int argc, char** argv) {
  std::string dir, md_path, csv_path;
  int width = 300, height = 340;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--md" && (v = value())) md_path = v;
    else if (a == "--csv" && (v = value())) csv_path = v;
    else if (a == "--size" && (v = value())) {
      if (std::sscanf(v, "%dx%d", &width, &height) != 2 || width < 64 || height < 96) {
        std::fprintf(stderr, "--size takes WxH (a panel: at least 64x96), got '%s'\n", v);
        return 2;
      }
    } else if (!a.empty() && a[0] != '-' && dir.empty()) dir = a;
    else {
      std::fprintf(stderr, "usage: strata_bench_geomorph DIR [--size WxH] [--md FILE] [--csv FILE]\n");
      return 2;
    }
  }
  if (dir.empty()) {
    std::fprintf(stderr, "usage: strata_bench_geomorph DIR [--size WxH] [--md FILE] [--csv FILE]\n");
    return 2;
  }
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".off") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  std::vector<LevelRow> rows;
  int status = 0;
  for (const std::string& f : files) {
    const std::string name = std::filesystem::path(f).stem().string();
    std::fprintf(stderr, "  %s ...", name.c_str());
    try {
      const strata::Mesh mesh = strata::load_mesh(f);
      for (int tp = 0; tp < 2; ++tp) {
        strata::EncodeOptions eo;
        eo.preserve_topology = tp != 0;
        const std::vector<uint8_t> s = strata::encode(mesh, eo);
        const std::vector<LevelRow> r = measure(name, tp ? "preserve-topology" : "default", s, width, height);
        rows.insert(rows.end(), r.begin(), r.end());
      }
      std::fprintf(stderr, " done\n");
    } catch (const std::exception& e) {
      std::fprintf(stderr, " %s\n", e.what());
      status = 3;
    }
  }

  std::ostringstream o;
  o << "# Geomorph starts against the level before\n\n"
    << "Corpus `" << dir << "`, " << files.size() << " meshes, two streams each (default options; "
    << "`--preserve-topology`, the layering levels alone). For every level K >= 1: the share of the level before's "
    << "mesh pixels (" << width << "x" << height << " panels, flat shading, one camera) where level K drawn at its "
    << "geomorph start (t = 0, the export's `parent_positions`) differs from the level before (a channel by more than "
    << "3), and where level K itself (t = 1) does: the pop a geomorph leaves when a level arrives, and the pop "
    << "without one. `strata_bench_geomorph` (tests/bench/bench_geomorph.cpp).\n\n";
  o << "## Medians over the levels\n\n| stream | levels | kind | of them | t = 0 differs (% of pixels) | t = 1 differs |\n"
    << "|---|--:|---|--:|--:|--:|\n";
  for (const char* stream : {"default", "preserve-topology"})
    for (uint32_t kind : {(uint32_t)STRATA_LEVEL_CONTRACTION, (uint32_t)STRATA_LEVEL_REFINE}) {
      std::vector<double> a, b;
      size_t all = 0;
      for (const LevelRow& r : rows) {
        if (r.stream != stream) continue;
        ++all;
        if (r.kind != kind) continue;
        a.push_back(r.start_pct);
        b.push_back(r.level_pct);
      }
      if (a.empty()) continue;
      char line[256];
      std::snprintf(line, sizeof line, "| %s | %zu | %s | %zu | %.2f | %.2f |\n", stream, all, kind_name(kind), a.size(),
                    median(a), median(b));
      o << line;
    }
  o << "\n## Every level\n\n| mesh | stream | level | kind | triangles | t = 0 differs (%) | t = 1 differs (%) |\n"
    << "|---|---|--:|---|--:|--:|--:|\n";
  for (const LevelRow& r : rows) {
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %s | %u | %s | %u | %.2f | %.2f |\n", r.mesh.c_str(), r.stream.c_str(),
                  r.level, kind_name(r.kind), r.triangles, r.start_pct, r.level_pct);
    o << line;
  }
  std::fputs(o.str().c_str(), stdout);
  if (!md_path.empty()) std::ofstream(md_path) << o.str();
  if (!csv_path.empty()) {
    std::ofstream c(csv_path);
    c << "mesh,stream,level,kind,triangles,start_pct,level_pct\n";
    for (const LevelRow& r : rows)
      c << r.mesh << "," << r.stream << "," << r.level << "," << kind_name(r.kind) << "," << r.triangles << ","
        << r.start_pct << "," << r.level_pct << "\n";
  }
  return status;
}
