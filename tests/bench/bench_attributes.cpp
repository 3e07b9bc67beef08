// strata_bench_attributes: the cost of per-vertex normals and colors, Strata vs Draco, on a
// folder of .off meshes (issue 5).
//
//   strata_bench_attributes DIR [--bits LIST] [--normal-bits N] [--color-bits N]
//                               [--draco-speed LIST] [--draco-color-u8] [--csv FILE] [--md FILE]
//
// Every mesh gets
//   * normals computed from its own geometry: per vertex, the area-weighted sum of the normals
//     of its triangles ((b - a) x (c - a), whose length is twice the area), normalized: what an
//     engine's importer computes when a file has none;
//   * colors from a smooth function of the position (the corpus has no real color data but for
//     dino, whose file colors are one constant gray: that mesh is also run with them, as the
//     row "dino (file colors)", left out of the medians).
// For each position bit count of LIST (default 10,12,14), each mesh is coded four times by each
// codec: positions only, + normals, + colors, + both, with the same quantization for both codecs
// (normals octahedral at --normal-bits, default 10; colors --color-bits per component on [0, 1],
// default 8). The attribute cost of a codec is (bytes with it) - (bytes without it) at the same
// settings, in bits per vertex (the vertices Strata codes). Strata: default progressive options,
// verify off, and one decode of the "+ both" stream per mesh and bit count checked (triangles,
// positions, colors and normals within half a quantization step of the input). Draco 1.5.5: its
// Encoder API, positions, NORMAL and COLOR attributes, SetAttributeQuantization for positions
// and normals, SetAttributeExplicitQuantization(COLOR, bits, origin 0, range 1) for colors (the
// grid q = round(c * (2^bits - 1)), Strata's), SetSpeedOptions(s, s) for each speed (default
// 0,7,10); the "+ both" stream is decoded and its attributes checked (present, one value per
// point, unit normals, colors in [0, 1], and their means against the input's).
// Writes a Markdown report to stdout (and --md FILE) and one CSV row per mesh and bit count.
// Not used by the tests; the corpus is only read from DIR.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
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

namespace {

constexpr double kPi = 3.14159265358979323846;

// The four codings of each mesh.
enum Variant { kPos = 0, kNormals = 1, kColors = 2, kBoth = 3, kVariants = 4 };
const char* const kVariantName[kVariants] = {"pos", "n", "c", "nc"};

struct Config {
  std::vector<int> bits = {10, 12, 14};
  int normal_bits = 10, color_bits = 8;
  std::vector<int> speeds = {0, 7, 10};
  // Draco gets the colors as normalized uint8 (round(255 c), as glTF stores them) instead of
  // floats with explicit quantization; needs color_bits == 8.
  bool draco_color_u8 = false;
};

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// ---------------------------------------------------------------------------------------
// The attributes given to the meshes.

// Area-weighted vertex normals, normalized; (0, 0, 1) where the sum is zero.
std::vector<float> vertex_normals(const strata::Mesh& m) {
  const size_t V = m.vertex_count();
  std::vector<double> acc(3 * V, 0.0);
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    const uint32_t* f = &m.triangles[3 * t];
    const float* a = &m.positions[3 * (size_t)f[0]];
    const float* b = &m.positions[3 * (size_t)f[1]];
    const float* c = &m.positions[3 * (size_t)f[2]];
    double u[3], w[3];
    for (int k = 0; k < 3; ++k) {
      u[k] = (double)b[k] - a[k];
      w[k] = (double)c[k] - a[k];
    }
    double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) acc[3 * (size_t)f[j] + k] += n[k];
  }
  std::vector<float> out(3 * V);
  for (size_t i = 0; i < V; ++i) {
    double l = std::sqrt(acc[3 * i] * acc[3 * i] + acc[3 * i + 1] * acc[3 * i + 1] + acc[3 * i + 2] * acc[3 * i + 2]);
    for (int k = 0; k < 3; ++k) out[3 * i + k] = l > 0 ? (float)(acc[3 * i + k] / l) : (k == 2 ? 1.0f : 0.0f);
  }
  return out;
}

const char* const kColorFormula =
    "with (x, y, z) = (p - bbox min) / bbox diagonal: r = 0.5 + 0.5 sin(2π(x + 0.5y)), "
    "g = 0.5 + 0.5 sin(2π(1.3y + 0.7z) + 1), b = 0.5 + 0.5 sin(2π(1.7z + 0.4x) + 2)";

// Smooth RGB colors from the position (kColorFormula).
std::vector<float> synthetic_colors(const strata::Mesh& m) {
  const size_t V = m.vertex_count();
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < V; ++i)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], (double)m.positions[3 * i + k]);
      hi[k] = std::max(hi[k], (double)m.positions[3 * i + k]);
    }
  double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                          (hi[2] - lo[2]) * (hi[2] - lo[2]));
  if (!(diag > 0)) diag = 1;
  std::vector<float> out(3 * V);
  for (size_t i = 0; i < V; ++i) {
    double x = (m.positions[3 * i] - lo[0]) / diag, y = (m.positions[3 * i + 1] - lo[1]) / diag,
           z = (m.positions[3 * i + 2] - lo[2]) / diag;
    out[3 * i] = (float)(0.5 + 0.5 * std::sin(2 * kPi * (x + 0.5 * y)));
    out[3 * i + 1] = (float)(0.5 + 0.5 * std::sin(2 * kPi * (1.3 * y + 0.7 * z) + 1));
    out[3 * i + 2] = (float)(0.5 + 0.5 * std::sin(2 * kPi * (1.7 * z + 0.4 * x) + 2));
  }
  return out;
}

// The mesh with the variant's attributes (and nothing else).
strata::Mesh with_attributes(const strata::Mesh& base, Variant v, const strata::Attribute& normals,
                             const strata::Attribute& colors) {
  strata::Mesh m;
  m.positions = base.positions;
  m.triangles = base.triangles;
  if (v == kNormals || v == kBoth) m.normals = normals;
  if (v == kColors || v == kBoth) m.colors = colors;
  return m;
}

