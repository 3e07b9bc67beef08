// strata_bench_rd: rate-distortion of Strata's levels against meshoptimizer, on a folder of
// .off meshes.
//
//   strata_bench_rd DIR [--bits N] [--samples N] [--threads N] [--md FILE] [--rd-csv FILE]
//                       [--plot FILE] [--plot-meshes a,b,...]
//
// For every mesh:
//   * Strata: the progressive stream (default options), every level K decoded through the
//     public decoder API (strata_decode_ex, max_level = K); bytes are the stream prefix the
//     level needs (strata_decode_result.bytes_used).
//   * meshoptimizer, on positions quantized to the same grid as Strata's (the stream header's
//     position_min and position_step), as 16-bit integers padded to 4 per vertex (the vertex
//     codec needs a multiple of 4 bytes):
//     - meshopt_full: the whole mesh, meshopt_optimizeVertexCache + meshopt_optimizeVertexFetch
//       (the library's recommended order), meshopt_encodeIndexBuffer + meshopt_encodeVertexBuffer,
//       then zstd (level 19) over both; plus a 24-byte header (counts, grid).
//     - meshopt_lod: a chain of LODs from meshopt_simplify at 1/2, 1/4, ... of the triangles
//       (down to 1/64, or until simplify stops shrinking), each coded like meshopt_full on its
//       own (8-byte header; the 16-byte grid once); bytes cumulative from the coarsest LOD up to
//       the full mesh, which is the chain's last entry.
//     Every meshopt stream is decoded again (zstd, meshopt_decode*) and the distance measured on
//     what comes out.
//   * The error: the symmetric sampled surface distance of strata_bench_corpus
//     (surface_distance.hpp), RMS and max relative to the input's bounding-box diagonal.
// Writes a Markdown report (stdout and --md), merges its rows into the rate-distortion CSV
// (--rd-csv: the rows of the codecs it measures are replaced, the others, which
// strata_bench_corpus writes, are kept), and draws error against bytes, log-log (--plot).
// Not used by the tests; the corpus is only read from DIR.
#include <zstd.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "meshoptimizer.h"
#include "render.hpp"
#include "strata/decoder.h"
#include "strata/encoder.hpp"
#include "strata/mesh.hpp"
#include "surface_distance.hpp"

