// strata_bench_corpus: compares Strata with Draco on a folder of .off meshes.
//
//   strata_bench_corpus DIR [--bits N] [--repeat R] [--encode-repeat E] [--draco-speed LIST]
//                           [--csv FILE] [--md FILE] [--rd-csv FILE] [--rd-samples N] [--no-rd]
//                           [--threads N]
//
// For every mesh, in the same process and run:
//   * Strata, twice: single-rate (EncodeOptions::progressive = false) and progressive (the
//     default). Encode (verify off, median of E), whole-stream decode into preallocated caller
//     buffers (median of R), workspace, and an exactness check of the round trip.
//   * Draco: positions only, quantized with the same bits, at each speed in LIST (encoding speed
//     = decoding speed); encode (median of E), DecodeMeshFromBuffer (median of R), vertex count
//     after the round trip, and the peak heap during one decode (counting operator new hook).
//   * Rate-distortion (unless --no-rd): every level K of the progressive stream decoded with
//     strata_decode_ex(max_level = K), and its symmetric sampled surface distance to the input
//     (RMS and max, relative to the input's bounding-box diagonal); the same for the full
//     single-rate and Draco decodes.
// Default speeds: 10 and 7 (the settings issue 8 names) and 0 (Draco's smallest streams, -cl 10
// of draco_encoder).
// Writes a Markdown report to stdout (and --md FILE), one CSV row per mesh to --csv FILE and one
// row per level to --rd-csv FILE.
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
#include <thread>
#include <vector>

#include "draco/compression/decode.h"
#include "draco/compression/encode.h"
#include "draco/core/decoder_buffer.h"
#include "draco/core/encoder_buffer.h"
#include "draco/mesh/mesh.h"
#include "strata/decoder.h"
#include "strata/encoder.hpp"
#include "strata/mesh.hpp"
#include "surface_distance.hpp"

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
// GCC's -Warray-bounds sees the header read below inlined into a container's destructor and
// takes it for an out-of-bounds access of the container's own array.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
void release(void* p) {
  if (!p) return;
  char* raw = static_cast<char*>(p) - kHeader;
  note_free(*reinterpret_cast<size_t*>(raw));
  std::free(raw);
}
#pragma GCC diagnostic pop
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
// Closed organic meshes: the progressive base-size target (median base share <= 10 %).
const std::vector<std::string> kOrganic = {"bunny00", "man", "diplodocus", "camel", "elephant"};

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

// The geometric error (Soup, Bvh, sample_surface, distortion) is in surface_distance.hpp.
using namespace surface_distance;

// ---------------------------------------------------------------------------------------

struct DracoResult {
  int speed = 0;
  bool ok = false;
  std::string error;
  size_t bytes = 0;
  int method = -1;  // byte 8 of the Draco header: 0 sequential, 1 edgebreaker
  double enc_ms = NAN, dec_ms = NAN;
  size_t vertices_out = 0, faces_out = 0;
  int64_t peak_heap = -1;
  Soup decoded;  // kept for the distortion (only with R-D on)
  Distortion dist;
};

struct LevelRD {
  uint32_t level = 0;
  size_t vertices = 0, triangles = 0, bytes = 0;
  Distortion dist;
};

// One Strata encoding of a mesh (single-rate or progressive) and its measurements.
struct StrataRun {
  bool progressive = false;
  bool preserve = false;  // progressive with --preserve-topology (no contraction phase)
  bool zstd = false;      // the zstd entropy profile (EncodeOptions::Entropy::zstd)
  std::string error;  // non-empty: this encoding failed
  strata::EncodeStats st;
  double enc_ms = NAN, dec_ms = NAN;
  uint64_t workspace = 0;
  size_t output_bytes = 0;       // caller buffers: positions + 32-bit indices
  int64_t dec_heap = -1;         // heap allocated during a decode (should be 0)
  bool tris_exact = false, pos_exact = false;
  double max_err_steps = NAN;    // worst |decoded - input| per coordinate, in quantization steps
  uint32_t level_count = 0;      // from the stream header
  double step = NAN;             // quantization step
  std::vector<uint8_t> stream;   // kept until the R-D pass is done
  Soup decoded;                  // full decode, kept for the single-rate distortion
  Distortion dist;               // full decode vs input
  std::vector<LevelRD> rd;       // progressive: every level
  std::vector<std::string> warnings;

  bool ok() const { return error.empty(); }
  bool exact() const { return tris_exact && pos_exact; }
};

struct Row {
  std::string name;
  std::string error;  // non-empty: the mesh could not be loaded
  size_t in_vertices = 0, in_triangles = 0;
  size_t triangles = 0;  // coded triangles (no repeated index): the b/t divisor
  StrataRun single, prog, tp;  // single-rate, progressive (default: contraction), --preserve-topology
  StrataRun single_z, prog_z;  // the first two in the zstd profile (builds with zstd)
  std::vector<DracoResult> draco;
  double diagonal = NAN;