// ---------------------------------------------------------------------------------------
// Octahedral coordinates in [-1, 1]^2 (the folding of FORMAT.md, "Vertex attributes").
std::array<double, 2> octahedral(const double n[3]) {
  double l1 = std::fabs(n[0]) + std::fabs(n[1]) + std::fabs(n[2]);
  if (!(l1 > 0)) return {0, 0};
  double x = n[0] / l1, y = n[1] / l1, z = n[2] / l1;
  if (z < 0) {
    double fx = (1 - std::fabs(y)) * (x < 0 ? -1 : 1), fy = (1 - std::fabs(x)) * (y < 0 ? -1 : 1);
    x = fx;
    y = fy;
  }
  return {x, y};
}

// Distance between two normals in octahedral coordinates, in grid steps (2 / (2^bits - 1)),
// through the square's seams: on the lower hemisphere's edges (u, ±1) ~ (-u, ±1) and
// (±1, v) ~ (±1, -v), where the sign of a zero coordinate decides the fold.
double octahedral_steps(const double a[3], const double b[3], int bits) {
  auto p = octahedral(a), q = octahedral(b);
  double step = 2.0 / (double)((1 << bits) - 1);
  auto dist = [](std::array<double, 2> s, std::array<double, 2> t) {
    return std::max(std::fabs(s[0] - t[0]), std::fabs(s[1] - t[1]));
  };
  double d = dist(p, q);
  d = std::min(d, dist({-p[0], p[1]}, q) + 2 * (1 - std::fabs(p[1])));  // only near |v| = 1
  d = std::min(d, dist({p[0], -p[1]}, q) + 2 * (1 - std::fabs(p[0])));  // only near |u| = 1
  return d / step;
}

// ---------------------------------------------------------------------------------------
// Strata.

struct StrataResult {
  std::string error;
  size_t bytes[kVariants] = {};
  size_t attr_bytes[kVariants] = {};
  size_t last_added[kVariants] = {}, last_attr_bytes[kVariants] = {};  // the finest level
  // The normals variant again with --coarse-normals coded (every level codes its new vertices'
  // input normals; the default codes them all in the last level): stream bytes, finest level.
  size_t coded_bytes = 0, coded_last_added = 0, coded_last_attr_bytes = 0;
  size_t vertices = 0;  // coded vertices: the b/v divisor of both codecs
  uint32_t levels = 0;
  // The check of the "+ both" stream.
  bool checked = false, tris_exact = false;
  double pos_err = NAN, color_err = NAN, normal_err = NAN;  // worst, in quantization steps
  std::vector<std::string> notes;                           // the encoder's notes on attributes

  bool exact() const {
    return checked && tris_exact && pos_err <= 0.5 + 1e-3 && color_err <= 0.5 + 1e-3 && normal_err <= 0.5 + 1e-3;
  }
};

using Tri = std::array<uint32_t, 3>;
Tri canon(uint32_t a, uint32_t b, uint32_t c) {
  if (b < a && b < c) return {b, c, a};
  if (c < a && c < b) return {c, a, b};
  return {a, b, c};
}

void check_strata(const strata::Mesh& mesh, const std::vector<uint8_t>& stream, const strata::EncodeStats& st,
                  const Config& cfg, StrataResult& r) {
  strata_header h;
  size_t need = 0, ws_size = 0;
  if (strata_peek_header(stream.data(), stream.size(), &h, &need) != STRATA_OK ||
      strata_workspace_size(&h, &ws_size) != STRATA_OK) {
    r.error = "strata: bad header";
    return;
  }
  r.levels = h.level_count;
  const int ccomp = mesh.colors.components;
  if (!(h.flags & STRATA_FLAG_COLORS) || !(h.flags & STRATA_FLAG_NORMALS) ||
      ((h.flags & STRATA_FLAG_COLOR_ALPHA) != 0) != (ccomp == 4)) {
    r.error = "strata: the stream lacks an attribute (flags " + std::to_string(h.flags) + ")";
    return;
  }
  std::unique_ptr<void, decltype(&std::free)> ws(
      std::aligned_alloc(STRATA_WORKSPACE_ALIGN, std::max<size_t>(16, (ws_size + 15) & ~(size_t)15)), &std::free);
  std::vector<float> pos(3 * (size_t)h.vertex_count), col((size_t)ccomp * h.vertex_count),
      nor(3 * (size_t)h.vertex_count);
  std::vector<uint32_t> idx(3 * (size_t)h.triangle_count);
  strata_mesh_view out{};
  out.positions = pos.data();
  out.vertex_capacity = h.vertex_count;
  out.indices = idx.data();
  out.index_size = 4;
  out.triangle_capacity = h.triangle_count;
  out.colors = col.data();
  out.normals = nor.data();
  strata_status s = strata_decode(stream.data(), stream.size(), ws.get(), ws_size, &out);
  if (s != STRATA_OK) {
    r.error = "strata decode: status " + std::to_string((int)s);
    return;
  }
  r.checked = true;
  const auto& ni = st.new_index;
  const size_t V = mesh.vertex_count();
  if (ni.size() != V) {
    r.error = "strata: new_index has " + std::to_string(ni.size()) + " entries";
    return;
  }
  std::vector<Tri> want, got;
  bool mapped = true;
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    uint32_t a = mesh.triangles[3 * t], b = mesh.triangles[3 * t + 1], c = mesh.triangles[3 * t + 2];
    if (a == b || b == c || a == c) continue;
    if (ni[a] == UINT32_MAX || ni[b] == UINT32_MAX || ni[c] == UINT32_MAX) mapped = false;
    else want.push_back(canon(ni[a], ni[b], ni[c]));
  }
  for (uint32_t t = 0; t < out.triangle_count; ++t) got.push_back(canon(idx[3 * t], idx[3 * t + 1], idx[3 * t + 2]));
  std::sort(want.begin(), want.end());
  std::sort(got.begin(), got.end());
  r.tris_exact = mapped && want == got;

  const double pstep = h.position_step, cstep = 1.0 / (double)((1 << cfg.color_bits) - 1);
  double pe = 0, ce = 0, ne = 0;
  for (size_t i = 0; i < V; ++i) {
    uint32_t j = ni[i];
    if (j == UINT32_MAX) continue;
    if (j >= out.vertex_count) {
      pe = ce = ne = INFINITY;
      break;
    }
    for (int k = 0; k < 3; ++k)
      pe = std::max(pe, std::fabs((double)pos[3 * (size_t)j + k] - mesh.positions[3 * i + k]) / pstep);
    for (int k = 0; k < ccomp; ++k) {
      double c = std::min(1.0, std::max(0.0, (double)mesh.colors.values[(size_t)ccomp * i + k]));
      ce = std::max(ce, std::fabs((double)col[(size_t)ccomp * j + k] - c) / cstep);
    }
    double a[3], b[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = nor[3 * (size_t)j + k];
      b[k] = mesh.normals.values[3 * i + k];
    }
    ne = std::max(ne, octahedral_steps(a, b, cfg.normal_bits));
  }
  r.pos_err = pe;
  r.color_err = ce;
  r.normal_err = ne;
}