namespace {

using namespace surface_distance;
namespace rd = strata::render;

constexpr int kZstdLevel = 19;
constexpr size_t kGridHeader = 16;  // position_min[3] + step, as floats
constexpr size_t kLodHeader = 8;    // vertex count + index count
constexpr int kMaxHalvings = 6;     // the LOD chain goes down to 1/64 of the triangles

struct Point {
  std::string codec;
  uint32_t level = 0;
  size_t triangles = 0;
  uint64_t bytes = 0;    // cumulative for strata_progressive and meshopt_lod
  uint64_t own = 0;      // meshopt_lod: this LOD's own bytes
  Distortion dist;
};

struct MeshResult {
  std::string name, error;
  size_t triangles = 0;  // input triangles (degenerate ones dropped), the b/t divisor
  std::vector<Point> points;
  std::vector<std::string> warnings;
};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// ---- meshoptimizer ------------------------------------------------------------------------

struct Grid {
  float min[3] = {0, 0, 0};
  float step = 1;
  int bits = 12;
};

// One LOD coded with meshopt's codecs + zstd; `decoded` is what decoding the bytes gives.
struct Coded {
  uint64_t bytes = 0;
  Soup decoded;
};

Coded meshopt_code(const std::vector<float>& pos, std::vector<uint32_t> idx, const Grid& g, size_t header,
                   std::vector<std::string>& warnings) {
  const size_t V = pos.size() / 3;
  const uint32_t qmax = (1u << g.bits) - 1;
  std::vector<uint16_t> q(4 * V, 0);
  for (size_t i = 0; i < V; ++i)
    for (int k = 0; k < 3; ++k) {
      double x = std::round((pos[3 * i + k] - g.min[k]) / g.step);
      q[4 * i + k] = (uint16_t)std::clamp(x, 0.0, (double)qmax);
    }
  meshopt_optimizeVertexCache(idx.data(), idx.data(), idx.size(), V);
  std::vector<uint16_t> fetched(4 * V);
  const size_t used = meshopt_optimizeVertexFetch(fetched.data(), idx.data(), idx.size(), q.data(), V, 8);
  fetched.resize(4 * used);
  std::vector<unsigned char> ib(meshopt_encodeIndexBufferBound(idx.size(), used));
  ib.resize(meshopt_encodeIndexBuffer(ib.data(), ib.size(), idx.data(), idx.size()));
  std::vector<unsigned char> vb(meshopt_encodeVertexBufferBound(used, 8));
  vb.resize(meshopt_encodeVertexBuffer(vb.data(), vb.size(), fetched.data(), used, 8));
  std::vector<unsigned char> raw(ib);
  raw.insert(raw.end(), vb.begin(), vb.end());
  std::vector<unsigned char> z(ZSTD_compressBound(raw.size()));
  const size_t zn = ZSTD_compress(z.data(), z.size(), raw.data(), raw.size(), kZstdLevel);
  if (ZSTD_isError(zn)) throw std::runtime_error(std::string("ZSTD_compress: ") + ZSTD_getErrorName(zn));
  z.resize(zn);
  Coded c;
  c.bytes = header + zn;

  // Decode what would be sent: zstd, then the two meshopt decoders (the sizes travel in the header).
  std::vector<unsigned char> back(raw.size());
  const size_t bn = ZSTD_decompress(back.data(), back.size(), z.data(), z.size());
  if (ZSTD_isError(bn) || bn != raw.size()) throw std::runtime_error("ZSTD_decompress failed");
  std::vector<uint32_t> idx2(idx.size());
  std::vector<uint16_t> q2(4 * used);
  if (meshopt_decodeIndexBuffer(idx2.data(), idx2.size(), 4, back.data(), ib.size()) != 0 ||
      meshopt_decodeVertexBuffer(q2.data(), used, 8, back.data() + ib.size(), vb.size()) != 0)
    throw std::runtime_error("meshopt decode failed");
  // The index codec keeps the triangle order and each triangle's winding, and may rotate a
  // triangle's corners.
  bool same = idx2.size() == idx.size() && q2 == fetched;
  for (size_t t = 0; same && t < idx.size(); t += 3) {
    const uint32_t* a = &idx[t];
    const uint32_t* b = &idx2[t];
    same = (a[0] == b[0] && a[1] == b[1] && a[2] == b[2]) || (a[0] == b[1] && a[1] == b[2] && a[2] == b[0]) ||
           (a[0] == b[2] && a[1] == b[0] && a[2] == b[1]);
  }
  if (!same) warnings.push_back("meshopt round trip is not exact");
  c.decoded.tri = idx2;
  c.decoded.pos.resize(3 * used);
  for (size_t i = 0; i < used; ++i)
    for (int k = 0; k < 3; ++k) c.decoded.pos[3 * i + k] = g.min[k] + (float)q2[4 * i + k] * g.step;
  return c;
}

// ---- one mesh ------------------------------------------------------------------------------

struct Config {
  int bits = 12;
  size_t samples = 20000;
  int threads = 1;
  strata::EncodeOptions encode;  // Strata's options (position_bits and verify are set from here)
  bool no_meshopt = false;       // Strata's curve alone (for quick comparisons of encoder options)
};

MeshResult run_mesh(const std::string& path, const Config& cfg) {
  MeshResult r;
  r.name = std::filesystem::path(path).stem().string();
  strata::Mesh mesh;
  try {
    mesh = strata::load_mesh(path);
  } catch (const std::exception& e) {
    r.error = std::string("load: ") + e.what();
    return r;
  }
  Soup input;  // the triangles both codecs code (a repeated index dropped, as Strata does)
  input.pos = mesh.positions;
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    uint32_t a = mesh.triangles[3 * t], b = mesh.triangles[3 * t + 1], c = mesh.triangles[3 * t + 2];
    if (a == b || b == c || a == c) continue;
    input.tri.insert(input.tri.end(), {a, b, c});
  }
  r.triangles = input.triangles();
  if (!r.triangles) {
    r.error = "no triangles";
    return r;
  }
  const Reference ref = make_reference(input, cfg.samples);

  // Strata: the progressive stream, every level through the decoder API.
  strata::EncodeOptions eo = cfg.encode;
  eo.position_bits = cfg.bits;
  eo.verify = false;
  std::vector<uint8_t> stream;
  try {
    stream = strata::encode(mesh, eo);
  } catch (const std::exception& e) {
    r.error = std::string("strata encode: ") + e.what();
    return r;
  }
  strata_header h;
  size_t need = 0;
  if (strata_peek_header(stream.data(), stream.size(), &h, &need) != STRATA_OK) {
    r.error = "strata: bad header";
    return r;
  }
  std::vector<rd::LevelMesh> levels;
  try {
    levels = rd::decode_levels(stream.data(), stream.size(), rd::parse_levels("all", h.level_count));
  } catch (const std::exception& e) {
    r.error = std::string("strata decode: ") + e.what();
    return r;
  }
  for (const rd::LevelMesh& l : levels) {
    Soup s;
    s.pos = l.positions;
    s.tri = l.indices;
    Point p;
    p.codec = "strata_progressive";
    p.level = l.level;
    p.triangles = l.triangles;
    p.bytes = p.own = l.bytes;
    p.dist = distortion(ref, s, cfg.samples, cfg.threads);
    r.points.push_back(p);
  }