  double bpt(size_t bytes) const { return 8.0 * (double)bytes / (double)triangles; }
  const DracoResult* draco_at(size_t d) const {
    return error.empty() && d < draco.size() && draco[d].ok ? &draco[d] : nullptr;
  }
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

DracoResult run_draco(const draco::Mesh& dm, int bits, int speed, int repeat, int enc_repeat, bool keep) {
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
  if (keep) {
    const draco::PointAttribute* pa = out->GetNamedAttribute(draco::GeometryAttribute::POSITION);
    if (pa) {
      r.decoded.pos.resize(3 * (size_t)out->num_points());
      for (uint32_t p = 0; p < out->num_points(); ++p)
        pa->GetMappedValue(draco::PointIndex(p), &r.decoded.pos[3 * (size_t)p]);
      r.decoded.tri.resize(3 * (size_t)out->num_faces());
      for (uint32_t f = 0; f < out->num_faces(); ++f) {
        const auto& face = out->face(draco::FaceIndex(f));
        for (int j = 0; j < 3; ++j) r.decoded.tri[3 * (size_t)f + j] = face[j].value();
      }
    }
  }
  r.ok = true;
  return r;
}

// Oriented triangles (as a multiset) through new_index, and positions within half a
// quantization step of the input.
void check_exact(const strata::Mesh& mesh, StrataRun& run, const float* pos, const uint32_t* idx,
                 const strata_mesh_view& view) {
  std::vector<Tri> want, got;
  const auto& ni = run.st.new_index;
  const size_t V = mesh.vertex_count(), T = mesh.triangle_count();
  bool mapped = ni.size() == V;
  for (size_t t = 0; mapped && t < T; ++t) {
    uint32_t a = mesh.triangles[3 * t], b = mesh.triangles[3 * t + 1], c = mesh.triangles[3 * t + 2];
    if (a == b || b == c || a == c) continue;
    if (ni[a] == UINT32_MAX || ni[b] == UINT32_MAX || ni[c] == UINT32_MAX) mapped = false;
    else want.push_back(canon(ni[a], ni[b], ni[c]));
  }
  for (uint32_t t = 0; t < view.triangle_count; ++t) got.push_back(canon(idx[3 * t], idx[3 * t + 1], idx[3 * t + 2]));
  std::sort(want.begin(), want.end());
  std::sort(got.begin(), got.end());
  run.tris_exact = mapped && want == got;

  double worst = 0;
  bool ok = mapped;
  const double step = run.step;
  for (size_t i = 0; mapped && i < V; ++i) {
    if (ni[i] == UINT32_MAX) continue;
    if (ni[i] >= view.vertex_count) {
      ok = false;
      break;
    }
    for (int k = 0; k < 3; ++k) {
      double d = std::fabs((double)pos[3 * (size_t)ni[i] + k] - (double)mesh.positions[3 * i + k]);
      worst = std::max(worst, step > 0 ? d / step : (d > 0 ? INFINITY : 0));
    }
  }
  run.max_err_steps = worst;
  // Half a step, plus float rounding of min + q * step.
  run.pos_exact = ok && worst <= 0.5 + 1e-3;
}

using AlignedBuf = std::unique_ptr<void, decltype(&std::free)>;
AlignedBuf workspace_alloc(size_t bytes) {
  return AlignedBuf(std::aligned_alloc(STRATA_WORKSPACE_ALIGN, std::max<size_t>(16, (bytes + 15) & ~(size_t)15)),
                    &std::free);
}

// Encode, decode (timed), exactness. Keeps the stream (and with `keep` the decoded mesh).
void run_strata(const strata::Mesh& mesh, StrataRun& run, int bits, int repeat, int enc_repeat, bool keep) {
  strata::EncodeOptions opt;
  opt.position_bits = bits;
  opt.verify = false;  // timed like Draco's encoder; the round trip is checked below
  opt.progressive = run.progressive;
  opt.preserve_topology = run.preserve;
  if (run.zstd) opt.entropy = strata::EncodeOptions::Entropy::zstd;
  try {
    run.enc_ms = time_ms(enc_repeat, [&] { run.stream = strata::encode(mesh, opt, &run.st); });
  } catch (const std::exception& e) {
    run.error = std::string("encode: ") + e.what();
    return;
  }
  const std::vector<uint8_t>& stream = run.stream;

  strata_header h;
  size_t need = 0, ws_size = 0;
  strata_status s = strata_peek_header(stream.data(), stream.size(), &h, &need);
  if (s == STRATA_OK) s = strata_workspace_size(&h, &ws_size);
  if (s != STRATA_OK) {
    run.error = std::string("header: ") + strata_status_name(s);
    return;
  }
  run.workspace = ws_size;
  run.level_count = h.level_count;
  run.step = h.position_step;
  AlignedBuf ws = workspace_alloc(ws_size);
  std::vector<float> pos(3 * (size_t)h.vertex_count);
  std::vector<uint32_t> idx(3 * (size_t)h.triangle_count);
  run.output_bytes = pos.size() * sizeof(float) + idx.size() * sizeof(uint32_t);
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
  run.dec_heap = heap::peak_during(decode_once);
  if (s != STRATA_OK) {
    run.error = std::string("decode: ") + strata_status_name(s);
    return;
  }
  run.dec_ms = time_ms(repeat, decode_once);
  check_exact(mesh, run, pos.data(), idx.data(), view);
  if (keep) {
    pos.resize(3 * (size_t)view.vertex_count);
    idx.resize(3 * (size_t)view.triangle_count);
    run.decoded.pos = std::move(pos);
    run.decoded.tri = std::move(idx);
  }
}

// Every level of the progressive stream, decoded with strata_decode_ex(max_level = K), and its
// distortion against the input.
void run_levels(StrataRun& run, const Reference& ref, size_t samples, int threads) {
  const std::vector<uint8_t>& stream = run.stream;
  strata_header h;
  size_t need = 0, ws_size = 0;
  if (strata_peek_header(stream.data(), stream.size(), &h, &need) != STRATA_OK ||
      strata_workspace_size(&h, &ws_size) != STRATA_OK)
    return;
  std::vector<strata_level_info> info(h.level_count);
  uint32_t complete = 0;
  if (strata_stream_levels(stream.data(), stream.size(), info.data(), h.level_count, &complete) != STRATA_OK ||
      complete != h.level_count)
    run.warnings.push_back("strata_stream_levels: " + std::to_string(complete) + " of " +
                           std::to_string(h.level_count) + " levels");
  AlignedBuf ws = workspace_alloc(ws_size);
  Soup lvl;
  for (uint32_t k = 0; k < h.level_count; ++k) {
    strata_decode_options o{k, 0};
    strata_decode_result res{};
    strata_mesh_view view{};
    strata_status s = STRATA_E_OUTPUT;
    uint32_t vcap = (uint32_t)(lvl.pos.size() / 3), tcap = (uint32_t)(lvl.tri.size() / 3);
    for (int attempt = 0; attempt < 3 && s == STRATA_E_OUTPUT; ++attempt) {
      if (attempt) {  // E_OUTPUT: the view holds the counts the level needs
        vcap = std::max(vcap, view.vertex_count);
        tcap = std::max(tcap, view.triangle_count);
      } else {
        vcap = std::max(vcap, h.vertex_count);
        tcap = std::max(tcap, h.triangle_count);
      }
      lvl.pos.resize(3 * (size_t)vcap);
      lvl.tri.resize(3 * (size_t)tcap);
      view = strata_mesh_view{};
      view.positions = lvl.pos.data();
      view.vertex_capacity = vcap;
      view.indices = lvl.tri.data();
      view.index_size = 4;
      view.triangle_capacity = tcap;
      s = strata_decode_ex(stream.data(), stream.size(), ws.get(), ws_size, &o, &view, nullptr, &res);
    }
    if (s != STRATA_OK) {
      run.warnings.push_back("level " + std::to_string(k) + ": strata_decode_ex: " + strata_status_name(s));
      continue;
    }
    LevelRD r;
    r.level = res.level;
    r.vertices = view.vertex_count;
    r.triangles = view.triangle_count;
    r.bytes = (size_t)res.bytes_used;
    if (res.level != k) run.warnings.push_back("level " + std::to_string(k) + ": decoder gave level " + std::to_string(res.level));
    if (k < run.st.levels.size()) {
      const auto& ls = run.st.levels[k];
      if (ls.triangles != r.triangles || ls.vertices != r.vertices || (ls.bytes && ls.bytes != r.bytes))
        run.warnings.push_back("level " + std::to_string(k) + ": decoded " + std::to_string(r.vertices) + " v / " +
                               std::to_string(r.triangles) + " t / " + std::to_string(r.bytes) +
                               " B, EncodeStats says " + std::to_string(ls.vertices) + " / " +
                               std::to_string(ls.triangles) + " / " + std::to_string(ls.bytes));
    }
    if (k < complete && info[k].end_offset != r.bytes)
      run.warnings.push_back("level " + std::to_string(k) + ": bytes_used " + std::to_string(r.bytes) +
                             ", strata_stream_levels end_offset " + std::to_string(info[k].end_offset));
    Soup cut;
    cut.pos.assign(lvl.pos.begin(), lvl.pos.begin() + 3 * (size_t)view.vertex_count);
    cut.tri.assign(lvl.tri.begin(), lvl.tri.begin() + 3 * (size_t)view.triangle_count);
    r.dist = distortion(ref, cut, samples, threads);
    run.rd.push_back(r);
  }
}

struct Config {
  int bits = 12, repeat = 15, enc_repeat = 3;
  std::vector<int> speeds;
  bool rd = true;
  size_t rd_samples = 20000;
  int threads = 1;
};

Row run_mesh(const std::string& path, const Config& cfg) {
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
  Soup input;  // the coded triangles
  input.pos = mesh.positions;
  for (size_t t = 0; t < row.in_triangles; ++t) {
    uint32_t a = mesh.triangles[3 * t], b = mesh.triangles[3 * t + 1], c = mesh.triangles[3 * t + 2];
    if (a == b || b == c || a == c) continue;
    input.tri.insert(input.tri.end(), {a, b, c});
  }
  row.triangles = input.triangles();

  row.single.progressive = false;
  row.prog.progressive = true;
  row.tp.progressive = true;
  row.tp.preserve = true;
  run_strata(mesh, row.single, cfg.bits, cfg.repeat, cfg.enc_repeat, cfg.rd);
  run_strata(mesh, row.prog, cfg.bits, cfg.repeat, cfg.enc_repeat, false);
  run_strata(mesh, row.tp, cfg.bits, cfg.repeat, cfg.enc_repeat, false);
  if (strata::encoder_has_zstd()) {
    row.single_z.zstd = row.prog_z.zstd = row.prog_z.progressive = true;
    run_strata(mesh, row.single_z, cfg.bits, cfg.repeat, cfg.enc_repeat, false);
    run_strata(mesh, row.prog_z, cfg.bits, cfg.repeat, cfg.enc_repeat, false);
  }

  std::unique_ptr<draco::Mesh> dm = to_draco(mesh);
  for (int sp : cfg.speeds) row.draco.push_back(run_draco(*dm, cfg.bits, sp, cfg.repeat, cfg.enc_repeat, cfg.rd));
  dm.reset();

  if (cfg.rd && row.triangles) {
    Reference ref = make_reference(input, cfg.rd_samples);
    row.diagonal = ref.diagonal;
    if (row.single.ok()) row.single.dist = distortion(ref, row.single.decoded, cfg.rd_samples, cfg.threads);
    for (auto& d : row.draco)
      if (d.ok) d.dist = distortion(ref, d.decoded, cfg.rd_samples, cfg.threads);
    if (row.prog.ok()) {
      run_levels(row.prog, ref, cfg.rd_samples, cfg.threads);
      if (!row.prog.rd.empty() && row.prog.rd.back().level + 1 == row.prog.level_count)
        row.prog.dist = row.prog.rd.back().dist;
    }
  }
  for (StrataRun* r : {&row.single, &row.prog, &row.tp, &row.single_z, &row.prog_z}) {
    r->stream = {};
    r->decoded = {};
    r->st.new_index = {};
  }
  for (auto& d : row.draco) d.decoded = {};
  return row;
}

// ---------------------------------------------------------------------------------------
// Reports

std::string fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string method_name(int m) { return m == 0 ? "seq" : m == 1 ? "eb" : "?"; }

bool in_list(const std::vector<std::string>& list, const std::string& name) {
  return std::find(list.begin(), list.end(), name) != list.end();
}
bool excluded(const std::string& name) { return in_list(kNotManifold, name); }

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// Connectivity cost of the intra-layer rounds per vertex they bring back (the paper: about
// 4.5), and of the inter-layer rounds against the paper's n0 + n1 + n2 bits. NAN when absent.
double intra_bits_per_vertex(const StrataRun& r) {
  double bits = 0;
  size_t n = 0;
  for (const auto& l : r.st.levels) { bits += l.intra_bits; n += l.intra_removed; }
  return n ? bits / (double)n : NAN;
}
double inter_bound_ratio(const StrataRun& r) {
  double bits = 0;
  size_t bound = 0;
  for (const auto& l : r.st.levels) { bits += l.inter_bits; bound += l.paper_bound_bits; }
  return bound ? bits / (double)bound : NAN;
}

double share_pct(const Row& r, size_t tris) { return 100.0 * (double)tris / (double)r.triangles; }
// The coarsest level with the input's topology (the contraction levels after it keep it).
size_t topology_tris(const StrataRun& s) { return s.st.levels.empty() ? 0 : s.st.levels[s.st.topology_level].triangles; }
size_t first_level_bytes(const StrataRun& s) { return s.st.levels.empty() ? 0 : s.st.levels[0].bytes; }
double contraction_conn_bits(const StrataRun& s) {
  return s.st.contractions ? s.st.contraction_bits / (double)s.st.contractions : NAN;
}
double contraction_paper_ratio(const StrataRun& s) {
  return s.st.contraction_paper_bits > 0 ? s.st.contraction_bits / s.st.contraction_paper_bits : NAN;
}
double contraction_geom_bits(const StrataRun& s) {
  return s.st.contractions ? 8.0 * (double)s.st.contraction_geometry_bytes / (double)s.st.contractions : NAN;
}

std::string exact_text(const StrataRun& r) {
  if (r.exact()) return "exact";
  return std::string("**NOT exact**") + (r.tris_exact ? "" : " (triangles)") +
         (r.pos_exact ? "" : " (positions, " + fmt("%.3g", r.max_err_steps) + " steps)");
}

// which: 0 single-rate, 1 progressive (default options), 2 progressive --preserve-topology.
void strata_table(std::ostringstream& o, const std::vector<Row>& rows, const std::vector<int>& speeds, int which) {
  const bool progressive = which != 0, contraction = which == 1;
  o << "| mesh | triangles | conn b/t | geom b/t | total b/t | bytes |";
  for (int sp : speeds) o << " / Draco s" << sp << " |";
  o << " enc ms | dec ms | dec Mtri/s | workspace B | ws B/t | ws+out B/t |";
  if (progressive) o << " levels | base tris | base % | intra b/removed v | inter / (n0+n1+n2) |";
  if (contraction)
    o << " first level bytes | input topology from (tris) | (%) | contractions | keep topology | conn b/contraction | "
         "geom b/contraction | conn / paper estimate |";
  o << " round trip |\n|---|--:|--:|--:|--:|--:|";
  for (size_t i = 0; i < speeds.size(); ++i) o << "--:|";
  o << "--:|--:|--:|--:|--:|--:|";
  if (progressive) o << "--:|--:|--:|--:|--:|";
  if (contraction) o << "--:|--:|--:|--:|--:|--:|--:|--:|";
  o << "---|\n";
  for (const Row& row : rows) {
    const StrataRun& r = which == 0 ? row.single : which == 1 ? row.prog : row.tp;
    if (!row.error.empty() || !r.ok()) {
      o << "| " << row.name << " | " << row.in_triangles << " | FAILED: " << (row.error.empty() ? r.error : row.error)
        << " |\n";
      continue;
    }
    const double T = (double)row.triangles;
    o << "| " << row.name << " | " << row.triangles << " | " << fmt("%.2f", row.bpt(r.st.connectivity_bytes)) << " | "
      << fmt("%.2f", row.bpt(r.st.geometry_bytes)) << " | " << fmt("%.2f", row.bpt(r.st.total_bytes)) << " | "
      << r.st.total_bytes << " |";
    for (size_t d = 0; d < speeds.size(); ++d) {
      const DracoResult* x = row.draco_at(d);
      o << " " << (x ? fmt("%.3f", (double)r.st.total_bytes / (double)x->bytes) : "-") << " |";
    }
    o << " " << fmt("%.2f", r.enc_ms) << " | " << fmt("%.3f", r.dec_ms) << " | " << fmt("%.1f", T / (r.dec_ms * 1e3))
      << " | " << r.workspace << " | " << fmt("%.1f", (double)r.workspace / T) << " | "
      << fmt("%.1f", (double)(r.workspace + r.output_bytes) / T) << " |";
    if (progressive)
      o << " " << r.level_count << " | " << r.st.base_triangles << " | " << fmt("%.1f", share_pct(row, r.st.base_triangles))
        << " | " << fmt("%.2f", intra_bits_per_vertex(r)) << " | " << fmt("%.2f", inter_bound_ratio(r)) << " |";
    if (contraction)
      o << " " << first_level_bytes(r) << " | " << topology_tris(r) << " | " << fmt("%.1f", share_pct(row, topology_tris(r)))
        << " | " << r.st.contractions << " | " << r.st.preserving_contractions << " | "
        << fmt("%.1f", contraction_conn_bits(r)) << " | " << fmt("%.1f", contraction_geom_bits(r)) << " | "
        << fmt("%.2f", contraction_paper_ratio(r)) << " |";
    o << " " << exact_text(r) << " |\n";
  }
}

std::string markdown(const std::vector<Row>& rows, const Config& cfg, const std::string& dir) {
  const auto& speeds = cfg.speeds;
  std::ostringstream o;
  o << "# Strata vs Draco\n\n";
  o << "Corpus `" << dir << "`, " << rows.size() << " meshes, " << cfg.bits
    << "-bit positions (Draco: positions only, same bits). Decode times: median of " << cfg.repeat
    << " samples; encode times: median of " << cfg.enc_repeat
    << " (Strata encoder with verify off). Sizes: bits per triangle of the full-resolution stream, divided by the "
       "coded triangles. `/ Draco sS`: Strata bytes / Draco bytes at speed S (< 1: Strata is smaller). Draco "
       "method: eb = edgebreaker, seq = sequential (Draco picks sequential connectivity at speed 10). Decode "
       "time ratio > 1: Strata decodes faster.\n\n";

  o << "## Strata, single-rate (`progressive = false`)\n\n";
  strata_table(o, rows, speeds, 0);
  o << "\n## Strata, progressive (default options)\n\n";
  o << "Sizes and decode: the whole stream (all levels). base: the coarsest level (level 0, after the contraction "
       "phase), its triangles and their share of the coded triangles. first level bytes: the stream bytes before "
       "level 0 can be shown. input topology from: the coarsest level with the input's topology (every level after "
       "it keeps it). conn / geom b/contraction: the contraction levels' connectivity (ideal bits, the layering "
       "packet not included) and geometry per contraction.\n\n";
  strata_table(o, rows, speeds, 1);
  o << "\n## Strata, progressive, `--preserve-topology` (no contraction phase)\n\n";
  o << "base: the coarsest level of the layering rounds.\n\n";
  strata_table(o, rows, speeds, 2);

  for (size_t d = 0; d < speeds.size(); ++d) {
    o << "\n## Draco, speed " << speeds[d] << " (encode and decode)\n\n";
    o << "| mesh | method | bytes | b/t | enc ms | dec ms | dec Mtri/s | vertices in → out | faces out | "
         "peak heap B | heap B/t | single/Draco size | prog/Draco size | Draco/single dec time | Draco/prog dec time |\n";
    o << "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
    for (const Row& r : rows) {
      if (!r.error.empty() || d >= r.draco.size()) {
        o << "| " << r.name << " | - |\n";
        continue;
      }
      const DracoResult& x = r.draco[d];
      if (!x.ok) {
        o << "| " << r.name << " | FAILED: " << x.error << " |\n";
        continue;
      }
      const double T = (double)r.triangles;
      auto size_ratio = [&](const StrataRun& s) {
        return s.ok() ? fmt("%.3f", (double)s.st.total_bytes / (double)x.bytes) : std::string("-");
      };
      auto time_ratio = [&](const StrataRun& s) { return s.ok() ? fmt("%.2f", x.dec_ms / s.dec_ms) : std::string("-"); };
      const size_t V = r.single.ok() ? r.single.st.vertices : r.prog.st.vertices;
      o << "| " << r.name << " | " << method_name(x.method) << " | " << x.bytes << " | " << fmt("%.2f", r.bpt(x.bytes))
        << " | " << fmt("%.2f", x.enc_ms) << " | " << fmt("%.3f", x.dec_ms) << " | "
        << fmt("%.1f", T / (x.dec_ms * 1e3)) << " | " << V << " → " << x.vertices_out
        << (x.vertices_out != V ? " (split)" : "") << " | " << x.faces_out << (x.faces_out != r.triangles ? " (!)" : "")
        << " | " << x.peak_heap << " | " << fmt("%.1f", (double)x.peak_heap / T) << " | " << size_ratio(r.single)
        << " | " << size_ratio(r.prog) << " | " << time_ratio(r.single) << " | " << time_ratio(r.prog) << " |\n";
    }
  }

  if (strata::encoder_has_zstd()) {
    // The two entropy profiles side by side, with Draco's decode of the same run.
    o << "\n## Entropy profiles: range (the default) and zstd (`--zstd`, level 19)\n\n";
    o << "Whole-stream decode times (median of " << cfg.repeat
      << "), as above. `zstd / range`: bytes. `Draco sS / zstd`: Draco's decode time at speed S over the zstd "
         "stream's (> 1: Strata's zstd stream decodes faster).\n\n";
    for (int prog = 0; prog < 2; ++prog) {
      o << (prog ? "\n### Progressive (default options)\n\n" : "### Single-rate\n\n");
      o << "| mesh | triangles | range bytes | zstd bytes | zstd / range | range dec ms | zstd dec ms | range / zstd time";
      for (int sp : speeds) o << " | Draco s" << sp << " / zstd time";
      o << " | zstd workspace B |\n|---|--:|--:|--:|--:|--:|--:|--:";
      for (size_t d = 0; d < speeds.size(); ++d) o << "|--:";
      o << "|--:|\n";
      std::vector<double> size_r, time_r;
      std::vector<std::vector<double>> draco_r(speeds.size());
      for (const Row& r : rows) {
        const StrataRun& a = prog ? r.prog : r.single;
        const StrataRun& z = prog ? r.prog_z : r.single_z;
        if (!r.error.empty() || !a.ok() || !z.ok()) {
          o << "| " << r.name << " | - |\n";
          continue;
        }
        size_r.push_back((double)z.st.total_bytes / (double)a.st.total_bytes);
        time_r.push_back(a.dec_ms / z.dec_ms);
        o << "| " << r.name << " | " << r.triangles << " | " << a.st.total_bytes << " | " << z.st.total_bytes << " | "
          << fmt("%.3f", size_r.back()) << " | " << fmt("%.3f", a.dec_ms) << " | " << fmt("%.3f", z.dec_ms) << " | "
          << fmt("%.2f", time_r.back());
        for (size_t d = 0; d < speeds.size(); ++d) {
          const DracoResult* x = r.draco_at(d);
          if (x) draco_r[d].push_back(x->dec_ms / z.dec_ms);
          o << " | " << (x ? fmt("%.2f", x->dec_ms / z.dec_ms) : std::string("-"));
        }
        o << " | " << z.workspace << " |\n";
      }
      o << "| **median** | | | | " << fmt("%.3f", median(size_r)) << " | | | " << fmt("%.2f", median(time_r));
      for (size_t d = 0; d < speeds.size(); ++d) o << " | " << fmt("%.2f", median(draco_r[d]));
      o << " | |\n";
    }
  }

  if (cfg.rd) {
    o << "\n## Rate–distortion of the progressive stream\n\n";
    o << "Level K decoded with `strata_decode_ex(max_level = K)`. Error: symmetric sampled surface distance to "
         "the input, " << cfg.rd_samples
      << " area-weighted samples on each surface, exact point–triangle distance to the other; RMS over the "
         "samples of both sides, max over both; both relative to the input's bounding-box diagonal. bytes: "
         "stream bytes needed for the level (header included); b/t full = 8·bytes / input triangles, b/t level "
         "= 8·bytes / level triangles. The last rows: the full single-rate and Draco decodes.\n";
    for (const Row& r : rows) {
      if (!r.error.empty() || !r.prog.ok()) continue;
      o << "\n### " << r.name << "\n\n";
      o << r.triangles << " triangles; quantization step " << fmt("%.2e", r.prog.step / r.diagonal)
        << " of the diagonal.\n\n";
      o << "| level | triangles | bytes | b/t full | b/t level | RMS | max |\n";
      o << "|--:|--:|--:|--:|--:|--:|--:|\n";
      for (const LevelRD& l : r.prog.rd)
        o << "| " << l.level << " | " << l.triangles << " | " << l.bytes << " | " << fmt("%.2f", r.bpt(l.bytes))
          << " | " << fmt("%.2f", 8.0 * (double)l.bytes / (double)l.triangles) << " | " << fmt("%.2e", l.dist.rms)
          << " | " << fmt("%.2e", l.dist.max) << " |\n";
      if (r.single.ok())
        o << "| single-rate | " << r.triangles << " | " << r.single.st.total_bytes << " | "
          << fmt("%.2f", r.bpt(r.single.st.total_bytes)) << " | " << fmt("%.2f", r.bpt(r.single.st.total_bytes))
          << " | " << fmt("%.2e", r.single.dist.rms) << " | " << fmt("%.2e", r.single.dist.max) << " |\n";
      for (size_t d = 0; d < speeds.size(); ++d)
        if (const DracoResult* x = r.draco_at(d))
          o << "| Draco s" << speeds[d] << " | " << x->faces_out << " | " << x->bytes << " | "
            << fmt("%.2f", r.bpt(x->bytes)) << " | " << fmt("%.2f", 8.0 * (double)x->bytes / (double)x->faces_out)
            << " | " << fmt("%.2e", x->dist.rms) << " | " << fmt("%.2e", x->dist.max) << " |\n";
      for (const auto& w : r.prog.warnings) o << "\n**warning**: " << w << "\n";
    }
  }

  // ---- Summary
  o << "\n## Summary\n\n";
  o << "| | value |\n|---|--:|\n";
  for (int which = 0; which < 3; ++which) {
    const bool progressive = which != 0;
    const char* tag = which == 0 ? "single-rate" : which == 1 ? "progressive" : "progressive --preserve-topology";
    auto run = [&](const Row& r) -> const StrataRun& { return which == 0 ? r.single : which == 1 ? r.prog : r.tp; };
    std::vector<double> conn_manifold, total;
    size_t exact = 0, ok = 0;
    for (const Row& r : rows) {
      if (!r.error.empty() || !run(r).ok()) continue;
      ++ok;
      exact += run(r).exact();
      total.push_back(r.bpt(run(r).st.total_bytes));
      if (!excluded(r.name)) conn_manifold.push_back(r.bpt(run(r).st.connectivity_bytes));
    }
    o << "| **" << tag << "**: connectivity b/t, median over manifold meshes (" << conn_manifold.size()
      << "; excluded: " << join(kNotManifold) << ") | " << fmt("%.2f", median(conn_manifold)) << " |\n";
    o << "| " << tag << ": total b/t, geometric mean (" << total.size() << " meshes) | " << fmt("%.2f", geomean(total))
      << " |\n";
    o << "| " << tag << ": exact round trips (full decode) | " << exact << " / " << ok << " (of " << rows.size()
      << " meshes) |\n";
    for (size_t d = 0; d < speeds.size(); ++d) {
      std::vector<double> dt, ratio, speed_ratio, s_sub;
      for (const Row& r : rows) {
        const DracoResult* x = r.draco_at(d);
        if (!x || !run(r).ok()) continue;
        s_sub.push_back(r.bpt(run(r).st.total_bytes));
        dt.push_back(r.bpt(x->bytes));
        ratio.push_back((double)run(r).st.total_bytes / (double)x->bytes);
        speed_ratio.push_back(x->dec_ms / run(r).dec_ms);
      }
      std::string dtag = "Draco speed " + std::to_string(speeds[d]);
      if (!progressive)
        o << "| " << dtag << ": total b/t, geometric mean (" << dt.size() << " meshes) | "
          << fmt("%.2f", geomean(dt)) << " |\n";
      if (s_sub.size() != total.size())
        o << "| " << tag << ": total b/t, geometric mean over the same " << s_sub.size() << " meshes | "
          << fmt("%.2f", geomean(s_sub)) << " |\n";
      o << "| " << tag << " / " << dtag << " size, geometric mean | " << fmt("%.3f", geomean(ratio)) << " |\n";
      o << "| " << dtag << " / " << tag << " decode time, median | " << fmt("%.2f", median(speed_ratio)) << " |\n";
    }
    if (progressive) {
      std::vector<double> overhead, share_organic, share_all, levels, topo_organic, topo_max, first_bytes, first_tris,
          cbits, gbits, pratio;
      for (const Row& r : rows) {
        const StrataRun& s = run(r);
        if (!r.error.empty() || !s.ok()) continue;
        if (r.single.ok()) overhead.push_back((double)s.st.total_bytes / (double)r.single.st.total_bytes);
        share_all.push_back(share_pct(r, s.st.base_triangles));
        levels.push_back(s.level_count);
        if (in_list(kOrganic, r.name)) {
          share_organic.push_back(share_pct(r, s.st.base_triangles));
          topo_organic.push_back(share_pct(r, topology_tris(s)));
        }
        topo_max.push_back(share_pct(r, topology_tris(s)));
        first_bytes.push_back((double)first_level_bytes(s));
        first_tris.push_back((double)s.st.base_triangles);
        if (s.st.contractions) {
          cbits.push_back(contraction_conn_bits(s));
          gbits.push_back(contraction_geom_bits(s));
          pratio.push_back(contraction_paper_ratio(s));
        }
      }
      o << "| " << tag << " / single-rate size, geometric mean | " << fmt("%.3f", geomean(overhead)) << " |\n";
      o << "| " << tag << ": base triangles in % of the input, median over closed organic meshes ("
        << join(kOrganic) << "; " << share_organic.size() << " found) | " << fmt("%.1f", median(share_organic))
        << " |\n";
      o << "| " << tag << ": base triangles in %, median over all meshes (" << share_all.size() << ") | "
        << fmt("%.1f", median(share_all)) << " |\n";
      o << "| " << tag << ": coarsest level with the input's topology in % of the input, largest over the closed "
           "organic meshes (target ≤ 10) | "
        << fmt("%.1f", topo_organic.empty() ? NAN : *std::max_element(topo_organic.begin(), topo_organic.end()))
        << " |\n";
      o << "| " << tag << ": levels, median | " << fmt("%.0f", median(levels)) << " |\n";
      {
        std::vector<double> tps;
        for (const Row& r : rows)
          if (r.error.empty() && run(r).ok() && run(r).enc_ms > 0) tps.push_back((double)r.in_triangles / (run(r).enc_ms * 1e-3));
        o << "| " << tag << ": encoder input triangles per second, median (verify off; target ≥ 100,000) | "
          << fmt("%.0f", median(tps)) << " |\n";
        std::vector<double> framing;
        for (const Row& r : rows)
          if (r.error.empty() && run(r).ok())
            framing.push_back(100.0 * (double)run(r).st.header_bytes / (double)run(r).st.total_bytes);
        o << "| " << tag << ": framing (header, packet headers, level counts) in % of the stream, median "
          << "(largest: " << fmt("%.1f", *std::max_element(framing.begin(), framing.end())) << "; target ≤ 2) | "
          << fmt("%.2f", median(framing)) << " |\n";
      }
      if (which == 1) {
        o << "| progressive: bytes before the first level, largest over the corpus (target ≤ 1024) | "
          << fmt("%.0f", *std::max_element(first_bytes.begin(), first_bytes.end())) << " |\n";
        o << "| progressive: first level triangles, largest over the corpus (target ≤ 32, `--base-triangles`) | "
          << fmt("%.0f", *std::max_element(first_tris.begin(), first_tris.end())) << " |\n";
        o << "| progressive: connectivity bits per contraction, median | " << fmt("%.1f", median(cbits)) << " |\n";
        o << "| progressive: geometry bits per contraction, median | " << fmt("%.1f", median(gbits)) << " |\n";
        o << "| progressive: contraction connectivity / the paper's log-factor estimate, largest (target ≤ 2) | "
          << fmt("%.2f", pratio.empty() ? NAN : *std::max_element(pratio.begin(), pratio.end())) << " |\n";
      }
    }
  }
  return o.str();
}

std::string csv_field(std::string s) {
  std::replace(s.begin(), s.end(), ',', ';');
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

const char* const kStrataCols[] = {"error",          "vertices",         "bytes",           "connectivity_bytes",
                                   "geometry_bytes", "connectivity_bpt", "geometry_bpt",    "total_bpt",
                                   "encode_ms",      "decode_ms",        "decode_mtris",    "workspace_bytes",
                                   "workspace_bpt",  "output_bytes",     "decode_heap_bytes", "triangles_exact",
                                   "positions_exact", "max_error_steps", "levels",          "base_vertices",
                                   "base_triangles", "base_share_pct",   "rms",             "max",
                                   "intra_bits_per_removed_vertex",     "inter_bits_per_paper_bound",
                                   "first_level_bytes", "topology_level_triangles", "contractions",
                                   "preserving_contractions", "contraction_conn_bits", "contraction_geom_bits",
                                   "contraction_paper_ratio"};
constexpr size_t kStrataColCount = sizeof(kStrataCols) / sizeof(kStrataCols[0]);
const char* const kDracoCols[] = {"error",          "method",       "bytes",        "bpt",
                                  "encode_ms",      "decode_ms",    "decode_mtris", "vertices_out",
                                  "faces_out",      "peak_heap_bytes", "single_size_ratio", "prog_size_ratio",
                                  "single_decode_time_ratio", "prog_decode_time_ratio", "rms", "max",
                                  "tp_size_ratio", "tp_decode_time_ratio"};
constexpr size_t kDracoColCount = sizeof(kDracoCols) / sizeof(kDracoCols[0]);

std::string csv(const std::vector<Row>& rows, const std::vector<int>& speeds) {
  std::ostringstream o;
  o << "mesh,error,input_vertices,input_triangles,triangles,manifold_set,organic_set,diagonal";
  for (const char* p : {"single_", "prog_", "tp_"})
    for (const char* c : kStrataCols) o << "," << p << c;
  for (int sp : speeds)
    for (const char* c : kDracoCols) o << ",draco_s" << sp << "_" << c;
  o << "\n";
  for (const Row& r : rows) {
    const double T = (double)r.triangles;
    o << csv_field(r.name) << "," << csv_field(r.error) << "," << r.in_vertices << "," << r.in_triangles << ","
      << r.triangles << "," << !excluded(r.name) << "," << in_list(kOrganic, r.name) << ","
      << fmt("%.6g", r.diagonal);
    for (const StrataRun* s : {&r.single, &r.prog, &r.tp}) {
      if (!r.error.empty()) {
        o << std::string(kStrataColCount, ',');
        continue;
      }
      o << "," << csv_field(s->error);
      if (!s->ok()) {
        o << std::string(kStrataColCount - 1, ',');
        continue;
      }
      o << "," << s->st.vertices << "," << s->st.total_bytes << "," << s->st.connectivity_bytes << ","
        << s->st.geometry_bytes << "," << fmt("%.4f", r.bpt(s->st.connectivity_bytes)) << ","
        << fmt("%.4f", r.bpt(s->st.geometry_bytes)) << "," << fmt("%.4f", r.bpt(s->st.total_bytes)) << ","
        << fmt("%.4f", s->enc_ms) << "," << fmt("%.5f", s->dec_ms) << "," << fmt("%.3f", T / (s->dec_ms * 1e3))
        << "," << s->workspace << "," << fmt("%.3f", (double)s->workspace / T) << "," << s->output_bytes << ","
        << s->dec_heap << "," << s->tris_exact << "," << s->pos_exact << "," << fmt("%.4f", s->max_err_steps) << ","
        << s->level_count << "," << s->st.base_vertices << "," << s->st.base_triangles << ","
        << fmt("%.3f", 100.0 * (double)s->st.base_triangles / T) << "," << fmt("%.4e", s->dist.rms) << ","
        << fmt("%.4e", s->dist.max) << "," << fmt("%.4f", intra_bits_per_vertex(*s)) << ","
        << fmt("%.4f", inter_bound_ratio(*s)) << "," << first_level_bytes(*s) << "," << topology_tris(*s) << ","
        << s->st.contractions << "," << s->st.preserving_contractions << "," << fmt("%.3f", contraction_conn_bits(*s))
        << "," << fmt("%.3f", contraction_geom_bits(*s)) << "," << fmt("%.4f", contraction_paper_ratio(*s));
    }
    for (size_t d = 0; d < speeds.size(); ++d) {
      if (!r.error.empty() || d >= r.draco.size()) {
        o << std::string(kDracoColCount, ',');
        continue;
      }
      const DracoResult& x = r.draco[d];
      o << "," << csv_field(x.error) << "," << method_name(x.method);
      if (!x.ok) {
        o << std::string(kDracoColCount - 2, ',');
        continue;
      }
      auto size_ratio = [&](const StrataRun& s) {
        return s.ok() ? fmt("%.4f", (double)s.st.total_bytes / (double)x.bytes) : std::string();
      };
      auto time_ratio = [&](const StrataRun& s) { return s.ok() ? fmt("%.4f", x.dec_ms / s.dec_ms) : std::string(); };
      o << "," << x.bytes << "," << fmt("%.4f", r.bpt(x.bytes)) << "," << fmt("%.4f", x.enc_ms) << ","
        << fmt("%.5f", x.dec_ms) << "," << fmt("%.3f", T / (x.dec_ms * 1e3)) << "," << x.vertices_out << ","
        << x.faces_out << "," << x.peak_heap << "," << size_ratio(r.single) << "," << size_ratio(r.prog) << ","
        << time_ratio(r.single) << "," << time_ratio(r.prog) << "," << fmt("%.4e", x.dist.rms) << ","
        << fmt("%.4e", x.dist.max) << "," << size_ratio(r.tp) << "," << time_ratio(r.tp);
    }
    o << "\n";
  }
  return o.str();
}

// One row per level of every progressive stream, then the full single-rate and Draco decodes.
std::string rd_csv(const std::vector<Row>& rows, const std::vector<int>& speeds) {
  std::ostringstream o;
  o << "mesh,codec,level,triangles,bytes,rms,max\n";
  for (const Row& r : rows) {
    if (!r.error.empty()) continue;
    for (const LevelRD& l : r.prog.rd)
      o << csv_field(r.name) << ",strata_progressive," << l.level << "," << l.triangles << "," << l.bytes << ","
        << fmt("%.4e", l.dist.rms) << "," << fmt("%.4e", l.dist.max) << "\n";
    if (r.single.ok())
      o << csv_field(r.name) << ",strata_single,0," << r.triangles << "," << r.single.st.total_bytes << ","
        << fmt("%.4e", r.single.dist.rms) << "," << fmt("%.4e", r.single.dist.max) << "\n";
    for (size_t d = 0; d < speeds.size(); ++d)
      if (const DracoResult* x = r.draco_at(d))
        o << csv_field(r.name) << ",draco_s" << speeds[d] << ",0," << x->faces_out << "," << x->bytes << ","
          << fmt("%.4e", x->dist.rms) << "," << fmt("%.4e", x->dist.max) << "\n";
  }
  return o.str();
}

int usage() {
  std::cerr << "usage: strata_bench_corpus DIR [--bits N] [--repeat R] [--encode-repeat E]\n"
               "                           [--draco-speed S[,S...]] [--csv FILE] [--md FILE]\n"
               "                           [--rd-csv FILE] [--rd-samples N] [--no-rd] [--threads N]\n"
               "  --bits N          position quantization bits, 8..16 (default 12), same for Draco\n"
               "  --repeat R        decode timing samples, median reported (default 15)\n"
               "  --encode-repeat E encode timing samples, median reported (default 3)\n"
               "  --draco-speed L   Draco speed settings (encode = decode speed), comma-separated;\n"
               "                    one table per speed (default 10,7,0: Draco's fastest setting,\n"
               "                    which uses sequential connectivity, speed 7, and its smallest;\n"
               "                    7 and 0 use edgebreaker)\n"
               "  --csv FILE        one row per mesh;  --md FILE: the Markdown report\n"
               "  --rd-csv FILE     rate-distortion: one row per level (mesh,codec,level,triangles,bytes,rms,max)\n"
               "  --rd-samples N    surface samples per side for the distance (default 20000)\n"
               "  --no-rd           skip the rate-distortion pass\n"
               "  --threads N       threads for the distance queries (default: hardware, at most 8);\n"
               "                    timings always run on the main thread alone\n";
  return 2;
}

bool write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  return (bool)f;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir, csv_path, md_path, rd_path;
  Config cfg;
  cfg.threads = (int)std::min(8u, std::max(1u, std::thread::hardware_concurrency()));
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--bits" && (v = value())) cfg.bits = std::atoi(v);
    else if (a == "--repeat" && (v = value())) cfg.repeat = std::atoi(v);
    else if (a == "--encode-repeat" && (v = value())) cfg.enc_repeat = std::atoi(v);
    else if (a == "--csv" && (v = value())) csv_path = v;
    else if (a == "--md" && (v = value())) md_path = v;
    else if (a == "--rd-csv" && (v = value())) rd_path = v;
    else if (a == "--rd-samples" && (v = value())) cfg.rd_samples = (size_t)std::max(0L, std::atol(v));
    else if (a == "--threads" && (v = value())) cfg.threads = std::atoi(v);
    else if (a == "--no-rd") cfg.rd = false;
    else if (a == "--draco-speed" && (v = value())) {
      std::stringstream ss(v);
      std::string item;
      while (std::getline(ss, item, ',')) {
        int sp = std::atoi(item.c_str());
        if (item.empty() || sp < 0 || sp > 10) return usage();
        cfg.speeds.push_back(sp);
      }
    } else if (!a.empty() && a[0] != '-' && dir.empty()) dir = a;
    else return usage();
  }
  if (dir.empty() || cfg.bits < 8 || cfg.bits > 16 || cfg.repeat < 1 || cfg.enc_repeat < 1 || cfg.threads < 1 ||
      (cfg.rd && cfg.rd_samples < 1))
    return usage();
  if (cfg.speeds.empty()) cfg.speeds = {10, 7, 0};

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
  auto t_all = Clock::now();
  for (const auto& f : files) {
    std::cerr << "  " << std::filesystem::path(f).filename().string() << " ..." << std::flush;
    auto t0 = Clock::now();
    rows.push_back(run_mesh(f, cfg));
    const Row& r = rows.back();
    std::string err = !r.error.empty() ? r.error : !r.single.ok() ? "single-rate " + r.single.error
                                                  : !r.prog.ok()   ? "progressive " + r.prog.error
                                                                   : "";
    std::cerr << (err.empty() ? " done" : " FAILED: " + err) << " (" << fmt("%.1f", ms_since(t0) / 1e3) << " s)\n";
    for (const auto& w : r.prog.warnings) std::cerr << "    warning: " << w << "\n";
  }
  std::cerr << "  total " << fmt("%.1f", ms_since(t_all) / 1e3) << " s\n";