StrataResult run_strata(const strata::Mesh* meshes, int bits, const Config& cfg) {
  StrataResult r;
  for (int v = 0; v <= kVariants; ++v) {
    const bool coded = v == kVariants;  // the normals variant, --coarse-normals coded
    strata::EncodeOptions opt;
    opt.coarse_normals_coded = coded;
    opt.position_bits = bits;
    opt.verify = false;  // one decode is checked below
    opt.normal_bits = cfg.normal_bits;
    opt.color_bits = cfg.color_bits;
    strata::EncodeStats st;
    std::vector<uint8_t> stream;
    try {
      stream = strata::encode(meshes[coded ? kNormals : v], opt, &st);
    } catch (const std::exception& e) {
      r.error = std::string("strata encode (") + (coded ? "n, coarse normals coded" : kVariantName[v]) + "): " + e.what();
      return r;
    }
    if (coded) {
      r.coded_bytes = stream.size();
      if (st.levels.size() >= 2) {
        r.coded_last_added = st.levels.back().vertices - st.levels[st.levels.size() - 2].vertices;
        r.coded_last_attr_bytes = st.levels.back().attribute_bytes;
      }
      if (st.vertices != r.vertices) r.error = "strata: vertex counts differ between variants";
      break;
    }
    r.bytes[v] = stream.size();
    r.attr_bytes[v] = st.attribute_bytes;
    // EncodeStats::attribute_bytes and the levels' sum (level 0 with the descriptor) against
    // the decoder's strata_stream_levels.
    size_t level_sum = 0;
    for (const auto& l : st.levels) level_sum += l.attribute_bytes;
    std::vector<strata_level_info> info(st.levels.size() + 1);
    uint32_t nlev = 0;
    size_t info_sum = 0;
    if (strata_stream_levels(stream.data(), stream.size(), info.data(), (uint32_t)info.size(), &nlev) == STRATA_OK)
      for (uint32_t k = 0; k < nlev; ++k) info_sum += info[k].attribute_bytes;
    if (info_sum != st.attribute_bytes || level_sum != st.attribute_bytes || nlev != st.levels.size())
      std::cerr << "strata_bench_attributes: warning: " << kVariantName[v] << ": attribute_bytes " << st.attribute_bytes
                << ", strata_stream_levels sum " << info_sum << " over " << nlev << " levels\n";
    // The finest level: its own attribute section per vertex it brings (its predictions use the
    // full mesh's stars, as a single-rate coder's would).
    if (st.levels.size() >= 2) {
      const auto& last = st.levels.back();
      const size_t added = last.vertices - st.levels[st.levels.size() - 2].vertices;
      r.last_added[v] = added;
      r.last_attr_bytes[v] = last.attribute_bytes;
    }
    if (v == kPos) r.vertices = st.vertices;
    else if (st.vertices != r.vertices) r.error = "strata: vertex counts differ between variants";
    for (const auto& n : st.notes)
      if (v == kBoth) r.notes.push_back(n);
    if (v == kBoth) check_strata(meshes[v], stream, st, cfg, r);
  }
  return r;
}

// ---------------------------------------------------------------------------------------
// Draco.

struct DracoResult {
  int speed = 0;
  std::string error;
  size_t bytes[kVariants] = {};
  int method = -1;         // byte 8 of the Draco header: 0 sequential, 1 edgebreaker
  size_t points_out = 0;   // of the "+ both" decode
  bool attrs_ok = false;   // its attribute sanity check
  std::string check_note;  // why not
};

// The mesh Strata codes (triangles with a repeated index and unreferenced vertices dropped), as a
// Draco mesh, one point per vertex, with the mesh's normals and colors when present.
std::unique_ptr<draco::Mesh> to_draco(const strata::Mesh& m, std::vector<uint32_t>* kept_out, bool color_u8) {
  const size_t V = m.vertex_count(), T = m.triangle_count();
  std::vector<uint32_t> remap(V, UINT32_MAX), kept, tris;
  for (size_t t = 0; t < T; ++t) {
    uint32_t a = m.triangles[3 * t], b = m.triangles[3 * t + 1], c = m.triangles[3 * t + 2];
    if (a == b || b == c || a == c) continue;
    tris.insert(tris.end(), {a, b, c});
    remap[a] = remap[b] = remap[c] = 0;
  }
  for (size_t i = 0; i < V; ++i)
    if (remap[i] != UINT32_MAX) {
      remap[i] = (uint32_t)kept.size();
      kept.push_back((uint32_t)i);
    }
  for (auto& x : tris) x = remap[x];
  auto dm = std::make_unique<draco::Mesh>();
  const uint32_t n = (uint32_t)kept.size();
  dm->set_num_points(n);
  auto add = [&](draco::GeometryAttribute::Type type, int comps, const std::vector<float>& values) {
    draco::GeometryAttribute ga;
    ga.Init(type, nullptr, (int8_t)comps, draco::DT_FLOAT32, false, sizeof(float) * comps, 0);
    draco::PointAttribute* pa = dm->attribute(dm->AddAttribute(ga, true, n));
    for (uint32_t i = 0; i < n; ++i)
      pa->SetAttributeValue(draco::AttributeValueIndex(i), &values[(size_t)comps * kept[i]]);
  };
  add(draco::GeometryAttribute::POSITION, 3, m.positions);
  if (m.normals.present()) add(draco::GeometryAttribute::NORMAL, 3, m.normals.values);
  if (m.colors.present()) {
    std::vector<float> c = m.colors.values;  // clamped to the grid's range, as Strata does
    for (auto& x : c) x = std::min(1.0f, std::max(0.0f, x));
    if (!color_u8) {
      add(draco::GeometryAttribute::COLOR, m.colors.components, c);
    } else {
      const int comps = m.colors.components;
      draco::GeometryAttribute ga;
      ga.Init(draco::GeometryAttribute::COLOR, nullptr, (int8_t)comps, draco::DT_UINT8, true, comps, 0);
      draco::PointAttribute* pa = dm->attribute(dm->AddAttribute(ga, true, n));
      for (uint32_t i = 0; i < n; ++i) {
        uint8_t q[4];
        for (int k = 0; k < comps; ++k) q[k] = (uint8_t)std::lround(c[(size_t)comps * kept[i] + k] * 255.0f);
        pa->SetAttributeValue(draco::AttributeValueIndex(i), q);
      }
    }
  }
  dm->SetNumFaces(tris.size() / 3);
  for (size_t t = 0; t < tris.size() / 3; ++t) {
    draco::Mesh::Face f;
    for (int j = 0; j < 3; ++j) f[j] = draco::PointIndex(tris[3 * t + j]);
    dm->SetFace(draco::FaceIndex((uint32_t)t), f);
  }
  if (kept_out) *kept_out = kept;
  return dm;
}

