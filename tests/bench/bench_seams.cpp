// Attribute seams against Draco: the same OBJ files, with per-corner normals and texture
// coordinates (vt/vn indices that differ at shared positions), read by both codecs.
//
//   strata_bench_seams CORPUS_DIR [--md OUT.md] [--csv OUT.csv] [--obj EXTRA.obj ...] [--obj-dir DIR]
//
// The corpus has no per-corner attributes, so each OFF mesh gets them as a modelling tool
// exports them, and the bench writes it as an OBJ (strata::save_mesh, per-corner vt/vn):
//   - normals with "auto smooth" at 45 degrees: a corner's normal is the area-weighted mean of
//     the face normals around its vertex that are reachable from its face without crossing an
//     edge whose dihedral angle exceeds 45 degrees (hard edges split the normals);
//   - box-mapped texture coordinates: each face belongs to the chart of its normal's dominant
//     axis (six charts), its corners take the position projected on the other two axes, and
//     the charts sit side by side in a 3 x 2 atlas (UV seams where the chart changes).
// Extra OBJ files (--obj, e.g. tests/data/example/uv_sphere.obj) are read as they are.
// --obj-dir keeps the OBJ files the bench writes (MESH.obj, MESH_positions.obj) in DIR.
//
// Strata: strata::load_mesh and strata::encode with default options (12-bit positions,
// 10-bit normals, 12-bit uvs; the encoder verifies the stream, corner wedges included).
// Draco: draco::ObjDecoder on the same OBJ, quantization 12 / 10 / 12, speeds 0, 7, 10,
// decoded back (its point count is reported). Attribute cost = bytes with the attributes minus
// bytes of the same file without them, for each codec.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <numeric>
#include <unistd.h>
#include <string>
#include <vector>

#include "draco/compression/decode.h"
#include "draco/compression/encode.h"
#include "draco/core/decoder_buffer.h"
#include "draco/core/encoder_buffer.h"
#include "draco/io/obj_decoder.h"
#include "draco/mesh/mesh.h"
#include "strata/encoder.hpp"
#include "strata/mesh.hpp"