  std::string md = markdown(rows, cfg, dir);
  std::cout << md;
  int rc = 0;
  if (!md_path.empty() && !write_file(md_path, md)) {
    std::cerr << "strata_bench_corpus: cannot write " << md_path << "\n";
    rc = 1;
  }
  if (!csv_path.empty() && !write_file(csv_path, csv(rows, cfg.speeds))) {
    std::cerr << "strata_bench_corpus: cannot write " << csv_path << "\n";
    rc = 1;
  }
  if (!rd_path.empty()) {
    if (!cfg.rd) std::cerr << "strata_bench_corpus: --no-rd: " << rd_path << " not written\n";
    else if (!write_file(rd_path, rd_csv(rows, cfg.speeds))) {
      std::cerr << "strata_bench_corpus: cannot write " << rd_path << "\n";
      rc = 1;
    }
  }
  for (const Row& r : rows) {
    if (!r.error.empty()) rc = rc ? rc : 3;
    for (const StrataRun* s : {&r.single, &r.prog}) {
      if (r.error.empty() && (!s->ok() || !s->exact())) rc = rc ? rc : 3;
      if (s->dec_heap > 0)
        std::cerr << "strata_bench_corpus: warning: " << r.name << (s->progressive ? " (progressive)" : " (single-rate)")
                  << ": Strata decode allocated " << s->dec_heap << " heap bytes\n";
    }
    for (const auto& d : r.draco)
      if (!d.ok) rc = rc ? rc : 3;
  }
  return rc;
}
