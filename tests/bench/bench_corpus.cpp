// strata_bench_corpus: compares Strata with Draco on a folder of .off meshes.
//
//   strata_bench_corpus DIR [--bits N] [--repeat R] [--encode-repeat E] [--draco-speed LIST]
//                           [--csv FILE] [--md FILE]
//
// For every mesh, in the same process and run:
//   * Strata: encode (verify off, median of E), whole-stream decode into preallocated caller
//     buffers (median of R), workspace, and an exactness check of the round trip.
//   * Draco: positions only, quantized with the same bits, at each speed in LIST (encoding speed
//     = decoding speed); encode (median of E), DecodeMeshFromBuffer (median of R), vertex count
//     after the round trip, and the peak heap during one decode (counting operator new hook).
// Default speeds: 10 and 0 (-cl 10 of draco_encoder).
// Writes a Markdown report to stdout (and --md FILE) and one CSV row per mesh to --csv FILE.
// Not used by the tests; the corpus is only read from DIR.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "draco/compression/decode.h"
#include "draco/compression/encode.h"
#include "draco/core/decoder_buffer.h"
#include "draco/core/encoder_buffer.h"
#include "draco/mesh/mesh.h"
#include "strata/decoder.h"
#include "strata/encoder.hpp"
#include "strata/mesh.hpp"

// ---------------------------------------------------------------------------------------
// Heap accounting: every global operator new/delete of the process (Draco included, it is
// linked statically into this binary) goes through these, which keep the bytes currently
// allocated and the peak. Only the bench's main thread allocates while a measurement runs.
namespace heap {
std::atomic<int64_t> current{0}, peak{0};
constexpr size_t kHeader = 16;  // keeps malloc's 16-byte alignment for the payload

inline void note_alloc(size_t n) {
  int64_t c = current.fetch_add((int64_t)n, std::memory_order_relaxed) + (int64_t)n;
  int64_t p = peak.load(std::memory_order_relaxed);
  while (c > p && !peak.compare_exchange_weak(p, c, std::memory_order_relaxed)) {
  }
}
inline void note_free(size_t n) { current.fetch_sub((int64_t)n, std::memory_order_relaxed); }

void* alloc(size_t n) {
  void* raw = std::malloc(n + kHeader);
  if (!raw) return nullptr;
  *static_cast<size_t*>(raw) = n;
  note_alloc(n);
  return static_cast<char*>(raw) + kHeader;
}
void release(void* p) {
  if (!p) return;
  char* raw = static_cast<char*>(p) - kHeader;
  note_free(*reinterpret_cast<size_t*>(raw));
  std::free(raw);
}
// Over-aligned: a header of `align` bytes in front; the size sits just before the payload.
void* alloc_aligned(size_t n, size_t align) {
  if (align < kHeader) align = kHeader;
  size_t total = (n + 2 * align - 1) / align * align;
  void* raw = std::aligned_alloc(align, total);
  if (!raw) return nullptr;
  char* p = static_cast<char*>(raw) + align;
  reinterpret_cast<size_t*>(p)[-1] = n;
  note_alloc(n);
  return p;
}
void release_aligned(void* p, size_t align) {
  if (!p) return;
  if (align < kHeader) align = kHeader;
  note_free(reinterpret_cast<size_t*>(p)[-1]);
  std::free(static_cast<char*>(p) - align);
}
// Peak bytes above the level at the start of fn().
int64_t peak_during(const std::function<void()>& fn) {
  int64_t base = current.load();
  peak.store(base);
  fn();
  return peak.load() - base;
}
}  // namespace heap