// Present, one value per point, finite; unit normals; colors in [0, 1]; and when the point count
// is the input's (no edgebreaker split), means within a few steps of the input's.
void check_draco(const draco::Mesh& out, const strata::Mesh& in, const std::vector<uint32_t>& kept, const Config& cfg,
                 DracoResult& r) {
  const draco::PointAttribute* na = out.GetNamedAttribute(draco::GeometryAttribute::NORMAL);
  const draco::PointAttribute* ca = out.GetNamedAttribute(draco::GeometryAttribute::COLOR);
  const int cc = in.colors.components;
  if (!na || na->num_components() != 3) {
    r.check_note = "no normals";
    return;
  }
  if (!ca || ca->num_components() != cc) {
    r.check_note = "no colors";
    return;
  }
  const uint32_t P = out.num_points();
  double nmean[3] = {}, cmean[4] = {};
  for (uint32_t p = 0; p < P; ++p) {
    float nv[3], cv[4];
    const draco::AttributeValueIndex ni = na->mapped_index(draco::PointIndex(p)),
                                     ci = ca->mapped_index(draco::PointIndex(p));
    if (ni == draco::kInvalidAttributeValueIndex || ni.value() >= na->size() ||
        ci == draco::kInvalidAttributeValueIndex || ci.value() >= ca->size()) {
      r.check_note = "point " + std::to_string(p) + " has no value";
      return;
    }
    // ConvertValue: normalized uint8 colors (--draco-color-u8) come back as floats in [0, 1].
    if (!na->ConvertValue<float>(ni, 3, nv) || !ca->ConvertValue<float>(ci, (int8_t)cc, cv)) {
      r.check_note = "point " + std::to_string(p) + ": no float value";
      return;
    }
    double l = std::sqrt((double)nv[0] * nv[0] + (double)nv[1] * nv[1] + (double)nv[2] * nv[2]);
    if (!(std::fabs(l - 1) < 1e-3)) {
      r.check_note = "normal of length " + std::to_string(l);
      return;
    }
    for (int k = 0; k < cc; ++k)
      if (!(cv[k] >= -1e-6f && cv[k] <= 1 + 1e-6f)) {
        r.check_note = "color off [0, 1]";
        return;
      }
    for (int k = 0; k < 3; ++k) nmean[k] += nv[k];
    for (int k = 0; k < cc; ++k) cmean[k] += cv[k];
  }
  if (P == kept.size() && P > 0) {
    double in_n[3] = {}, in_c[4] = {};
    for (uint32_t i : kept) {
      for (int k = 0; k < 3; ++k) in_n[k] += in.normals.values[3 * (size_t)i + k];
      for (int k = 0; k < cc; ++k) in_c[k] += std::min(1.0f, std::max(0.0f, in.colors.values[(size_t)cc * i + k]));
    }
    const double ntol = 4.0 / ((1 << cfg.normal_bits) - 1), ctol = 1.0 / ((1 << cfg.color_bits) - 1);
    for (int k = 0; k < 3; ++k)
      if (std::fabs(nmean[k] - in_n[k]) / P > ntol) {
        r.check_note = "mean normal differs";
        return;
      }
    for (int k = 0; k < cc; ++k)
      if (std::fabs(cmean[k] - in_c[k]) / P > ctol) {
        r.check_note = "mean color differs";
        return;
      }
  }
  r.attrs_ok = true;
}

DracoResult run_draco(const strata::Mesh* meshes, int bits, int speed, const Config& cfg) {
  DracoResult r;
  r.speed = speed;
  for (int v = 0; v < kVariants; ++v) {
    std::vector<uint32_t> kept;
    auto dm = to_draco(meshes[v], &kept, cfg.draco_color_u8);
    draco::Encoder enc;
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, bits);
    enc.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, cfg.normal_bits);
    const float origin[4] = {0, 0, 0, 0};
    if (!cfg.draco_color_u8)
      enc.SetAttributeExplicitQuantization(draco::GeometryAttribute::COLOR, cfg.color_bits,
                                           std::max(3, meshes[v].colors.components), origin, 1.0f);
    enc.SetSpeedOptions(speed, speed);
    draco::EncoderBuffer buf;
    draco::Status s = enc.EncodeMeshToBuffer(*dm, &buf);
    if (!s.ok()) {
      r.error = std::string("Draco encode (") + kVariantName[v] + "): " + s.error_msg_string();
      return r;
    }
    r.bytes[v] = buf.size();
    if (v == kPos && buf.size() > 8) r.method = (unsigned char)buf.data()[8];
    if (v != kBoth) continue;
    draco::DecoderBuffer in;
    in.Init(buf.data(), buf.size());
    draco::Decoder dec;
    auto so = dec.DecodeMeshFromBuffer(&in);
    if (!so.ok()) {
      r.error = "Draco decode: " + so.status().error_msg_string();
      return r;
    }
    std::unique_ptr<draco::Mesh> out = std::move(so).value();
    r.points_out = out->num_points();
    check_draco(*out, meshes[v], kept, cfg, r);
  }
  return r;
}