  // meshoptimizer on the same quantization grid.
  Grid g;
  std::copy(h.position_min, h.position_min + 3, g.min);
  g.step = h.position_step;
  g.bits = (int)h.position_bits;
  try {
    Coded full = meshopt_code(input.pos, input.tri, g, kGridHeader + kLodHeader, r.warnings);
    Point p;
    p.codec = "meshopt_full";
    p.triangles = r.triangles;
    p.bytes = p.own = full.bytes;
    p.dist = distortion(ref, full.decoded, cfg.samples, cfg.threads);
    const Distortion full_dist = p.dist;
    r.points.push_back(p);

    // The LOD chain, finest first: the full mesh, then meshopt_simplify at 1/2, 1/4, ...
    std::vector<std::pair<std::vector<uint32_t>, Coded>> chain;
    chain.push_back({input.tri, full});
    chain.back().second.bytes = full.bytes - kGridHeader;
    const size_t V = input.pos.size() / 3;
    for (int k = 1; k <= kMaxHalvings; ++k) {
      const size_t target = r.triangles >> k;
      if (target < 4) break;
      std::vector<uint32_t> lod(input.tri.size());
      lod.resize(meshopt_simplify(lod.data(), input.tri.data(), input.tri.size(), input.pos.data(), V,
                                  3 * sizeof(float), 3 * target, FLT_MAX, 0, nullptr));
      const size_t prev = chain.back().first.size();
      if (lod.empty() || lod.size() * 10 > prev * 9) break;  // simplify stopped shrinking the mesh
      Coded c = meshopt_code(input.pos, lod, g, kLodHeader, r.warnings);
      chain.push_back({std::move(lod), std::move(c)});
    }
    std::reverse(chain.begin(), chain.end());
    uint64_t cum = kGridHeader;
    for (size_t i = 0; i < chain.size(); ++i) {
      cum += chain[i].second.bytes;
      Point q;
      q.codec = "meshopt_lod";
      q.level = (uint32_t)i;
      q.triangles = chain[i].first.size() / 3;
      q.bytes = cum;
      q.own = chain[i].second.bytes + kGridHeader;  // this LOD sent alone
      q.dist = i + 1 == chain.size() ? full_dist : distortion(ref, chain[i].second.decoded, cfg.samples, cfg.threads);
      r.points.push_back(q);
    }
  } catch (const std::exception& e) {
    r.error = std::string("meshopt: ") + e.what();
  }
  return r;
}

// ---- reports -------------------------------------------------------------------------------

std::vector<const Point*> of(const MeshResult& r, const std::string& codec) {
  std::vector<const Point*> v;
  for (const Point& p : r.points)
    if (p.codec == codec) v.push_back(&p);
  return v;
}

// The first point of a curve (coarse to fine) whose RMS error is at most `e`.
const Point* first_below(const std::vector<const Point*>& curve, double e) {
  for (const Point* p : curve)
    if (p->dist.rms <= e) return p;
  return nullptr;
}

const double kThresholds[] = {1e-2, 3e-3, 1e-3, 3e-4};