namespace {

namespace fs = std::filesystem;
using V3 = std::array<double, 3>;

V3 sub(const float* a, const float* b) { return {(double)a[0] - b[0], (double)a[1] - b[1], (double)a[2] - b[2]}; }
V3 cross(const V3& a, const V3& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Per-corner auto-smooth normals and box-mapped uvs (see the top of the file).
strata::Mesh with_modelling_seams(const strata::Mesh& in) {
  strata::Mesh m;
  m.positions = in.positions;
  m.triangles = in.triangles;
  const size_t T = m.triangle_count(), V = m.vertex_count();
  std::vector<V3> fn(T);  // area-weighted face normals
  for (size_t t = 0; t < T; ++t) {
    const uint32_t* p = &m.triangles[3 * t];
    fn[t] = cross(sub(&m.positions[3 * (size_t)p[1]], &m.positions[3 * (size_t)p[0]]),
                  sub(&m.positions[3 * (size_t)p[2]], &m.positions[3 * (size_t)p[0]]));
  }
  std::vector<std::vector<uint32_t>> faces_of(V);
  for (size_t t = 0; t < T; ++t)
    for (int j = 0; j < 3; ++j) faces_of[m.triangles[3 * t + j]].push_back((uint32_t)t);
  const double cos_sharp = std::cos(45.0 * 3.14159265358979323846 / 180.0);
  m.normals.components = 3;
  m.normals.corners.resize(3 * T);
  // Per vertex: union the faces around it that share an edge (v, x) with a dihedral angle
  // below 45 degrees; each group's normal is the normalized sum of its face normals.
  for (size_t v = 0; v < V; ++v) {
    const std::vector<uint32_t>& f = faces_of[v];
    std::vector<uint32_t> parent(f.size());
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](uint32_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (size_t i = 0; i < f.size(); ++i)
      for (size_t k = i + 1; k < f.size(); ++k) {
        int shared = 0;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) shared += m.triangles[3 * (size_t)f[i] + a] == m.triangles[3 * (size_t)f[k] + b];
        if (shared < 2) continue;  // no common edge (v and another vertex)
        const double l = std::sqrt(dot(fn[f[i]], fn[f[i]]) * dot(fn[f[k]], fn[f[k]]));
        if (l > 0 && dot(fn[f[i]], fn[f[k]]) / l >= cos_sharp) parent[find((uint32_t)i)] = find((uint32_t)k);
      }
    std::vector<V3> sum(f.size(), V3{0, 0, 0});
    for (size_t i = 0; i < f.size(); ++i)
      for (int a = 0; a < 3; ++a) sum[find((uint32_t)i)][a] += fn[f[i]][a];
    std::vector<int64_t> value(f.size(), -1);
    for (size_t i = 0; i < f.size(); ++i) {
      const uint32_t g = find((uint32_t)i);
      if (value[g] < 0) {
        V3 n = sum[g];
        const double l = std::sqrt(dot(n, n));
        if (l > 0) n = {n[0] / l, n[1] / l, n[2] / l};
        else n = {0, 0, 1};
        value[g] = (int64_t)(m.normals.values.size() / 3);
        for (int a = 0; a < 3; ++a) m.normals.values.push_back((float)n[a]);
      }
      for (int j = 0; j < 3; ++j)
        if (m.triangles[3 * (size_t)f[i] + j] == v) m.normals.corners[3 * (size_t)f[i] + j] = (uint32_t)value[g];
    }
  }
  // Box mapping.
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], m.positions[3 * v + k]);
      hi[k] = std::max(hi[k], m.positions[3 * v + k]);
    }
  const double ext = std::max({(double)hi[0] - lo[0], (double)hi[1] - lo[1], (double)hi[2] - lo[2], 1e-30});
  m.uvs.components = 2;
  m.uvs.corners.resize(3 * T);
  for (size_t t = 0; t < T; ++t) {
    const V3& n = fn[t];
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::fabs(n[k]) > std::fabs(n[axis])) axis = k;
    const int chart = 2 * axis + (n[axis] < 0 ? 1 : 0);
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const float* p = &m.positions[3 * (size_t)m.triangles[3 * t + j]];
      m.uvs.corners[3 * t + j] = (uint32_t)(m.uvs.values.size() / 2);
      m.uvs.values.push_back((float)((chart % 3) + (p[a] - lo[a]) / ext));
      m.uvs.values.push_back((float)((chart / 3) + (p[b] - lo[b]) / ext));
    }
  }
  return m;
}

struct DracoRun {
  size_t bytes = 0;
  size_t points = 0;  // decoded
  bool ok = false;
};

DracoRun draco_encode(const std::string& obj, int speed) {
  DracoRun r;
  // Draco's own OBJ reader, on the file's bytes (its file-reader registry is not linked in
  // with the static library).
  std::ifstream f(obj, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  draco::DecoderBuffer src;
  src.Init(bytes.data(), bytes.size());
  auto dm = std::make_unique<draco::Mesh>();
  draco::ObjDecoder obj_dec;
  const draco::Status rs = obj_dec.DecodeFromBuffer(&src, dm.get());
  if (!rs.ok()) {
    std::fprintf(stderr, "%s: draco: %s\n", obj.c_str(), rs.error_msg());
    return r;
  }
  draco::Encoder enc;
  enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 12);
  enc.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, 10);
  enc.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, 12);
  enc.SetSpeedOptions(speed, speed);
  draco::EncoderBuffer buf;
  const draco::Status es = enc.EncodeMeshToBuffer(*dm, &buf);
  if (!es.ok()) {
    std::fprintf(stderr, "%s: draco encode: %s\n", obj.c_str(), es.error_msg());
    return r;
  }
  r.bytes = buf.size();
  draco::DecoderBuffer in;
  in.Init(buf.data(), buf.size());
  draco::Decoder dec;
  auto out = dec.DecodeMeshFromBuffer(&in);
  if (!out.ok()) return r;
  r.points = out.value()->num_points();
  r.ok = out.value()->num_faces() == dm->num_faces();
  return r;
}