// ---------------------------------------------------------------------------------------

struct BitsRow {
  int bits = 0;
  StrataResult strata;
  std::vector<DracoResult> draco;  // one per speed
};

struct Row {
  std::string name;
  std::string colors;  // "synthetic" or "file"
  std::string error;
  size_t in_vertices = 0, triangles = 0;  // triangles: coded (no repeated index)
  bool in_medians = true;
  std::vector<BitsRow> per_bits;

  const BitsRow* at(int bits) const {
    for (const auto& b : per_bits)
      if (b.bits == bits) return &b;
    return nullptr;
  }
};

// Attribute cost in bits per vertex: (with - without) * 8 / V.
double cost_bpv(size_t with, size_t without, size_t V) {
  return V ? 8.0 * ((double)with - (double)without) / (double)V : NAN;
}
double ratio(double a, double b) { return b > 0 && std::isfinite(a) ? a / b : NAN; }

struct Costs {
  double normals = NAN, colors = NAN, both = NAN, total = NAN;  // b/v; total: whole stream
  double normals_coded = NAN;  // Strata with --coarse-normals coded (Draco: its normals again)
};
Costs strata_costs(const BitsRow& b) {
  const auto& s = b.strata;
  Costs c;
  c.normals = cost_bpv(s.bytes[kNormals], s.bytes[kPos], s.vertices);
  c.colors = cost_bpv(s.bytes[kColors], s.bytes[kPos], s.vertices);
  c.both = cost_bpv(s.bytes[kBoth], s.bytes[kPos], s.vertices);
  c.total = cost_bpv(s.bytes[kBoth], 0, s.vertices);
  c.normals_coded = cost_bpv(s.coded_bytes, s.bytes[kPos], s.vertices);
  return c;
}
Costs draco_costs(const BitsRow& b, size_t d) {
  const auto& x = b.draco[d];
  const size_t V = b.strata.vertices;
  Costs c;
  c.normals = cost_bpv(x.bytes[kNormals], x.bytes[kPos], V);
  c.colors = cost_bpv(x.bytes[kColors], x.bytes[kPos], V);
  c.both = cost_bpv(x.bytes[kBoth], x.bytes[kPos], V);
  c.total = cost_bpv(x.bytes[kBoth], 0, V);
  c.normals_coded = c.normals;
  return c;
}
bool bits_ok(const BitsRow& b) {
  if (!b.strata.error.empty()) return false;
  for (const auto& d : b.draco)
    if (!d.error.empty()) return false;
  return true;
}

std::string fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

const char* method_name(int m) { return m == 0 ? "seq" : m == 1 ? "eb" : "?"; }