std::string markdown(const std::vector<MeshResult>& rows, const Config& cfg, const std::string& dir) {
  std::ostringstream o;
  o << "# Rate–distortion: Strata levels vs meshoptimizer\n\n";
  o << "Corpus `" << dir << "`, " << cfg.bits << "-bit positions on Strata's grid for both, " << cfg.samples
    << " surface samples per side. Error: symmetric sampled surface distance to the input, relative to its "
       "bounding-box diagonal. Bytes: Strata, the stream prefix a level needs; `meshopt_lod`, the chain "
       "sent coarse to fine (cumulative); \"alone\", that LOD by itself. b/t: 8 · bytes / input triangles. "
       "meshoptimizer "
    << MESHOPTIMIZER_VERSION / 1000 << "." << MESHOPTIMIZER_VERSION % 1000 / 10 << ", zstd " << ZSTD_versionString()
    << " level " << kZstdLevel << ".\n\n";

  // Medians first.
  o << "## Medians over the folder\n\n";
  {
    std::vector<double> s_bt, m_bt, ratio, chain_ratio, s_rms, m_rms;
    for (const MeshResult& r : rows) {
      if (!r.error.empty()) continue;
      auto s = of(r, "strata_progressive"), m = of(r, "meshopt_full"), c = of(r, "meshopt_lod");
      if (s.empty() || m.empty() || c.empty()) continue;
      s_bt.push_back(8.0 * s.back()->bytes / r.triangles);
      m_bt.push_back(8.0 * m.back()->bytes / r.triangles);
      ratio.push_back((double)s.back()->bytes / m.back()->bytes);
      chain_ratio.push_back((double)s.back()->bytes / c.back()->bytes);
      s_rms.push_back(s.back()->dist.rms);
      m_rms.push_back(m.back()->dist.rms);
    }
    o << "Full resolution, " << s_bt.size() << " meshes:\n\n";
    o << "| | Strata progressive (all levels) | meshopt full mesh | meshopt LOD chain (all LODs) |\n|---|--:|--:|--:|\n";
    std::vector<double> c_bt;
    for (const MeshResult& r : rows)
      if (r.error.empty() && !of(r, "meshopt_lod").empty()) c_bt.push_back(8.0 * of(r, "meshopt_lod").back()->bytes / r.triangles);
    o << "| median b/t | " << fmt("%.2f", median(s_bt)) << " | " << fmt("%.2f", median(m_bt)) << " | "
      << fmt("%.2f", median(c_bt)) << " |\n";
    o << "| median Strata / this (bytes) | 1 | " << fmt("%.3f", median(ratio)) << " | " << fmt("%.3f", median(chain_ratio))
      << " |\n";
    o << "| median RMS | " << fmt("%.2e", median(s_rms)) << " | " << fmt("%.2e", median(m_rms)) << " | "
      << fmt("%.2e", median(m_rms)) << " |\n\n";
  }
  o << "Bits per input triangle to first reach an RMS error (the first Strata level, the first LOD of the chain), "
       "median over the meshes where both reach it; ratios are medians of the per-mesh ratios (< 1: Strata "
       "needs fewer bytes):\n\n";
  o << "| RMS ≤ | meshes | Strata b/t | meshopt chain b/t | meshopt LOD alone b/t | Strata / chain | Strata / LOD alone |\n";
  o << "|--:|--:|--:|--:|--:|--:|--:|\n";
  for (double e : kThresholds) {
    std::vector<double> sb, cb, ab, rc, ra;
    for (const MeshResult& r : rows) {
      if (!r.error.empty()) continue;
      const Point* s = first_below(of(r, "strata_progressive"), e);
      const Point* c = first_below(of(r, "meshopt_lod"), e);
      if (!s || !c) continue;
      sb.push_back(8.0 * s->bytes / r.triangles);
      cb.push_back(8.0 * c->bytes / r.triangles);
      ab.push_back(8.0 * c->own / r.triangles);
      rc.push_back((double)s->bytes / c->bytes);
      ra.push_back((double)s->bytes / c->own);
    }
    o << "| " << fmt("%.0e", e) << " | " << sb.size() << " | " << fmt("%.2f", median(sb)) << " | "
      << fmt("%.2f", median(cb)) << " | " << fmt("%.2f", median(ab)) << " | " << fmt("%.2f", median(rc)) << " | "
      << fmt("%.2f", median(ra)) << " |\n";
  }
  {
    // The target: at every byte budget, Strata's error at most the chain's. The error at
    // a budget is that of the finest level (LOD) the budget completes; none yet: infinite.
    o << "\nError at a byte budget (bits per input triangle; the finest Strata level, the finest LOD of the chain "
         "whose cumulative bytes fit), median over the meshes (inf: the budget completes nothing on most):\n\n";
    o << "| budget b/t | Strata RMS | meshopt chain RMS | meshes where Strata ≤ chain |\n|--:|--:|--:|--:|\n";
    const double budgets[] = {0.25, 0.5, 1, 2, 4, 8, 16, 32};
    auto at = [](const std::vector<const Point*>& curve, double bytes) {
      double e = INFINITY;
      for (const Point* p : curve)
        if ((double)p->bytes <= bytes) e = std::min(e, p->dist.rms);
      return e;
    };
    for (double bt : budgets) {
      std::vector<double> se, ce;
      size_t wins = 0;
      for (const MeshResult& r : rows) {
        if (!r.error.empty()) continue;
        auto s = of(r, "strata_progressive"), c = of(r, "meshopt_lod");
        if (s.empty() || c.empty()) continue;
        const double bytes = bt * r.triangles / 8.0;
        se.push_back(at(s, bytes));
        ce.push_back(at(c, bytes));
        wins += se.back() <= ce.back();
      }
      auto f = [&](double x) { return std::isinf(x) ? std::string("inf") : fmt("%.2e", x); };
      o << "| " << fmt("%g", bt) << " | " << f(median(se)) << " | " << f(median(ce)) << " | " << wins << " of "
        << se.size() << " |\n";
    }
  }
  {
    std::vector<double> sb, cb, se, ce;
    for (const MeshResult& r : rows) {
      if (!r.error.empty()) continue;
      auto s = of(r, "strata_progressive"), c = of(r, "meshopt_lod");
      if (s.empty() || c.empty()) continue;
      sb.push_back(8.0 * s.front()->bytes / r.triangles);
      cb.push_back(8.0 * c.front()->bytes / r.triangles);
      se.push_back(s.front()->dist.rms);
      ce.push_back(c.front()->dist.rms);
    }
    o << "\nCoarsest level: Strata level 0, median " << fmt("%.2f", median(sb)) << " b/t at RMS " << fmt("%.2e", median(se))
      << "; meshopt's coarsest LOD, median " << fmt("%.2f", median(cb)) << " b/t at RMS " << fmt("%.2e", median(ce))
      << ".\n\n";
  }

  o << "## Per mesh\n\n";
  for (const MeshResult& r : rows) {
    o << "### " << r.name << "\n\n";
    if (!r.error.empty()) {
      o << "FAILED: " << r.error << "\n\n";
      continue;
    }
    o << "| codec | level | triangles | bytes so far | b/t | alone | RMS | max |\n|---|--:|--:|--:|--:|--:|--:|--:|\n";
    for (const Point& p : r.points)
      o << "| " << p.codec << " | " << p.level << " | " << rd::thousands(p.triangles) << " | " << rd::thousands(p.bytes)
        << " | " << fmt("%.2f", 8.0 * p.bytes / r.triangles) << " | "
        << (p.codec == "meshopt_lod" ? rd::thousands(p.own) : std::string()) << " | " << fmt("%.2e", p.dist.rms)
        << " | " << fmt("%.2e", p.dist.max) << " |\n";
    for (const auto& w : r.warnings) o << "\nwarning: " << w << "\n";
    o << "\n";
  }
  return o.str();
}