void* operator new(size_t n) {
  if (void* p = heap::alloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void* operator new(size_t n, const std::nothrow_t&) noexcept { return heap::alloc(n ? n : 1); }
void* operator new[](size_t n, const std::nothrow_t&) noexcept { return heap::alloc(n ? n : 1); }
void operator delete(void* p) noexcept { heap::release(p); }
void operator delete[](void* p) noexcept { heap::release(p); }
void operator delete(void* p, size_t) noexcept { heap::release(p); }
void operator delete[](void* p, size_t) noexcept { heap::release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { heap::release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { heap::release(p); }
void* operator new(size_t n, std::align_val_t a) {
  if (void* p = heap::alloc_aligned(n ? n : 1, (size_t)a)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n, std::align_val_t a) { return operator new(n, a); }
void* operator new(size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return heap::alloc_aligned(n ? n : 1, (size_t)a);
}
void* operator new[](size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return heap::alloc_aligned(n ? n : 1, (size_t)a);
}
void operator delete(void* p, std::align_val_t a) noexcept { heap::release_aligned(p, (size_t)a); }
void operator delete[](void* p, std::align_val_t a) noexcept { heap::release_aligned(p, (size_t)a); }
void operator delete(void* p, size_t, std::align_val_t a) noexcept { heap::release_aligned(p, (size_t)a); }
void operator delete[](void* p, size_t, std::align_val_t a) noexcept { heap::release_aligned(p, (size_t)a); }
void operator delete(void* p, std::align_val_t a, const std::nothrow_t&) noexcept {
  heap::release_aligned(p, (size_t)a);
}
void operator delete[](void* p, std::align_val_t a, const std::nothrow_t&) noexcept {
  heap::release_aligned(p, (size_t)a);
}

namespace {

// Meshes left out of the "manifold" connectivity median: fins and necklace8 have non-manifold
// edges/vertices, mobius is non-orientable.
const std::vector<std::string> kNotManifold = {"fins", "necklace8", "mobius"};

// Each timing sample is a batch of runs lasting at least this long (tiny meshes decode in
// microseconds); the reported time is the median sample divided by the batch size.
constexpr double kMinSampleMs = 0.5;

#ifdef STRATA_BENCH_LOCAL_OFF
// Temporary stand-in for strata::load_mesh while encoder/src/mesh_io.cpp is not in the tree:
// ASCII OFF only, polygons fan-triangulated, '#' comments skipped.
strata::Mesh load_off(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<std::string> lines;  // non-empty lines, comments removed
  std::string line;
  while (std::getline(in, line)) {
    auto h = line.find('#');
    if (h != std::string::npos) line.erase(h);
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  }
  size_t li = 0;
  auto next = [&](const char* what) -> std::istringstream {
    if (li >= lines.size()) throw std::runtime_error(path + ": missing " + what);
    return std::istringstream(lines[li++]);
  };
  std::string magic;
  next("header") >> magic;  // OFF, COFF, NOFF, ...: extra per-vertex values are ignored
  if (magic.size() < 3 || magic.compare(magic.size() - 3, 3, "OFF") != 0)
    throw std::runtime_error(path + ": not an OFF file");
  size_t nv = 0, nf = 0;
  if (!(next("counts") >> nv >> nf)) throw std::runtime_error(path + ": bad OFF counts");
  strata::Mesh m;
  m.positions.resize(3 * nv);
  for (size_t i = 0; i < nv; ++i) {
    auto ls = next("vertex");
    if (!(ls >> m.positions[3 * i] >> m.positions[3 * i + 1] >> m.positions[3 * i + 2]))
      throw std::runtime_error(path + ": vertex " + std::to_string(i));
  }
  for (size_t f = 0; f < nf; ++f) {
    auto ls = next("face");
    size_t k = 0;
    if (!(ls >> k) || k < 3) throw std::runtime_error(path + ": face " + std::to_string(f));
    std::vector<uint32_t> v(k);
    for (auto& x : v)
      if (!(ls >> x) || x >= nv) throw std::runtime_error(path + ": face " + std::to_string(f));
    for (size_t j = 1; j + 1 < k; ++j) m.triangles.insert(m.triangles.end(), {v[0], v[(uint32_t)j], v[j + 1]});
  }
  return m;
}
#endif

strata::Mesh load(const std::string& path) {
#ifdef STRATA_BENCH_LOCAL_OFF
  return load_off(path);
#else
  return strata::load_mesh(path);
#endif
}

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double geomean(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double s = 0;
  for (double x : v) s += std::log(x);
  return std::exp(s / (double)v.size());
}

// Median over `samples` samples of the time of one fn() call, in ms. One untimed warm-up run
// sizes the batches (see kMinSampleMs).
double time_ms(int samples, const std::function<void()>& fn) {
  auto t0 = Clock::now();
  fn();
  double once = std::max(ms_since(t0), 1e-6);
  int batch = (int)std::min(100000.0, std::max(1.0, std::ceil(kMinSampleMs / once)));
  std::vector<double> s;
  for (int r = 0; r < samples; ++r) {
    auto t = Clock::now();
    for (int b = 0; b < batch; ++b) fn();
    s.push_back(ms_since(t) / batch);
  }
  return median(s);
}

struct DracoResult {
  int speed = 0;
  bool ok = false;
  std::string error;
  size_t bytes = 0;
  int method = -1;  // byte 8 of the Draco header: 0 sequential, 1 edgebreaker
  double enc_ms = NAN, dec_ms = NAN;
  size_t vertices_out = 0, faces_out = 0;
  int64_t peak_heap = -1;
};

struct Row {
  std::string name;
  std::string error;  // non-empty: Strata failed on this mesh
  size_t in_vertices = 0, in_triangles = 0;
  strata::EncodeStats st;
  double enc_ms = NAN, dec_ms = NAN;
  uint64_t workspace = 0;
  size_t output_bytes = 0;       // caller buffers: positions + 32-bit indices
  int64_t strata_dec_heap = -1;  // heap allocated during a Strata decode (should be 0)
  bool tris_exact = false, pos_exact = false;
  double max_err_steps = NAN;  // worst |decoded - input| per coordinate, in quantization steps
  std::vector<DracoResult> draco;

  bool exact() const { return tris_exact && pos_exact; }
  double bpt(size_t bytes) const { return 8.0 * (double)bytes / (double)st.triangles; }
};

using Tri = std::array<uint32_t, 3>;
Tri canon(uint32_t a, uint32_t b, uint32_t c) {
  if (b < a && b < c) return {b, c, a};
  if (c < a && c < b) return {c, a, b};
  return {a, b, c};
}

// The mesh Strata codes (triangles with a repeated index and unreferenced vertices dropped),
// as a Draco mesh with positions only, one point per vertex.
std::unique_ptr<draco::Mesh> to_draco(const strata::Mesh& m) {
  const size_t V = m.vertex_count(), T = m.triangle_count();
  std::vector<uint32_t> remap(V, UINT32_MAX), kept;
  std::vector<uint32_t> tris;
  for (size_t t = 0; t < T; ++t) {
    uint32_t a = m.triangles[3 * t], b = m.triangles[3 * t + 1], c = m.triangles[3 * t + 2];
    if (a == b || b == c || a == c) continue;
    tris.insert(tris.end(), {a, b, c});
    remap[a] = remap[b] = remap[c] = 0;
  }
  for (size_t i = 0; i < V; ++i)  // input vertex order, as Strata compacts
    if (remap[i] != UINT32_MAX) {
      remap[i] = (uint32_t)kept.size();
      kept.push_back((uint32_t)i);
    }
  for (auto& x : tris) x = remap[x];
  auto dm = std::make_unique<draco::Mesh>();
  dm->set_num_points((uint32_t)kept.size());
  draco::GeometryAttribute ga;
  ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, sizeof(float) * 3, 0);
  int att = dm->AddAttribute(ga, true, (uint32_t)kept.size());
  draco::PointAttribute* pa = dm->attribute(att);
  for (size_t i = 0; i < kept.size(); ++i)
    pa->SetAttributeValue(draco::AttributeValueIndex((uint32_t)i), &m.positions[3 * (size_t)kept[i]]);
  dm->SetNumFaces(tris.size() / 3);
  for (size_t t = 0; t < tris.size() / 3; ++t) {
    draco::Mesh::Face f;
    for (int j = 0; j < 3; ++j) f[j] = draco::PointIndex(tris[3 * t + j]);
    dm->SetFace(draco::FaceIndex((uint32_t)t), f);
  }
  return dm;
}

DracoResult run_draco(const draco::Mesh& dm, int bits, int speed, int repeat, int enc_repeat) {
  DracoResult r;
  r.speed = speed;
  draco::Encoder enc;
  enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, bits);
  enc.SetSpeedOptions(speed, speed);
  draco::EncoderBuffer buf;
  std::string err;
  auto encode_once = [&] {
    buf.Clear();
    draco::Status s = enc.EncodeMeshToBuffer(dm, &buf);
    if (!s.ok()) err = s.error_msg_string();
  };
  r.enc_ms = time_ms(enc_repeat, encode_once);
  if (!err.empty()) {
    r.error = "Draco encode: " + err;
    return r;
  }
  r.bytes = buf.size();
  if (buf.size() > 8) r.method = (unsigned char)buf.data()[8];

  std::unique_ptr<draco::Mesh> out;
  auto decode_once = [&] {
    draco::DecoderBuffer in;
    in.Init(buf.data(), buf.size());
    draco::Decoder dec;
    auto so = dec.DecodeMeshFromBuffer(&in);
    if (!so.ok()) {
      err = so.status().error_msg_string();
      out.reset();
    } else {
      out = std::move(so).value();
    }
  };
  // Peak heap of one decode, output mesh included (it is what DecodeMeshFromBuffer returns).
  r.peak_heap = heap::peak_during([&] {
    decode_once();
    out.reset();  // freeing cannot raise the peak
  });
  r.dec_ms = time_ms(repeat, [&] {
    out.reset();
    decode_once();
  });
  if (!out) {
    r.error = "Draco decode: " + err;
    return r;
  }
  r.vertices_out = out->num_points();
  r.faces_out = out->num_faces();
  r.ok = true;
  return r;
}

Row run_mesh(const std::string& path, int bits, int repeat, int enc_repeat, const std::vector<int>& speeds) {
  Row row;
  row.name = std::filesystem::path(path).stem().string();
  strata::Mesh mesh;
  try {
    mesh = load(path);
  } catch (const std::exception& e) {
    row.error = std::string("load: ") + e.what();
    return row;
  }
  row.in_vertices = mesh.vertex_count();
  row.in_triangles = mesh.triangle_count();

  // ---- Strata encode
  strata::EncodeOptions opt;
  opt.position_bits = bits;
  opt.verify = false;  // timed like Draco's encoder; the round trip is checked below
  std::vector<uint8_t> stream;
  try {
    row.enc_ms = time_ms(enc_repeat, [&] { stream = strata::encode(mesh, opt, &row.st); });
  } catch (const std::exception& e) {
    row.error = std::string("encode: ") + e.what();
    return row;
  }

  // ---- Strata decode into preallocated caller buffers
  strata_header h;
  size_t need = 0, ws_size = 0;
  strata_status s = strata_peek_header(stream.data(), stream.size(), &h, &need);
  if (s == STRATA_OK) s = strata_workspace_size(&h, &ws_size);
  if (s != STRATA_OK) {
    row.error = std::string("header: ") + strata_status_name(s);
    return row;
  }
  row.workspace = ws_size;
  std::unique_ptr<void, decltype(&std::free)> ws(
      std::aligned_alloc(STRATA_WORKSPACE_ALIGN, std::max<size_t>(16, (ws_size + 15) & ~(size_t)15)), &std::free);
  std::vector<float> pos(3 * (size_t)h.vertex_count);
  std::vector<uint32_t> idx(3 * (size_t)h.triangle_count);
  row.output_bytes = pos.size() * sizeof(float) + idx.size() * sizeof(uint32_t);
  strata_mesh_view view{};
  auto decode_once = [&] {
    view = strata_mesh_view{};
    view.positions = pos.data();
    view.vertex_capacity = h.vertex_count;
    view.indices = idx.data();
    view.index_size = 4;
    view.triangle_capacity = h.triangle_count;
    s = strata_decode(stream.data(), stream.size(), ws.get(), ws_size, &view);
  };
  row.strata_dec_heap = heap::peak_during(decode_once);
  if (s != STRATA_OK) {
    row.error = std::string("decode: ") + strata_status_name(s);
    return row;
  }
  row.dec_ms = time_ms(repeat, decode_once);

  // ---- Exactness: oriented triangles (as a multiset) through new_index, and positions
  // within half a quantization step of the input.
  {
    std::vector<Tri> want, got;
    const auto& ni = row.st.new_index;
    bool mapped = ni.size() == row.in_vertices;
    for (size_t t = 0; mapped && t < row.in_triangles; ++t) {
      uint32_t a = mesh.triangles[3 * t], b = mesh.triangles[3 * t + 1], c = mesh.triangles[3 * t + 2];
      if (a == b || b == c || a == c) continue;
      if (ni[a] == UINT32_MAX || ni[b] == UINT32_MAX || ni[c] == UINT32_MAX) mapped = false;
      else want.push_back(canon(ni[a], ni[b], ni[c]));
    }
    for (uint32_t t = 0; t < view.triangle_count; ++t)
      got.push_back(canon(idx[3 * t], idx[3 * t + 1], idx[3 * t + 2]));
    std::sort(want.begin(), want.end());
    std::sort(got.begin(), got.end());
    row.tris_exact = mapped && want == got;

    double worst = 0;
    bool ok = mapped;
    const double step = h.position_step;
    for (size_t i = 0; mapped && i < row.in_vertices; ++i) {
      if (ni[i] == UINT32_MAX) continue;
      if (ni[i] >= view.vertex_count) { ok = false; break; }
      for (int k = 0; k < 3; ++k) {
        double d = std::fabs((double)pos[3 * (size_t)ni[i] + k] - (double)mesh.positions[3 * i + k]);
        worst = std::max(worst, step > 0 ? d / step : (d > 0 ? INFINITY : 0));
      }
    }
    row.max_err_steps = worst;
    // Half a step, plus float rounding of min + q * step.
    row.pos_exact = ok && worst <= 0.5 + 1e-3;
  }

  // ---- Draco on the same triangles
  std::unique_ptr<draco::Mesh> dm = to_draco(mesh);
  for (int sp : speeds) row.draco.push_back(run_draco(*dm, bits, sp, repeat, enc_repeat));
  return row;
}

std::string fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string method_name(int m) { return m == 0 ? "seq" : m == 1 ? "eb" : "?"; }

bool excluded(const std::string& name) {
  return std::find(kNotManifold.begin(), kNotManifold.end(), name) != kNotManifold.end();
}

std::string markdown(const std::vector<Row>& rows, int bits, int repeat, int enc_repeat,
                     const std::vector<int>& speeds, const std::string& dir) {
  std::ostringstream o;
  o << "# Strata vs Draco\n\n";
  o << "Corpus `" << dir << "`, " << rows.size() << " meshes, " << bits
    << "-bit positions (Draco: positions only, same bits). Decode times: median of " << repeat
    << " samples; encode times: median of " << enc_repeat
    << " (Strata encoder with verify off). Sizes: bits per triangle of the stream holding the coded "
       "triangles. Draco method: eb = edgebreaker, seq = sequential (Draco picks sequential "
       "connectivity at speed 10). Decode time ratio > 1: Strata decodes faster.\n\n";

  o << "## Strata\n\n";
  o << "| mesh | triangles | conn b/t | geom b/t | total b/t | bytes | enc ms | dec ms | dec Mtri/s | "
       "workspace B | ws B/t | ws+out B/t | round trip |\n";
  o << "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|---|\n";
  for (const Row& r : rows) {
    if (!r.error.empty()) {
      o << "| " << r.name << " | " << r.in_triangles << " | FAILED: " << r.error << " ||||||||||\n";
      continue;
    }
    const double T = (double)r.st.triangles;
    o << "| " << r.name << " | " << r.st.triangles << " | " << fmt("%.2f", r.bpt(r.st.connectivity_bytes))
      << " | " << fmt("%.2f", r.bpt(r.st.geometry_bytes)) << " | " << fmt("%.2f", r.bpt(r.st.total_bytes))
      << " | " << r.st.total_bytes << " | " << fmt("%.2f", r.enc_ms) << " | " << fmt("%.3f", r.dec_ms)
      << " | " << fmt("%.1f", T / (r.dec_ms * 1e3)) << " | " << r.workspace << " | "
      << fmt("%.1f", (double)r.workspace / T) << " | "
      << fmt("%.1f", (double)(r.workspace + r.output_bytes) / T) << " | "
      << (r.exact() ? "exact" : std::string("**NOT exact**") + (r.tris_exact ? "" : " (triangles)") +
                                    (r.pos_exact ? "" : " (positions, " + fmt("%.3g", r.max_err_steps) + " steps)"))
      << " |\n";
  }

  for (size_t d = 0; d < speeds.size(); ++d) {
    o << "\n## Draco, speed " << speeds[d] << " (encode and decode)\n\n";
    o << "| mesh | method | bytes | b/t | enc ms | dec ms | dec Mtri/s | vertices in → out | faces out | "
         "peak heap B | heap B/t | Strata/Draco size | Draco/Strata dec time |\n";
    o << "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
    for (const Row& r : rows) {
      if (!r.error.empty() || d >= r.draco.size()) {
        o << "| " << r.name << " | - ||||||||||||\n";
        continue;
      }
      const DracoResult& x = r.draco[d];
      if (!x.ok) {
        o << "| " << r.name << " | FAILED: " << x.error << " |||||||||||\n";
        continue;
      }
      const double T = (double)r.st.triangles;
      o << "| " << r.name << " | " << method_name(x.method) << " | " << x.bytes << " | "
        << fmt("%.2f", r.bpt(x.bytes)) << " | " << fmt("%.2f", x.enc_ms) << " | " << fmt("%.3f", x.dec_ms)
        << " | " << fmt("%.1f", T / (x.dec_ms * 1e3)) << " | " << r.st.vertices << " → " << x.vertices_out
        << (x.vertices_out != r.st.vertices ? " (split)" : "") << " | " << x.faces_out
        << (x.faces_out != r.st.triangles ? " (!)" : "") << " | " << x.peak_heap << " | "
        << fmt("%.1f", (double)x.peak_heap / T) << " | " << fmt("%.3f", (double)r.st.total_bytes / x.bytes)
        << " | " << fmt("%.2f", x.dec_ms / r.dec_ms) << " |\n";
    }
  }

  // ---- Summary
  std::vector<double> conn_manifold, s_total;
  for (const Row& r : rows) {
    if (!r.error.empty()) continue;
    s_total.push_back(r.bpt(r.st.total_bytes));
    if (!excluded(r.name)) conn_manifold.push_back(r.bpt(r.st.connectivity_bytes));
  }
  std::string excl;
  for (const auto& n : kNotManifold) excl += (excl.empty() ? "" : ", ") + n;
  o << "\n## Summary\n\n";
  o << "| | value |\n|---|--:|\n";
  o << "| Strata connectivity b/t, median over manifold meshes (" << conn_manifold.size()
    << "; excluded: " << excl << ") | " << fmt("%.2f", median(conn_manifold)) << " |\n";
  o << "| Strata total b/t, geometric mean (" << s_total.size() << " meshes) | " << fmt("%.2f", geomean(s_total))
    << " |\n";
  size_t exact = 0, ok = 0;
  for (const Row& r : rows)
    if (r.error.empty()) ++ok, exact += r.exact();
  o << "| Strata exact round trips | " << exact << " / " << ok << " (of " << rows.size() << " meshes) |\n";
  for (size_t d = 0; d < speeds.size(); ++d) {
    std::vector<double> dt, ratio, speed_ratio, s_sub;
    for (const Row& r : rows) {
      if (!r.error.empty() || d >= r.draco.size() || !r.draco[d].ok) continue;
      const DracoResult& x = r.draco[d];
      s_sub.push_back(r.bpt(r.st.total_bytes));
      dt.push_back(r.bpt(x.bytes));
      ratio.push_back((double)r.st.total_bytes / x.bytes);
      speed_ratio.push_back(x.dec_ms / r.dec_ms);
    }
    std::string tag = "Draco speed " + std::to_string(speeds[d]);
    o << "| " << tag << ": total b/t, geometric mean (" << dt.size() << " meshes) | " << fmt("%.2f", geomean(dt))
      << " |\n";
    if (s_sub.size() != s_total.size())
      o << "| Strata total b/t, geometric mean over the same " << s_sub.size() << " meshes | "
        << fmt("%.2f", geomean(s_sub)) << " |\n";
    o << "| " << tag << ": Strata/Draco size, geometric mean | " << fmt("%.3f", geomean(ratio)) << " |\n";
    o << "| " << tag << ": Draco/Strata decode time, median | " << fmt("%.2f", median(speed_ratio)) << " |\n";
  }
  return o.str();
}

std::string csv_field(std::string s) {
  std::replace(s.begin(), s.end(), ',', ';');
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

std::string csv(const std::vector<Row>& rows, const std::vector<int>& speeds) {
  std::ostringstream o;
  o << "mesh,error,input_vertices,input_triangles,vertices,triangles,strata_bytes,connectivity_bytes,"
       "geometry_bytes,connectivity_bpt,geometry_bpt,total_bpt,encode_ms,decode_ms,decode_mtris,"
       "workspace_bytes,workspace_bpt,output_bytes,decode_heap_bytes,triangles_exact,positions_exact,"
       "max_error_steps,manifold_set";
  for (int sp : speeds) {
    std::string p = ",draco_s" + std::to_string(sp) + "_";
    for (const char* c : {"error", "method", "bytes", "bpt", "encode_ms", "decode_ms", "decode_mtris", "vertices_out",
                          "faces_out", "peak_heap_bytes", "size_ratio", "decode_time_ratio"})
      o << p << c;
  }
  o << "\n";
  for (const Row& r : rows) {
    const double T = (double)r.st.triangles;
    o << csv_field(r.name) << "," << csv_field(r.error) << "," << r.in_vertices << "," << r.in_triangles;
    if (r.error.empty()) {
      o << "," << r.st.vertices << "," << r.st.triangles << "," << r.st.total_bytes << "," << r.st.connectivity_bytes
        << "," << r.st.geometry_bytes << "," << fmt("%.4f", r.bpt(r.st.connectivity_bytes)) << ","
        << fmt("%.4f", r.bpt(r.st.geometry_bytes)) << "," << fmt("%.4f", r.bpt(r.st.total_bytes)) << ","
        << fmt("%.4f", r.enc_ms) << "," << fmt("%.5f", r.dec_ms) << "," << fmt("%.3f", T / (r.dec_ms * 1e3)) << ","
        << r.workspace << "," << fmt("%.3f", r.workspace / T) << "," << r.output_bytes << "," << r.strata_dec_heap
        << "," << r.tris_exact << "," << r.pos_exact << "," << fmt("%.4f", r.max_err_steps) << ","
        << !excluded(r.name);
    } else {
      o << std::string(19, ',');
    }
    for (size_t d = 0; d < speeds.size(); ++d) {
      if (!r.error.empty() || d >= r.draco.size()) {
        o << std::string(12, ',');
        continue;
      }
      const DracoResult& x = r.draco[d];
      o << "," << csv_field(x.error) << "," << method_name(x.method);
      if (x.ok)
        o << "," << x.bytes << "," << fmt("%.4f", r.bpt(x.bytes)) << "," << fmt("%.4f", x.enc_ms) << ","
          << fmt("%.5f", x.dec_ms) << "," << fmt("%.3f", T / (x.dec_ms * 1e3)) << "," << x.vertices_out << ","
          << x.faces_out << "," << x.peak_heap << "," << fmt("%.4f", (double)r.st.total_bytes / x.bytes) << ","
          << fmt("%.4f", x.dec_ms / r.dec_ms);
      else
        o << std::string(10, ',');
    }
    o << "\n";
  }
  return o.str();
}

int usage() {
  std::cerr << "usage: strata_bench_corpus DIR [--bits N] [--repeat R] [--encode-repeat E]\n"
               "                           [--draco-speed S[,S...]] [--csv FILE] [--md FILE]\n"
               "  --bits N          position quantization bits, 8..16 (default 12), same for Draco\n"
               "  --repeat R        decode timing samples, median reported (default 15)\n"
               "  --encode-repeat E encode timing samples, median reported (default 3)\n"
               "  --draco-speed L   Draco speed settings (encode = decode speed), comma-separated;\n"
               "                    one table per speed (default 10,0: Draco's fastest setting,\n"
               "                    which uses sequential connectivity, and its smallest, edgebreaker)\n";
  return 2;
}

bool write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  return (bool)f;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir, csv_path, md_path;
  int bits = 12, repeat = 15, enc_repeat = 3;
  std::vector<int> speeds;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--bits" && (v = value())) bits = std::atoi(v);
    else if (a == "--repeat" && (v = value())) repeat = std::atoi(v);
    else if (a == "--encode-repeat" && (v = value())) enc_repeat = std::atoi(v);
    else if (a == "--csv" && (v = value())) csv_path = v;
    else if (a == "--md" && (v = value())) md_path = v;
    else if (a == "--draco-speed" && (v = value())) {
      std::stringstream ss(v);
      std::string item;
      while (std::getline(ss, item, ',')) {
        int sp = std::atoi(item.c_str());
        if (item.empty() || sp < 0 || sp > 10) return usage();
        speeds.push_back(sp);
      }
    } else if (!a.empty() && a[0] != '-' && dir.empty()) dir = a;
    else return usage();
  }
  if (dir.empty() || bits < 8 || bits > 16 || repeat < 1 || enc_repeat < 1) return usage();
  if (speeds.empty()) speeds = {10, 0};

  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return (char)std::tolower(c); });
    if (e.is_regular_file() && ext == ".off") files.push_back(e.path().string());
  }
  if (ec) {
    std::cerr << "strata_bench_corpus: " << dir << ": " << ec.message() << "\n";
    return 1;
  }
  if (files.empty()) {
    std::cerr << "strata_bench_corpus: no .off files in " << dir << "\n";
    return 1;
  }
  std::sort(files.begin(), files.end());
#ifdef STRATA_BENCH_LOCAL_OFF
  std::cerr << "strata_bench_corpus: note: using the bench's local OFF reader (no encoder/src/mesh_io.cpp)\n";
#endif

  std::vector<Row> rows;
  for (const auto& f : files) {
    std::cerr << "  " << std::filesystem::path(f).filename().string() << " ..." << std::flush;
    rows.push_back(run_mesh(f, bits, repeat, enc_repeat, speeds));
    std::cerr << (rows.back().error.empty() ? " done\n" : " FAILED: " + rows.back().error + "\n");
  }

  std::string md = markdown(rows, bits, repeat, enc_repeat, speeds, dir);
  std::cout << md;
  int rc = 0;
  if (!md_path.empty() && !write_file(md_path, md)) {
    std::cerr << "strata_bench_corpus: cannot write " << md_path << "\n";
    rc = 1;
  }
  if (!csv_path.empty() && !write_file(csv_path, csv(rows, speeds))) {
    std::cerr << "strata_bench_corpus: cannot write " << csv_path << "\n";
    rc = 1;
  }
  for (const Row& r : rows) {
    if (!r.error.empty() || !r.exact()) rc = rc ? rc : 3;
    if (r.strata_dec_heap > 0)
      std::cerr << "strata_bench_corpus: warning: " << r.name << ": Strata decode allocated " << r.strata_dec_heap
                << " heap bytes\n";
    for (const auto& d : r.draco)
      if (!d.ok) rc = rc ? rc : 3;
  }
  return rc;
}