std::string markdown(const std::vector<Row>& rows, const Config& cfg) {
  std::ostringstream o;
  const auto& sp = cfg.speeds;
  o << "# Vertex attributes: Strata vs Draco\n\n";
  o << "Each mesh is coded four times by each codec: positions only, + normals, + colors, + both. "
       "The **attribute cost** is (bytes with it) − (bytes without it) at the same settings, in bits per "
       "vertex (b/v; the vertices Strata codes, the same divisor for Draco). Totals are the whole "
       "stream with positions, normals and colors.\n\n";
  o << "- **Normals**: computed from each mesh's own geometry, the area-weighted sum of its triangles' "
       "normals at each vertex, normalized (what an importer computes); octahedral, **"
    << cfg.normal_bits
    << " bits** per component for both codecs (Strata's grid has 2^bits values per component, Draco's "
       "2^bits − 1).\n";
  o << "- **Colors**: RGB, **" << cfg.color_bits
    << " bits** per component on [0, 1] for both codecs (q = round(c · (2^bits − 1)); Draco through "
       "`SetAttributeExplicitQuantization(COLOR, bits, origin 0, range 1)`"
    << (cfg.draco_color_u8 ? "; this run: `--draco-color-u8`, Draco gets them as normalized uint8 round(255 c) instead"
                           : "")
    << "). The corpus has no real color "
       "data, so they come from a smooth function of the position: "
    << kColorFormula
    << ". The one real case, dino's file colors (RGBA, one constant gray), is the row \"dino (file "
       "colors)\", shown but left out of the medians.\n";
  o << "- **Positions**: " ;
  for (size_t i = 0; i < cfg.bits.size(); ++i) o << (i ? ", " : "") << cfg.bits[i];
  o << " bits, the same for both codecs.\n";
  o << "- **Strata**: default progressive options (`strata::encode`, `verify = false`); "
       "`attribute_bytes` is Strata's own count of its attribute sections and descriptor (the marginal "
       "cost also holds the 4-byte `geom_bytes` field every level packet gains). One decode per mesh and "
       "bit count (+ both) is checked: triangles, positions, colors and normals (in octahedral "
       "coordinates) within half a quantization step of the input. Normals are coded in the last level, for "
       "every vertex (format 2.3, the default); the coarser levels show normals the decoder computes from "
       "their own surface. **`--coarse-normals coded`** codes each vertex's input normal in the level "
       "that brings it instead, so coarse levels show the input's normals: its cost is the row and column "
       "of that name. \"Finest level\": the last level packet's attribute section per vertex it brings "
       "(about half the vertices; they are predicted from the full mesh's stars, like a single-rate "
       "coder's, the others from coarser levels); for normals, of the `--coarse-normals coded` stream.\n";
  o << "- **Draco** 1.5.5, `draco::Encoder`: `SetAttributeQuantization` for POSITION and NORMAL, the "
       "explicit quantization above for COLOR, `SetSpeedOptions(s, s)` for s = ";
  for (size_t i = 0; i < sp.size(); ++i) o << (i ? ", " : "") << sp[i];
  o << " (0 is its best compression, 10 its fastest: sequential connectivity). Draco picks its "
       "attribute predictors from the speed. Its + both stream is decoded and checked: normals and "
       "colors present with one value per point, unit normals, colors in [0, 1], means as the input's.\n";
  o << "- **Ratios**: Strata / Draco (< 1: Strata is smaller), per mesh; the summary gives the median of "
       "the per-mesh ratios, and the medians of the b/v values, over the meshes with synthetic colors.\n\n";

  // Summary.
  o << "## Summary: medians over the " ;
  size_t nmed = 0;
  for (const auto& r : rows) nmed += r.in_medians && r.error.empty();
  o << nmed << " meshes\n\n";
  o << "| position bits | quantity | Strata |";
  for (int s : sp) o << " Draco s" << s << " |";
  for (int s : sp) o << " Strata / s" << s << " |";
  o << "\n|--:|---|--:|";
  for (size_t i = 0; i < 2 * sp.size(); ++i) o << "--:|";
  o << "\n";
  for (int bits : cfg.bits) {
    const char* names[] = {"normals b/v", "colors b/v", "normals + colors b/v", "total b/v (positions + both)",
                           "normals b/v, Strata `--coarse-normals coded`"};
    for (int q = 0; q < 5; ++q) {
      std::vector<double> sv;
      std::vector<std::vector<double>> dv(sp.size()), rv(sp.size());
      for (const auto& r : rows) {
        if (!r.in_medians || !r.error.empty()) continue;
        const BitsRow* b = r.at(bits);
        if (!b || !bits_ok(*b)) continue;
        Costs s = strata_costs(*b);
        double sq[] = {s.normals, s.colors, s.both, s.total, s.normals_coded};
        sv.push_back(sq[q]);
        for (size_t d = 0; d < sp.size(); ++d) {
          Costs c = draco_costs(*b, d);
          double dq[] = {c.normals, c.colors, c.both, c.total, c.normals_coded};
          dv[d].push_back(dq[q]);
          rv[d].push_back(ratio(sq[q], dq[q]));
        }
      }
      o << "| " << bits << " | " << names[q] << " | " << fmt("%.2f", median(sv)) << " |";
      for (size_t d = 0; d < sp.size(); ++d) o << " " << fmt("%.2f", median(dv[d])) << " |";
      for (size_t d = 0; d < sp.size(); ++d) o << " " << fmt("%.3f", median(rv[d])) << " |";
      o << "\n";
    }
    // Strata's own section count.
    std::vector<double> av;
    for (const auto& r : rows) {
      if (!r.in_medians || !r.error.empty()) continue;
      const BitsRow* b = r.at(bits);
      if (b && bits_ok(*b)) av.push_back(cost_bpv(b->strata.attr_bytes[kBoth], 0, b->strata.vertices));
    }
    o << "| " << bits << " | Strata `attribute_bytes` (both) b/v | " << fmt("%.2f", median(av)) << " |";
    for (size_t i = 0; i < 2 * sp.size(); ++i) o << " |";
    o << "\n";
    for (int q = 0; q < 2; ++q) {
      const Variant var = q == 0 ? kNormals : kColors;
      std::vector<double> lv;
      for (const auto& r : rows) {
        if (!r.in_medians || !r.error.empty()) continue;
        const BitsRow* b = r.at(bits);
        if (b && bits_ok(*b))
          lv.push_back(q == 0 ? cost_bpv(b->strata.coded_last_attr_bytes, 0, b->strata.coded_last_added)
                              : cost_bpv(b->strata.last_attr_bytes[var], 0, b->strata.last_added[var]));
      }
      o << "| " << bits << " | Strata " << (q == 0 ? "normals (`--coarse-normals coded`)" : "colors")
        << " b/v in the finest level | "
        << fmt("%.2f", median(lv)) << " |";
      for (size_t i = 0; i < 2 * sp.size(); ++i) o << " |";
      o << "\n";
    }
  }
  size_t exact = 0, checked = 0, dok = 0, dchecked = 0;
  for (const auto& r : rows)
    for (const auto& b : r.per_bits) {
      ++checked;
      exact += b.strata.exact();
      for (const auto& d : b.draco) {
        ++dchecked;
        dok += d.error.empty() && d.attrs_ok;
      }
    }
  o << "\nStrata decodes exact (triangles, positions, colors, normals within half a step): " << exact << " / "
    << checked << ". Draco decodes with sane attributes: " << dok << " / " << dchecked << ".\n";

  // Per bit count: totals, normals, colors.
  for (int bits : cfg.bits) {
    o << "\n## " << bits << "-bit positions\n\n### Total bytes (positions + normals + colors)\n\n";
    o << "| mesh | vertices | triangles | Strata levels | Strata pos only B | Strata B | Strata `attribute_bytes` |";
    for (int s : sp) o << " Draco s" << s << " B |";
    for (int s : sp) o << " Strata / s" << s << " |";
    o << "\n|---|--:|--:|--:|--:|--:|--:|";
    for (size_t i = 0; i < 2 * sp.size(); ++i) o << "--:|";
    o << "\n";
    for (const auto& r : rows) {
      const BitsRow* b = r.at(bits);
      if (!r.error.empty() || !b || !bits_ok(*b)) {
        o << "| " << r.name << " | error: " << (!r.error.empty() ? r.error : !b ? "not run" : !b->strata.error.empty() ? b->strata.error : "Draco") << " |\n";
        continue;
      }
      const auto& s = b->strata;
      o << "| " << r.name << " | " << s.vertices << " | " << r.triangles << " | " << s.levels << " | " << s.bytes[kPos]
        << " | " << s.bytes[kBoth] << " | " << s.attr_bytes[kBoth] << " |";
      for (const auto& d : b->draco) o << " " << d.bytes[kBoth] << " |";
      for (const auto& d : b->draco) o << " " << fmt("%.3f", ratio((double)s.bytes[kBoth], (double)d.bytes[kBoth])) << " |";
      o << "\n";
    }
    for (int q = 0; q < 2; ++q) {
      const Variant var = q == 0 ? kNormals : kColors;
      o << "\n### " << (q == 0 ? "Normals" : "Colors") << ", b/v ((bytes with " << (q == 0 ? "normals" : "colors")
        << " − positions only) · 8 / vertices)\n\n";
      o << "| mesh | Strata | Strata `attribute_bytes` b/v |"
        << (q == 0 ? " Strata `--coarse-normals coded` | its" : " Strata") << " finest level: its new vertices % | b/v there |";
      for (int s : sp) o << " Draco s" << s << " |";
      for (int s : sp) o << " Strata / s" << s << " |";
      o << (q == 0 ? "\n|---|--:|--:|--:|--:|--:|" : "\n|---|--:|--:|--:|--:|");
      for (size_t i = 0; i < 2 * sp.size(); ++i) o << "--:|";
      o << "\n";
      for (const auto& r : rows) {
        const BitsRow* b = r.at(bits);
        if (!r.error.empty() || !b || !bits_ok(*b)) continue;
        Costs s = strata_costs(*b);
        double sv = q == 0 ? s.normals : s.colors;
        const auto& st = b->strata;
        // Normals: the finest level of the --coarse-normals coded stream (the default's last
        // level holds every vertex's normal).
        const size_t added = q == 0 ? st.coded_last_added : st.last_added[var];
        const size_t last_bytes = q == 0 ? st.coded_last_attr_bytes : st.last_attr_bytes[var];
        o << "| " << r.name << " | " << fmt("%.2f", sv) << " | " << fmt("%.2f", cost_bpv(st.attr_bytes[var], 0, st.vertices))
          << " | ";
        if (q == 0) o << fmt("%.2f", s.normals_coded) << " | ";
        o << fmt("%.1f", st.vertices ? 100.0 * (double)added / (double)st.vertices : NAN) << " | "
          << fmt("%.2f", cost_bpv(last_bytes, 0, added)) << " |";
        std::vector<double> dv;
        for (size_t d = 0; d < sp.size(); ++d) {
          Costs c = draco_costs(*b, d);
          dv.push_back(q == 0 ? c.normals : c.colors);
          o << " " << fmt("%.2f", dv.back()) << " |";
        }
        for (double x : dv) o << " " << fmt("%.3f", ratio(sv, x)) << " |";
        o << "\n";
      }
    }
  }

  // Checks.
  o << "\n## Checks\n\nStrata: worst decoded error in quantization steps (positions, colors, normals in octahedral "
       "coordinates), over the vertices, of the + both stream. Draco: method (eb edgebreaker, seq "
       "sequential), points after the round trip (edgebreaker splits non-manifold vertices) and the "
       "attribute check.\n\n";
  o << "| mesh | bits | Strata triangles | positions | colors | normals |";
  for (int s : sp) o << " Draco s" << s << " |";
  o << "\n|---|--:|---|--:|--:|--:|";
  for (size_t i = 0; i < sp.size(); ++i) o << "---|";
  o << "\n";
  for (const auto& r : rows)
    for (const auto& b : r.per_bits) {
      const auto& s = b.strata;
      o << "| " << r.name << " | " << b.bits << " | "
        << (!s.error.empty() ? "error: " + s.error : s.tris_exact ? std::string("exact") : std::string("DIFFER")) << " | "
        << fmt("%.3f", s.pos_err) << " | " << fmt("%.3f", s.color_err) << " | " << fmt("%.3f", s.normal_err) << " |";
      for (const auto& d : b.draco) {
        if (!d.error.empty()) o << " error: " << d.error << " |";
        else
          o << " " << method_name(d.method) << ", " << r.in_vertices << " → " << d.points_out << ", "
            << (d.attrs_ok ? "ok" : d.check_note) << " |";
      }
      o << "\n";
    }
  bool noted = false;
  for (const auto& r : rows)
    for (const auto& b : r.per_bits)
      if (!b.strata.notes.empty() && b.bits == cfg.bits.front()) {
        if (!noted) o << "\nStrata encoder notes (+ both, " << b.bits << " bits):\n\n";
        noted = true;
        for (const auto& n : b.strata.notes) o << "- " << r.name << ": " << n << "\n";
      }
  return o.str();
}