// ---- rd.csv: merged with what strata_bench_corpus wrote ------------------------------------

struct CsvRow {
  std::string mesh, codec, rest;  // rest: "level,triangles,bytes,rms,max"
};
const char* kCsvHeader = "mesh,codec,level,triangles,bytes,rms,max";
const std::vector<std::string> kOwnCodecs = {"strata_progressive", "meshopt_full", "meshopt_lod"};

int codec_rank(const std::string& c) {
  if (c == "strata_progressive") return 0;
  if (c == "strata_single") return 1;
  if (c.rfind("draco", 0) == 0) return 2;
  if (c == "meshopt_full") return 3;
  if (c == "meshopt_lod") return 4;
  return 5;
}

std::string merge_csv(const std::string& path, const std::vector<MeshResult>& rows, std::vector<std::string>& notes) {
  std::vector<CsvRow> out;
  std::map<std::string, bool> ran;
  for (const MeshResult& r : rows)
    if (r.error.empty()) ran[r.name] = true;
  std::map<std::string, std::string> old_strata;  // "mesh,level" -> "triangles,bytes"
  std::ifstream in(path);
  if (in) {
    std::string line;
    std::getline(in, line);
    if (line != kCsvHeader) throw std::runtime_error(path + ": unexpected header '" + line + "'");
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      size_t a = line.find(','), b = a == std::string::npos ? a : line.find(',', a + 1);
      if (b == std::string::npos) throw std::runtime_error(path + ": bad row '" + line + "'");
      CsvRow c{line.substr(0, a), line.substr(a + 1, b - a - 1), line.substr(b + 1)};
      const bool own = std::find(kOwnCodecs.begin(), kOwnCodecs.end(), c.codec) != kOwnCodecs.end();
      if (own && ran.count(c.mesh)) {
        if (c.codec == "strata_progressive") {
          std::istringstream ss(c.rest);
          std::string level, tris, bytes;
          std::getline(ss, level, ',');
          std::getline(ss, tris, ',');
          std::getline(ss, bytes, ',');
          old_strata[c.mesh + "," + level] = tris + "," + bytes;
        }
        continue;  // replaced by this run's rows
      }
      out.push_back(c);
    }
  }
  for (const MeshResult& r : rows) {
    if (!r.error.empty()) continue;
    for (const Point& p : r.points) {
      std::string rest = std::to_string(p.level) + "," + std::to_string(p.triangles) + "," + std::to_string(p.bytes) +
                         "," + fmt("%.4e", p.dist.rms) + "," + fmt("%.4e", p.dist.max);
      if (p.codec == "strata_progressive") {
        auto it = old_strata.find(r.name + "," + std::to_string(p.level));
        const std::string now = std::to_string(p.triangles) + "," + std::to_string(p.bytes);
        if (it != old_strata.end() && it->second != now)
          notes.push_back(r.name + " level " + std::to_string(p.level) + ": " + path + " had triangles,bytes " +
                          it->second + ", this run " + now + " (other options, or an older strata_bench_corpus run?)");
      }
      out.push_back({r.name, p.codec, rest});
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const CsvRow& x, const CsvRow& y) {
    if (x.mesh != y.mesh) return x.mesh < y.mesh;
    return codec_rank(x.codec) < codec_rank(y.codec);
  });
  std::ostringstream o;
  o << kCsvHeader << "\n";
  for (const CsvRow& c : out) o << c.mesh << "," << c.codec << "," << c.rest << "\n";
  return o.str();
}