struct Row {
  std::string name;
  size_t triangles = 0, vertices = 0, wedges = 0;
  size_t strata = 0, strata_pos = 0;
  size_t strata_no_history = 0;  // --wedge-history off (format 2.12's corner wedges)
  DracoRun draco[3], draco_pos[3];
};

const int kSpeeds[3] = {0, 7, 10};

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir, md_path, csv_path, obj_dir;
  std::vector<std::string> extra;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--md" && i + 1 < argc) md_path = argv[++i];
    else if (a == "--csv" && i + 1 < argc) csv_path = argv[++i];
    else if (a == "--obj" && i + 1 < argc) extra.push_back(argv[++i]);
    else if (a == "--obj-dir" && i + 1 < argc) obj_dir = argv[++i];
    else if (!a.empty() && a[0] != '-' && dir.empty()) dir = a;
    else {
      std::fprintf(stderr, "usage: strata_bench_seams CORPUS_DIR [--md OUT.md] [--csv OUT.csv] [--obj EXTRA.obj ...] [--obj-dir DIR]\n");
      return 2;
    }
  }
  if (dir.empty()) {
    std::fprintf(stderr, "usage: strata_bench_seams CORPUS_DIR [--md OUT.md] [--csv OUT.csv] [--obj EXTRA.obj ...] [--obj-dir DIR]\n");
    return 2;
  }
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".off") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  const fs::path tmp = !obj_dir.empty() ? fs::path(obj_dir)
                                        : fs::temp_directory_path() / ("strata_bench_seams_" + std::to_string((long)getpid()));
  fs::create_directories(tmp);
  std::vector<Row> rows;
  int status = 0;
  auto run = [&](const std::string& name, const strata::Mesh& with, const std::string& obj) {
    Row r;
    r.name = name;
    strata::Mesh plain;
    plain.positions = with.positions;
    plain.triangles = with.triangles;
    const std::string pos_obj = (tmp / (name + "_positions.obj")).string();
    strata::save_mesh(pos_obj, plain);
    try {
      const strata::Mesh back = strata::load_mesh(obj);  // what a user's file gives Strata
      strata::EncodeStats st;
      r.strata = strata::encode(back, strata::EncodeOptions{}, &st).size();
      strata::EncodeOptions off;
      off.wedge_history = false;
      r.strata_no_history = strata::encode(back, off).size();
      r.triangles = st.triangles;
      r.vertices = st.vertices;
      strata::EncodeOptions none;
      none.attributes = false;
      r.strata_pos = strata::encode(strata::load_mesh(pos_obj), none).size();
      r.wedges = st.vertices;
      for (const std::string& n : st.notes) {
        const size_t at = n.find("vertices carry ");
        if (at != std::string::npos) r.wedges += std::strtoull(n.c_str() + at + 15, nullptr, 10);
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: strata: %s\n", name.c_str(), e.what());
      status = 3;
      return;
    }
    for (int s = 0; s < 3; ++s) {
      r.draco[s] = draco_encode(obj, kSpeeds[s]);
      r.draco_pos[s] = draco_encode(pos_obj, kSpeeds[s]);
      if (!r.draco[s].ok || !r.draco_pos[s].ok) {
        std::fprintf(stderr, "%s: draco speed %d failed\n", name.c_str(), kSpeeds[s]);
        status = 3;
      }
    }
    std::fprintf(stderr, "%s: %zu triangles, Strata %zu B (%zu wedges), Draco s0 %zu B (%zu points)\n", name.c_str(),
                 r.triangles, r.strata, r.wedges, r.draco[0].bytes, r.draco[0].points);
    rows.push_back(r);
  };
  for (const std::string& f : files) {
    const std::string name = fs::path(f).stem().string();
    const strata::Mesh m = with_modelling_seams(strata::load_mesh(f));
    const std::string obj = (tmp / (name + ".obj")).string();
    strata::save_mesh(obj, m);
    run(name, m, obj);
  }
  for (const std::string& f : extra) run(fs::path(f).stem().string() + " (file)", strata::load_mesh(f), f);
  if (obj_dir.empty()) fs::remove_all(tmp);

  std::string md;
  char line[1024];
  md += "# Attribute seams: Strata vs Draco\n\n";
  md += "The same OBJ files for both codecs, with per-corner normals and texture coordinates. Corpus meshes: "
        "auto-smooth normals at 45 degrees (hard edges split them) and box-mapped uvs (six charts in a 3 x 2 atlas); "
        "files given with `--obj` as they are. Strata: default options (12-bit positions, 10-bit normals, 12-bit "
        "uvs; the encoder verifies every corner's wedge). Draco 1.5: its `ObjDecoder`, quantization 12 / 10 / 12, "
        "speeds 0, 7, 10. **attr** = bytes with the attributes − bytes of the same file without them. wedges: "
        "Strata's output vertices (one per distinct corner value of a vertex); points: Draco's decoded points. "
        "The last two columns: Strata with `--wedge-history off` (format 2.12's corner wedges, and the rounds "
        "not split), and the default stream over it.\n\n";
  md += "| mesh | triangles | vertices | wedges | Draco points | Strata B | Strata attr B | Draco s0 B | s0 attr B | "
        "Draco s7 B | s7 attr B | Draco s10 B | s10 attr B | total / s0 | total / s7 | total / s10 | attr / s0 | "
        "attr / s7 | attr / s10 | history off B | default / off |\n";
  md += "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  std::vector<double> rt[3], ra[3], rh;
  std::string csv = "mesh,triangles,vertices,wedges,draco_points,strata_bytes,strata_attr_bytes";
  for (int s : kSpeeds) csv += ",draco_s" + std::to_string(s) + "_bytes,draco_s" + std::to_string(s) + "_attr_bytes";
  csv += ",strata_no_history_bytes\n";
  for (const Row& r : rows) {
    const double sa = (double)r.strata - (double)r.strata_pos;
    double da[3], tot[3], att[3];
    for (int s = 0; s < 3; ++s) {
      da[s] = (double)r.draco[s].bytes - (double)r.draco_pos[s].bytes;
      tot[s] = (double)r.strata / (double)r.draco[s].bytes;
      att[s] = sa / da[s];
      if (r.name.find("(file)") == std::string::npos) {
        rt[s].push_back(tot[s]);
        ra[s].push_back(att[s]);
      }
    }
    const double hist = (double)r.strata / (double)r.strata_no_history;
    if (r.name.find("(file)") == std::string::npos) rh.push_back(hist);
    std::snprintf(line, sizeof line,
                  "| %s | %zu | %zu | %zu | %zu | %zu | %.0f | %zu | %.0f | %zu | %.0f | %zu | %.0f | %.3f | %.3f | %.3f | "
                  "%.3f | %.3f | %.3f | %zu | %.4f |\n",
                  r.name.c_str(), r.triangles, r.vertices, r.wedges, r.draco[0].points, r.strata, sa, r.draco[0].bytes,
                  da[0], r.draco[1].bytes, da[1], r.draco[2].bytes, da[2], tot[0], tot[1], tot[2], att[0], att[1], att[2],
                  r.strata_no_history, hist);
    md += line;
    std::snprintf(line, sizeof line, "%s,%zu,%zu,%zu,%zu,%zu,%.0f,%zu,%.0f,%zu,%.0f,%zu,%.0f,%zu\n", r.name.c_str(), r.triangles,
                  r.vertices, r.wedges, r.draco[0].points, r.strata, sa, r.draco[0].bytes, da[0], r.draco[1].bytes, da[1],
                  r.draco[2].bytes, da[2], r.strata_no_history);
    csv += line;
  }
  std::snprintf(line, sizeof line,
                "| median (corpus) | | | | | | | | | | | | | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | | %.4f |\n",
                median(rt[0]), median(rt[1]), median(rt[2]), median(ra[0]), median(ra[1]), median(ra[2]), median(rh));
  md += line;
  std::fputs(md.c_str(), stdout);
  if (!md_path.empty()) std::ofstream(md_path) << md;
  if (!csv_path.empty()) std::ofstream(csv_path) << csv;
  return status;
}