std::string csv_field(std::string s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

std::string csv(const std::vector<Row>& rows, const Config& cfg) {
  std::ostringstream o;
  o << "mesh,colors,in_medians,error,vertices,triangles,position_bits,normal_bits,color_bits";
  for (const char* v : kVariantName) o << ",strata_bytes_" << v;
  for (const char* v : kVariantName) o << ",strata_attribute_bytes_" << v;
  o << ",strata_levels,strata_normals_bpv,strata_colors_bpv,strata_both_bpv,strata_total_bpv,strata_exact,"
       "strata_position_err_steps,strata_color_err_steps,strata_normal_err_steps,strata_finest_new_vertices,"
       "strata_finest_normal_bytes,strata_finest_color_bytes";
  for (int s : cfg.speeds) {
    std::string p = ",draco_s" + std::to_string(s) + "_";
    o << p << "error" << p << "method";
    for (const char* v : kVariantName) o << p << "bytes_" << v;
    o << p << "normals_bpv" << p << "colors_bpv" << p << "both_bpv" << p << "total_bpv" << p << "points_out" << p
      << "attrs_ok" << p << "total_ratio" << p << "normals_ratio" << p << "colors_ratio";
  }
  o << "\n";
  auto num = [](double v) { return std::isfinite(v) ? fmt("%.4f", v) : std::string(); };
  for (const auto& r : rows)
    for (const auto& b : r.per_bits) {
      const auto& s = b.strata;
      std::string err = !r.error.empty() ? r.error : s.error;
      o << csv_field(r.name) << "," << r.colors << "," << (r.in_medians ? 1 : 0) << "," << csv_field(err) << ","
        << s.vertices << "," << r.triangles << "," << b.bits << "," << cfg.normal_bits << "," << cfg.color_bits;
      for (int v = 0; v < kVariants; ++v) o << "," << s.bytes[v];
      for (int v = 0; v < kVariants; ++v) o << "," << s.attr_bytes[v];
      Costs sc = strata_costs(b);
      o << "," << s.levels << "," << num(sc.normals) << "," << num(sc.colors) << "," << num(sc.both) << ","
        << num(sc.total) << "," << (s.exact() ? 1 : 0) << "," << num(s.pos_err) << "," << num(s.color_err) << ","
        << num(s.normal_err) << "," << s.last_added[kBoth] << "," << s.last_attr_bytes[kNormals] << ","
        << s.last_attr_bytes[kColors];
      for (size_t d = 0; d < b.draco.size(); ++d) {
        const auto& x = b.draco[d];
        Costs c = draco_costs(b, d);
        o << "," << csv_field(x.error) << "," << method_name(x.method);
        for (int v = 0; v < kVariants; ++v) o << "," << x.bytes[v];
        o << "," << num(c.normals) << "," << num(c.colors) << "," << num(c.both) << "," << num(c.total) << ","
          << x.points_out << "," << (x.attrs_ok ? 1 : 0) << "," << num(ratio(sc.total, c.total)) << ","
          << num(ratio(sc.normals, c.normals)) << "," << num(ratio(sc.colors, c.colors));
      }
      o << "\n";
    }
  return o.str();
}

bool parse_list(const char* v, int lo, int hi, std::vector<int>& out) {
  out.clear();
  std::stringstream ss(v);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) return false;
    int x = std::atoi(item.c_str());
    if (x < lo || x > hi) return false;
    out.push_back(x);
  }
  return !out.empty();
}