// ---- the plot ------------------------------------------------------------------------------

constexpr rd::Rgb kInk{40, 40, 48}, kGridLine{226, 226, 232}, kAxis{120, 120, 128};
constexpr rd::Rgb kStrata{31, 97, 180}, kChain{222, 110, 20}, kAlone{170, 170, 170};

void marker(rd::Image& img, double x, double y, rd::Rgb c, bool hollow = false) {
  const int xi = (int)std::lround(x), yi = (int)std::lround(y);
  img.fill_rect(xi - 3, yi - 3, 7, 7, c);
  if (hollow) img.fill_rect(xi - 1, yi - 1, 3, 3, rd::kBackground);
}

std::string decade(int e) { return "1e" + std::to_string(e); }

// One panel: RMS error against bytes, both log10, decades from the data.
void plot_panel(rd::Image& img, int x0, int y0, int w, int h, const MeshResult& r) {
  auto s = of(r, "strata_progressive"), c = of(r, "meshopt_lod");
  double bx0 = INFINITY, bx1 = -INFINITY, ey0 = INFINITY, ey1 = -INFINITY;
  for (const Point& p : r.points) {
    if (!(p.dist.rms > 0) || !p.bytes) continue;
    for (double b : {(double)p.bytes, (double)p.own}) bx0 = std::min(bx0, b), bx1 = std::max(bx1, b);
    ey0 = std::min(ey0, p.dist.rms), ey1 = std::max(ey1, p.dist.rms);
  }
  rd::draw_text(img, x0 + 8, y0 + 6, r.name + " (" + rd::thousands(r.triangles) + " triangles)", kInk, 2);
  if (!(bx0 <= bx1) || !(ey0 <= ey1)) return;
  const int lx0 = (int)std::floor(std::log10(bx0)), lx1 = std::max(lx0 + 1, (int)std::ceil(std::log10(bx1)));
  const int ly0 = (int)std::floor(std::log10(ey0)), ly1 = std::max(ly0 + 1, (int)std::ceil(std::log10(ey1)));
  const int left = x0 + 62, right = x0 + w - 14, top = y0 + 44, bottom = y0 + h - 34;
  auto X = [&](double b) { return left + (std::log10(b) - lx0) / (lx1 - lx0) * (right - left); };
  auto Y = [&](double e) { return bottom - (std::log10(e) - ly0) / (ly1 - ly0) * (bottom - top); };
  for (int k = lx0; k <= lx1; ++k) {
    for (int m = 2; m < 10 && k < lx1; ++m) rd::draw_line(img, X(m * std::pow(10, k)), top, X(m * std::pow(10, k)), bottom, {240, 240, 244});
    rd::draw_line(img, X(std::pow(10, k)), top, X(std::pow(10, k)), bottom, kGridLine);
    const std::string t = decade(k);
    rd::draw_text(img, (int)X(std::pow(10, k)) - rd::text_width(t, 1) / 2, bottom + 6, t, kInk, 1);
  }
  for (int k = ly0; k <= ly1; ++k) {
    rd::draw_line(img, left, Y(std::pow(10, k)), right, Y(std::pow(10, k)), kGridLine);
    const std::string t = decade(k);
    rd::draw_text(img, left - 6 - rd::text_width(t, 1), (int)Y(std::pow(10, k)) - 3, t, kInk, 1);
  }
  rd::draw_line(img, left, bottom, right, bottom, kAxis);
  rd::draw_line(img, left, top, left, bottom, kAxis);
  const std::string xl = "bytes";
  rd::draw_text(img, (left + right) / 2 - rd::text_width(xl, 1) / 2, bottom + 18, xl, kAxis, 1);
  rd::draw_text(img, left - 40, top - 14, "RMS error / diagonal", kAxis, 1);
  for (const Point* p : c) marker(img, X((double)p->own), Y(p->dist.rms), kAlone, true);
  auto curve = [&](const std::vector<const Point*>& v, rd::Rgb col) {
    for (size_t i = 1; i < v.size(); ++i)
      rd::draw_line(img, X((double)v[i - 1]->bytes), Y(v[i - 1]->dist.rms), X((double)v[i]->bytes), Y(v[i]->dist.rms), col, 2);
    for (const Point* p : v) marker(img, X((double)p->bytes), Y(p->dist.rms), col);
  };
  curve(c, kChain);
  curve(s, kStrata);
}

rd::Image plot(const std::vector<const MeshResult*>& meshes) {
  const int pw = 420, ph = 300, cols = std::min<int>(3, (int)meshes.size());
  const int rows = ((int)meshes.size() + cols - 1) / cols, legend_h = 34;
  rd::Image img(cols * pw, rows * ph + legend_h, rd::kBackground);
  // The legend.
  const std::string names[3] = {"Strata levels (stream prefix)", "meshopt LOD chain (cumulative)",
                                 "one meshopt LOD alone"};
  int scale = 2;
  if (12 + 3 * (32 + 28) + rd::text_width(names[0] + names[1] + names[2], 2) > img.width) scale = 1;
  int x = 12;
  const int y = 12;
  auto item = [&](rd::Rgb c, bool hollow, bool line, const std::string& t) {
    if (line) rd::draw_line(img, x, y + 6, x + 24, y + 6, c, 2);
    marker(img, x + 12, y + 6, c, hollow);
    rd::draw_text(img, x + 32, y + (scale == 1 ? 3 : 0), t, kInk, scale);
    x += 32 + rd::text_width(t, scale) + 28;
  };
  item(kStrata, false, true, names[0]);
  item(kChain, false, true, names[1]);
  item(kAlone, true, false, names[2]);
  for (size_t i = 0; i < meshes.size(); ++i) {
    const int px = (int)(i % cols) * pw, py = legend_h + (int)(i / cols) * ph;
    plot_panel(img, px, py, pw, ph, *meshes[i]);
    img.fill_rect(px, py, pw, 1, kGridLine);
    if (i % cols) img.fill_rect(px, py, 1, ph, kGridLine);
  }
  return img;
}

// ---- main ----------------------------------------------------------------------------------

int usage() {
  std::cerr << "usage: strata_bench_rd DIR [--bits N] [--samples N] [--threads N] [--md FILE] [--rd-csv FILE]\n"
               "                       [--plot FILE] [--plot-meshes a,b,...] [--contraction-order quadric|paper]\n"
               "                       [--removal-order error|topology] [--error-quantile Q] [--base-triangles N]\n"
               "                       [--error-cap E] [--error-accumulate] [--layering-stop F]\n"
               "                       [--level-growth G] [--split-rounds on|off] [--contraction-batch F]\n"
               "                       [--preserve-topology] [--only a,b,...]\n"
               "  --bits N         position quantization bits, 8..16 (default 12), the grid for both codecs\n"
               "  --samples N      surface samples per side for the distance (default 20000)\n"
               "  --threads N      threads for the distance queries (default: hardware, at most 8)\n"
               "  --md FILE        also write the Markdown report\n"
               "  --rd-csv FILE    merge this run's rows (strata_progressive, meshopt_full, meshopt_lod)\n"
               "                   into FILE, keeping the other codecs' rows\n"
               "  --plot FILE      PNG of RMS error against bytes, log-log, one panel per mesh\n"
               "  --plot-meshes L  the meshes to plot (default: all)\n"
               "  --contraction-order, --removal-order, --error-quantile, --error-cap, --error-accumulate,\n"
               "  --layering-stop, --level-growth, --split-rounds, --contraction-batch, --base-triangles,\n"
               "  --preserve-topology:\n"
               "                   Strata's encoder options, as for strata encode (defaults: the encoder's)\n"
               "  --only L         run only these meshes of DIR (names without .off)\n";
  return 2;
}