int usage() {
  std::cerr << "usage: strata_bench_attributes DIR [--bits LIST] [--normal-bits N] [--color-bits N]\n"
               "                               [--draco-speed LIST] [--draco-color-u8] [--csv FILE] [--md FILE]\n"
               "  --bits LIST        position bits, 8..16, comma-separated (default 10,12,14)\n"
               "  --normal-bits N    octahedral normal bits, 2..16 (default 10), both codecs\n"
               "  --color-bits N     color bits per component, 1..16 (default 8), both codecs\n"
               "  --draco-speed L    Draco speeds (encode = decode), comma-separated (default 0,7,10)\n"
               "  --draco-color-u8   Draco gets colors as normalized uint8 (glTF's layout) instead of\n"
               "                     floats with explicit quantization (needs --color-bits 8)\n";
  return 2;
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f) std::cerr << "strata_bench_attributes: cannot write " << path << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir, csv_path, md_path;
  Config cfg;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--bits" && (v = value())) {
      if (!parse_list(v, 8, 16, cfg.bits)) return usage();
    } else if (a == "--draco-speed" && (v = value())) {
      if (!parse_list(v, 0, 10, cfg.speeds)) return usage();
    } else if (a == "--normal-bits" && (v = value())) cfg.normal_bits = std::atoi(v);
    else if (a == "--color-bits" && (v = value())) cfg.color_bits = std::atoi(v);
    else if (a == "--draco-color-u8") cfg.draco_color_u8 = true;
    else if (a == "--csv" && (v = value())) csv_path = v;
    else if (a == "--md" && (v = value())) md_path = v;
    else if (!a.empty() && a[0] != '-' && dir.empty()) dir = a;
    else return usage();
  }
  if (dir.empty() || cfg.normal_bits < 2 || cfg.normal_bits > 16 || cfg.color_bits < 1 || cfg.color_bits > 16 ||
      (cfg.draco_color_u8 && cfg.color_bits != 8))
    return usage();

  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return (char)std::tolower(c); });
    if (e.is_regular_file() && ext == ".off") files.push_back(e.path().string());
  }
  if (ec || files.empty()) {
    std::cerr << "strata_bench_attributes: " << dir << ": " << (ec ? ec.message() : "no .off files") << "\n";
    return 1;
  }
  std::sort(files.begin(), files.end());

  std::vector<Row> rows;
  for (const auto& f : files) {
    const std::string name = std::filesystem::path(f).stem().string();
    strata::Mesh loaded;
    std::string err;
    try {
      loaded = strata::load_mesh(f);
    } catch (const std::exception& e) {
      err = e.what();
    }
    // The synthetic-color run of every mesh, then the file's own colors when it has per-vertex ones.
    for (int pass = 0; pass < 2; ++pass) {
      Row row;
      row.name = pass == 0 ? name : name + " (file colors)";
      row.colors = pass == 0 ? "synthetic" : "file";
      row.in_medians = pass == 0;
      row.error = err;
      if (pass == 1 && (!err.empty() || !loaded.colors.present() || loaded.colors.per_corner())) break;
      if (err.empty()) {
        row.in_vertices = loaded.vertex_count();
        for (size_t t = 0; t < loaded.triangle_count(); ++t) {
          const uint32_t* x = &loaded.triangles[3 * t];
          row.triangles += x[0] != x[1] && x[1] != x[2] && x[0] != x[2];
        }
        strata::Attribute normals, colors;
        normals.components = 3;
        normals.values = vertex_normals(loaded);
        if (pass == 0) {
          colors.components = 3;
          colors.values = synthetic_colors(loaded);
        } else {
          colors.components = loaded.colors.components;
          colors.values = loaded.colors.values;
        }
        strata::Mesh meshes[kVariants];
        for (int v = 0; v < kVariants; ++v) meshes[v] = with_attributes(loaded, (Variant)v, normals, colors);
        std::cerr << "  " << row.name << " ..." << std::flush;
        for (int bits : cfg.bits) {
          BitsRow b;
          b.bits = bits;
          b.strata = run_strata(meshes, bits, cfg);
          for (int s : cfg.speeds) b.draco.push_back(run_draco(meshes, bits, s, cfg));
          row.per_bits.push_back(std::move(b));
        }
        std::cerr << " done\n";
      }
      rows.push_back(std::move(row));
    }
  }

  int status = 0;
  for (const auto& r : rows) {
    if (!r.error.empty()) {
      std::cerr << "strata_bench_attributes: " << r.name << ": " << r.error << "\n";
      status = 3;
    }
    for (const auto& b : r.per_bits) {
      if (!b.strata.exact()) {
        std::cerr << "strata_bench_attributes: " << r.name << " " << b.bits << " bits: Strata round trip "
                  << (b.strata.error.empty() ? "not exact" : b.strata.error) << "\n";
        status = 3;
      }
      for (const auto& d : b.draco)
        if (!d.error.empty() || !d.attrs_ok) {
          std::cerr << "strata_bench_attributes: " << r.name << " " << b.bits << " bits, Draco s" << d.speed << ": "
                    << (d.error.empty() ? d.check_note : d.error) << "\n";
          status = 3;
        }
    }
  }
  std::string md = markdown(rows, cfg);
  std::cout << md;
  if (!md_path.empty()) write_file(md_path, md);
  if (!csv_path.empty()) write_file(csv_path, csv(rows, cfg));
  return status;
}