bool write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  return (bool)f;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir, md_path, csv_path, plot_path;
  std::vector<std::string> plot_meshes, only;
  Config cfg;
  cfg.threads = (int)std::min(8u, std::max(1u, std::thread::hardware_concurrency()));
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--bits" && (v = value())) cfg.bits = std::atoi(v);
    else if (a == "--samples" && (v = value())) cfg.samples = (size_t)std::max(0L, std::atol(v));
    else if (a == "--threads" && (v = value())) cfg.threads = std::atoi(v);
    else if (a == "--md" && (v = value())) md_path = v;
    else if (a == "--rd-csv" && (v = value())) csv_path = v;
    else if (a == "--plot" && (v = value())) plot_path = v;
    else if (a == "--contraction-order" && (v = value())) {
      if (std::string(v) == "paper") cfg.encode.contraction_order = strata::EncodeOptions::ContractionOrder::paper;
      else if (std::string(v) == "quadric") cfg.encode.contraction_order = strata::EncodeOptions::ContractionOrder::quadric;
      else return usage();
    } else if (a == "--removal-order" && (v = value())) {
      if (std::string(v) == "error") cfg.encode.removal_order = strata::EncodeOptions::RemovalOrder::error;
      else if (std::string(v) == "topology") cfg.encode.removal_order = strata::EncodeOptions::RemovalOrder::topology;
      else return usage();
    } else if (a == "--error-quantile" && (v = value())) {
      cfg.encode.error_quantile = std::atof(v);
      if (!(cfg.encode.error_quantile > 0 && cfg.encode.error_quantile <= 1)) return usage();
    } else if (a == "--base-triangles" && (v = value())) {
      cfg.encode.base_triangles = (uint32_t)std::max(1L, std::atol(v));
    } else if (a == "--layering-stop" && (v = value())) {
      cfg.encode.layering_stop = std::atof(v);
    } else if (a == "--level-growth" && (v = value())) {
      cfg.encode.level_growth = std::atof(v);
    } else if (a == "--contraction-batch" && (v = value())) {
      cfg.encode.contraction_batch = std::atof(v);
    } else if (a == "--split-rounds" && (v = value())) {
      cfg.encode.split_rounds = std::string(v) != "off";
    } else if (a == "--error-cap" && (v = value())) {
      cfg.encode.error_cap = std::atof(v);
    } else if (a == "--error-accumulate") {
      cfg.encode.error_accumulate = true;
    } else if (a == "--preserve-topology") {
      cfg.encode.preserve_topology = true;
    } else if (a == "--only" && (v = value())) {
      std::stringstream ss(v);
      std::string item;
      while (std::getline(ss, item, ','))
        if (!item.empty()) only.push_back(item);
    } else if (a == "--plot-meshes" && (v = value())) {
      std::stringstream ss(v);
      std::string item;
      while (std::getline(ss, item, ','))
        if (!item.empty()) plot_meshes.push_back(item);
    } else if (!a.empty() && a[0] != '-' && dir.empty()) dir = a;
    else return usage();
  }
  if (dir.empty() || cfg.bits < 8 || cfg.bits > 16 || cfg.samples < 1 || cfg.threads < 1) return usage();

  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return (char)std::tolower(c); });
    if (e.is_regular_file() && ext == ".off" &&
        (only.empty() || std::find(only.begin(), only.end(), e.path().stem().string()) != only.end()))
      files.push_back(e.path().string());
  }
  if (ec) {
    std::cerr << "strata_bench_rd: " << dir << ": " << ec.message() << "\n";
    return 1;
  }
  if (files.empty()) {
    std::cerr << "strata_bench_rd: no .off files in " << dir << "\n";
    return 1;
  }
  std::sort(files.begin(), files.end());

  std::vector<MeshResult> rows;
  for (const auto& f : files) {
    std::cerr << "  " << std::filesystem::path(f).filename().string() << " ..." << std::flush;
    rows.push_back(run_mesh(f, cfg));
    std::cerr << (rows.back().error.empty() ? " done\n" : " FAILED: " + rows.back().error + "\n");
    for (const auto& w : rows.back().warnings) std::cerr << "    warning: " << w << "\n";
  }

  int rc = 0;
  const std::string md = markdown(rows, cfg, dir);
  std::cout << md;
  if (!md_path.empty() && !write_text(md_path, md)) {
    std::cerr << "strata_bench_rd: cannot write " << md_path << "\n";
    rc = 1;
  }
  if (!csv_path.empty()) {
    try {
      std::vector<std::string> notes;
      const std::string merged = merge_csv(csv_path, rows, notes);
      for (const auto& n : notes) std::cerr << "strata_bench_rd: warning: " << n << "\n";
      if (!write_text(csv_path, merged)) throw std::runtime_error("cannot write " + csv_path);
    } catch (const std::exception& e) {
      std::cerr << "strata_bench_rd: " << e.what() << "\n";
      rc = 1;
    }
  }
  if (!plot_path.empty()) {
    std::vector<const MeshResult*> pick;
    for (const MeshResult& r : rows)
      if (r.error.empty() && (plot_meshes.empty() || std::find(plot_meshes.begin(), plot_meshes.end(), r.name) != plot_meshes.end()))
        pick.push_back(&r);
    for (const std::string& n : plot_meshes)
      if (std::none_of(rows.begin(), rows.end(), [&](const MeshResult& r) { return r.name == n && r.error.empty(); }))
        std::cerr << "strata_bench_rd: warning: --plot-meshes: no result for '" << n << "'\n";
    try {
      if (pick.empty()) throw std::runtime_error("nothing to plot");
      rd::write_png(plot_path, plot(pick));
    } catch (const std::exception& e) {
      std::cerr << "strata_bench_rd: " << plot_path << ": " << e.what() << "\n";
      rc = 1;
    }
  }
  for (const MeshResult& r : rows)
    if (!r.error.empty() || !r.warnings.empty()) rc = rc ? rc : 3;
  return rc;
}
