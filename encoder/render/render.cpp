// Pictures of a stream's levels: decode through the public decoder API, rasterize each level
// with a z-buffer and Lambert shading, label each panel, place the panels side by side.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>

#include "render.hpp"
#include "strata/decoder.h"

namespace strata::render {

std::vector<uint32_t> parse_levels(const std::string& spec, uint32_t level_count) {
  if (level_count == 0) throw std::runtime_error("the stream has no levels");
  const std::string range = "the stream has " + std::to_string(level_count) + " level" +
                            (level_count == 1 ? "" : "s") + ", 0 to " + std::to_string(level_count - 1);
  std::vector<uint32_t> out;
  if (spec == "all") {
    for (uint32_t k = 0; k < level_count; ++k) out.push_back(k);
    return out;
  }
  size_t start = 0;
  while (true) {
    const size_t comma = spec.find(',', start);
    const std::string tok = spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    uint32_t k = 0;
    if (tok == "last") {
      k = level_count - 1;
    } else {
      if (tok.empty() || tok.size() > 9 || tok.find_first_not_of("0123456789") != std::string::npos)
        throw std::runtime_error("--levels takes \"all\" or a comma-separated list of level numbers and \"last\" "
                                 "(e.g. 0,2,last), got '" + spec + "'");
      k = (uint32_t)std::strtoul(tok.c_str(), nullptr, 10);
      if (k >= level_count) throw std::runtime_error("--levels: there is no level " + tok + " (" + range + ")");
    }
    if (std::find(out.begin(), out.end(), k) != out.end())
      throw std::runtime_error("--levels: level " + std::to_string(k) + " is listed twice in '" + spec + "'");
    out.push_back(k);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::vector<LevelMesh> decode_levels(const uint8_t* data, size_t size, const std::vector<uint32_t>& levels) {
  strata_header h;
  size_t need = 0, ws_size = 0;
  strata_status s = strata_peek_header(data, size, &h, &need);
  if (s == STRATA_NEED_INPUT) s = STRATA_E_TRUNCATED;
  if (s == STRATA_OK) s = strata_workspace_size(&h, &ws_size);
  if (s != STRATA_OK) throw std::runtime_error(std::string("not a valid Strata stream: ") + strata_status_name(s));
  std::unique_ptr<void, decltype(&std::free)> ws(
      std::aligned_alloc(STRATA_WORKSPACE_ALIGN, (ws_size + STRATA_WORKSPACE_ALIGN - 1) / STRATA_WORKSPACE_ALIGN *
                                                     STRATA_WORKSPACE_ALIGN),
      &std::free);
  if (!ws) throw std::runtime_error("cannot allocate the decoder workspace (" + std::to_string(ws_size) + " bytes)");
  std::vector<LevelMesh> out;
  for (uint32_t k : levels) {
    LevelMesh m;
    m.positions.resize(3 * (size_t)h.output_vertex_count);
    m.indices.resize(3 * (size_t)h.triangle_count);
    strata_mesh_view v{};
    v.positions = m.positions.data();
    v.vertex_capacity = h.output_vertex_count;
    v.indices = m.indices.data();
    v.index_size = 4;
    v.triangle_capacity = h.triangle_count;
    if (h.flags & STRATA_FLAG_UVS) {
      m.uvs.resize(2 * (size_t)h.output_vertex_count);
      v.uvs = m.uvs.data();
    }
    if (h.flags & STRATA_FLAG_NORMALS) {
      m.normals.resize(3 * (size_t)h.output_vertex_count);
      v.normals = m.normals.data();
      m.parent_normals.resize(3 * (size_t)h.output_vertex_count);
      v.parent_normals = m.parent_normals.data();
    }
    m.parents.resize(3 * (size_t)h.output_vertex_count);
    v.parent_positions = m.parents.data();
    strata_decode_options o{k, 0};
    strata_decode_result r{};
    s = strata_decode_ex(data, size, ws.get(), ws_size, &o, &v, nullptr, &r);
    if (s != STRATA_OK)
      throw std::runtime_error("level " + std::to_string(k) + ": " + strata_status_name(s));
    if (r.level != k)
      throw std::runtime_error("level " + std::to_string(k) + ": the decoder gave level " + std::to_string(r.level));
    m.level = k;
    m.vertices = v.vertex_count;
    m.triangles = v.triangle_count;
    m.bytes = r.bytes_used;
    m.stream_bytes = size;
    m.positions.resize(3 * (size_t)v.vertex_count);
    m.indices.resize(3 * (size_t)v.triangle_count);
    if (!m.uvs.empty()) m.uvs.resize(2 * (size_t)v.vertex_count);
    if (!m.normals.empty()) m.normals.resize(3 * (size_t)v.vertex_count);
    if (!m.parent_normals.empty()) m.parent_normals.resize(3 * (size_t)v.vertex_count);
    m.parents.resize(3 * (size_t)v.vertex_count);
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<double> parse_morph(const std::string& spec) {
  std::vector<double> out;
  size_t start = 0;
  while (true) {
    const size_t comma = spec.find(',', start);
    const std::string tok = spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    // Decimal digits with at most one point (no sign, exponent, space or hex).
    const bool plain = !tok.empty() && tok.find_first_not_of("0123456789.") == std::string::npos &&
                       tok.find('.') == tok.rfind('.') && tok != ".";
    const double t = plain ? std::strtod(tok.c_str(), nullptr) : -1;
    if (!plain || !(t >= 0 && t <= 1))
      throw std::runtime_error("--morph takes a comma-separated list of numbers from 0 to 1 (e.g. 0,0.5,1), got '" +
                               spec + "'");
    out.push_back(t);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

LevelMesh geomorph(const LevelMesh& m, double t) {
  LevelMesh g = m;
  g.morph = t;
  const float f = (float)t;
  // (1 - t) p + t x: exactly the parent at 0 and the position at 1.
  for (size_t i = 0; i < g.positions.size(); ++i) g.positions[i] = (1 - f) * m.parents[i] + f * m.positions[i];
  if (!m.parent_normals.empty() && f == 0) g.normals = m.parent_normals;
  if (!m.parent_normals.empty() && f > 0 && f < 1)  // (at 1 the level's own)
    for (size_t i = 0; i + 2 < g.normals.size(); i += 3) {
      float n[3], len2 = 0;
      for (int k = 0; k < 3; ++k) {
        n[k] = (1 - f) * m.parent_normals[i + k] + f * m.normals[i + k];
        len2 += n[k] * n[k];
      }
      const float inv = len2 > 0 ? 1.0f / std::sqrt(len2) : 0.0f;
      for (int k = 0; k < 3; ++k) g.normals[i + k] = n[k] * inv;
    }
  return g;
}

namespace {

constexpr int kDefaultPanelW = 320, kDefaultMeshH = 320;
constexpr int kLabelLines = 3;
constexpr int kSuper = 2;  // supersampling factor of the mesh area (box-filtered down)
constexpr Rgb kInk{40, 40, 48}, kRule{200, 200, 205}, kEdge{30, 34, 44};
constexpr double kBase[3] = {0.80, 0.74, 0.62};  // surface color (linear weights of 255)

int scale_for(int panel_w) { return std::clamp(panel_w / 140, 1, 4); }
constexpr int kLinePitch = kCellH + 2;  // label line spacing, at scale 1
int label_height(int scale) { return kLabelLines * kLinePitch * scale + 4 * scale; }

struct V3 {
  double x, y, z;
};
V3 sub(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 unit(V3 a) {
  double n = std::sqrt(dot(a, a));
  return n > 0 ? V3{a.x / n, a.y / n, a.z / n} : V3{0, 0, 0};
}

// Orthographic camera: view space x right, y up, z towards the viewer.
struct Camera {
  V3 center{0, 0, 0}, right{1, 0, 0}, up{0, 1, 0}, back{0, 0, 1};
  double scale = 1, ox = 0, oy = 0;  // screen = (ox + scale * x, oy - scale * y), in supersampled pixels
  V3 view(const float* p) const {
    V3 d = sub({p[0], p[1], p[2]}, center);
    return {dot(d, right), dot(d, up), dot(d, back)};
  }
};

Camera make_camera(const LevelMesh& finest, const RenderOptions& o, int w, int h) {
  Camera c;
  const double pi = 3.14159265358979323846;
  const double az = o.azimuth * pi / 180, el = o.elevation * pi / 180;
  c.back = {std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};
  c.right = unit(cross({0, 1, 0}, c.back));
  c.up = cross(c.back, c.right);
  V3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < finest.positions.size(); i += 3) {
    const float* p = &finest.positions[i];
    lo = {std::min(lo.x, (double)p[0]), std::min(lo.y, (double)p[1]), std::min(lo.z, (double)p[2])};
    hi = {std::max(hi.x, (double)p[0]), std::max(hi.y, (double)p[1]), std::max(hi.z, (double)p[2])};
  }
  if (!(lo.x <= hi.x)) return c;
  c.center = {(lo.x + hi.x) / 2, (lo.y + hi.y) / 2, (lo.z + hi.z) / 2};
  // The box's corners on the screen plane.
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (int k = 0; k < 8; ++k) {
    float p[3] = {(float)(k & 1 ? hi.x : lo.x), (float)(k & 2 ? hi.y : lo.y), (float)(k & 4 ? hi.z : lo.z)};
    V3 v = c.view(p);
    x0 = std::min(x0, v.x), x1 = std::max(x1, v.x), y0 = std::min(y0, v.y), y1 = std::max(y1, v.y);
  }
  const double margin = 0.05 * std::min(w, h);
  const double sx = (x1 - x0) > 0 ? (w - 2 * margin) / (x1 - x0) : INFINITY;
  const double sy = (y1 - y0) > 0 ? (h - 2 * margin) / (y1 - y0) : INFINITY;
  c.scale = std::min(sx, sy);
  if (!std::isfinite(c.scale) || c.scale <= 0) c.scale = 1;
  c.ox = w / 2.0 - c.scale * (x0 + x1) / 2;
  c.oy = h / 2.0 + c.scale * (y0 + y1) / 2;
  return c;
}

// A fixed light from the upper left, in front; two-sided (the meshes need not be oriented).
double lambert(V3 n) {
  static const V3 light = unit({-0.45, 0.6, 0.66});
  n = unit(n);
  return 0.12 + 0.68 * std::fabs(dot(n, light)) + 0.2 * std::fabs(n.z);
}

Rgb shade(double i) {
  auto ch = [&](double b) { return (uint8_t)std::clamp((int)std::lround(255 * b * i), 0, 255); };
  return {ch(kBase[0]), ch(kBase[1]), ch(kBase[2])};
}

// Rasterizes one level into a w x h image (supersampled pixels). Fixed-point vertices (4
// sub-pixel bits), integer edge functions with a top-left rule, a float z-buffer.
Image rasterize(const LevelMesh& m, const Camera& cam, const RenderOptions& o, int w, int h) {
  Image img(w, h, kBackground);
  std::vector<float> zbuf((size_t)w * h, -INFINITY);
  const size_t V = m.positions.size() / 3, T = m.indices.size() / 3;
  std::vector<V3> vv(V);
  std::vector<std::array<int64_t, 2>> fx(V);
  for (size_t i = 0; i < V; ++i) {
    vv[i] = cam.view(&m.positions[3 * i]);
    fx[i] = {(int64_t)std::llround((cam.ox + cam.scale * vv[i].x) * 16),
             (int64_t)std::llround((cam.oy - cam.scale * vv[i].y) * 16)};
  }
  std::vector<double> vshade;
  const bool given = o.stream_normals && m.normals.size() == 3 * V;
  if (given) {
    // The stream's normals, turned into view space like the positions.
    vshade.resize(V);
    for (size_t i = 0; i < V; ++i) {
      const float* n = &m.normals[3 * i];
      vshade[i] = lambert({dot({n[0], n[1], n[2]}, cam.right), dot({n[0], n[1], n[2]}, cam.up), dot({n[0], n[1], n[2]}, cam.back)});
    }
  } else if (o.smooth) {
    std::vector<V3> vn(V, V3{0, 0, 0});
    for (size_t t = 0; t < T; ++t) {
      const uint32_t* f = &m.indices[3 * t];
      V3 n = cross(sub(vv[f[1]], vv[f[0]]), sub(vv[f[2]], vv[f[0]]));  // area-weighted
      for (int k = 0; k < 3; ++k) vn[f[k]] = {vn[f[k]].x + n.x, vn[f[k]].y + n.y, vn[f[k]].z + n.z};
    }
    vshade.resize(V);
    for (size_t i = 0; i < V; ++i) vshade[i] = lambert(vn[i]);
  }
  const double edge_px = 0.7 * kSuper;  // edge overlay half-width, supersampled pixels
  const bool checker = o.uv_checker > 0 && m.uvs.size() == 2 * V;
  for (size_t t = 0; t < T; ++t) {
    uint32_t f[3] = {m.indices[3 * t], m.indices[3 * t + 1], m.indices[3 * t + 2]};
    if (f[0] >= V || f[1] >= V || f[2] >= V) continue;
    auto E = [&](uint32_t a, uint32_t b, int64_t px, int64_t py) {
      return (fx[b][0] - fx[a][0]) * (py - fx[a][1]) - (fx[b][1] - fx[a][1]) * (px - fx[a][0]);
    };
    int64_t area = E(f[0], f[1], fx[f[2]][0], fx[f[2]][1]);
    if (area == 0) continue;
    if (area < 0) std::swap(f[1], f[2]), area = -area;
    const double flat = lambert(cross(sub(vv[f[1]], vv[f[0]]), sub(vv[f[2]], vv[f[0]])));
    int64_t xmin = std::min({fx[f[0]][0], fx[f[1]][0], fx[f[2]][0]}), xmax = std::max({fx[f[0]][0], fx[f[1]][0], fx[f[2]][0]});
    int64_t ymin = std::min({fx[f[0]][1], fx[f[1]][1], fx[f[2]][1]}), ymax = std::max({fx[f[0]][1], fx[f[1]][1], fx[f[2]][1]});
    const int px0 = (int)std::max<int64_t>(0, (xmin - 8 + 15) / 16), px1 = (int)std::min<int64_t>(w - 1, (xmax - 8) / 16);
    const int py0 = (int)std::max<int64_t>(0, (ymin - 8 + 15) / 16), py1 = (int)std::min<int64_t>(h - 1, (ymax - 8) / 16);
    if (xmax < 0 || ymax < 0 || px0 > px1 || py0 > py1) continue;
    // Edge i is opposite vertex i: from f[(i+1)%3] to f[(i+2)%3].
    int64_t bias[3];
    double inv_len[3];
    for (int i = 0; i < 3; ++i) {
      const uint32_t a = f[(i + 1) % 3], b = f[(i + 2) % 3];
      const int64_t dx = fx[b][0] - fx[a][0], dy = fx[b][1] - fx[a][1];
      const bool top_left = dy > 0 || (dy == 0 && dx < 0);
      bias[i] = top_left ? 0 : -1;
      inv_len[i] = 1.0 / std::sqrt((double)dx * dx + (double)dy * dy);  // edge function -> 1/16 px
    }
    const double z[3] = {vv[f[0]].z, vv[f[1]].z, vv[f[2]].z};
    for (int py = py0; py <= py1; ++py) {
      const int64_t sy = (int64_t)py * 16 + 8;
      for (int px = px0; px <= px1; ++px) {
        const int64_t sx = (int64_t)px * 16 + 8;
        int64_t wgt[3];
        bool inside = true;
        for (int i = 0; i < 3 && inside; ++i) {
          wgt[i] = E(f[(i + 1) % 3], f[(i + 2) % 3], sx, sy);
          inside = wgt[i] + bias[i] >= 0;
        }
        if (!inside) continue;
        const double b0 = (double)wgt[0] / area, b1 = (double)wgt[1] / area, b2 = (double)wgt[2] / area;
        const float depth = (float)(b0 * z[0] + b1 * z[1] + b2 * z[2]);
        float& zb = zbuf[(size_t)py * w + px];
        if (!(depth > zb)) continue;
        zb = depth;
        double in = o.smooth || given ? b0 * vshade[f[0]] + b1 * vshade[f[1]] + b2 * vshade[f[2]] : flat;
        if (checker) {
          // The uv at this pixel (affine across the triangle), dark and light squares.
          const float* u0 = &m.uvs[2 * (size_t)f[0]];
          const float* u1 = &m.uvs[2 * (size_t)f[1]];
          const float* u2 = &m.uvs[2 * (size_t)f[2]];
          const double u = b0 * u0[0] + b1 * u1[0] + b2 * u2[0], v = b0 * u0[1] + b1 * u1[1] + b2 * u2[1];
          const long cu = (long)std::floor(u * o.uv_checker), cv = (long)std::floor(v * o.uv_checker);
          if ((cu + cv) & 1) in *= 0.45;
        }
        img.set(px, py, shade(in));
        if (o.edges) {
          // Distance to the nearest edge, in supersampled pixels (edge function / 16 / length * 16).
          double d = INFINITY;
          for (int i = 0; i < 3; ++i) d = std::min(d, (double)wgt[i] * inv_len[i] / 16.0);
          if (d < edge_px) img.blend(px, py, kEdge, 0.7 * (1 - d / edge_px) + 0.1);
        }
      }
    }
  }
  return img;
}

// Box filter, factor k.
Image downsample(const Image& src, int k) {
  Image out(src.width / k, src.height / k, kBackground);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      int s[3] = {0, 0, 0};
      for (int j = 0; j < k; ++j)
        for (int i = 0; i < k; ++i) {
          Rgb c = src.at(x * k + i, y * k + j);
          s[0] += c.r, s[1] += c.g, s[2] += c.b;
        }
      const int n = k * k;
      out.set(x, y, {(uint8_t)((s[0] + n / 2) / n), (uint8_t)((s[1] + n / 2) / n), (uint8_t)((s[2] + n / 2) / n)});
    }
  return out;
}

}  // namespace

Layout layout_for(int panels, int width, int height) {
  if (panels <= 0) throw std::runtime_error("no levels to draw");
  Layout l;
  l.panels = panels;
  if (width == 0 && height == 0) {
    width = kDefaultPanelW * panels;
    height = kDefaultMeshH + label_height(scale_for(kDefaultPanelW));
  }
  const int panel_w = width / panels;
  l.text_scale = scale_for(panel_w);
  l.label_h = label_height(l.text_scale);
  l.width = width;
  l.height = height;
  l.panel_h = height - l.label_h;
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192 || panel_w < 48 || l.panel_h < 48)
    throw std::runtime_error("--size " + std::to_string(width) + "x" + std::to_string(height) + " is too small or too large for " +
                             std::to_string(panels) + " panel(s): each needs at least 48 pixels across and 48 + " +
                             std::to_string(l.label_h) + " down, and the image at most 8192 either way");
  return l;
}

Image render_levels(const std::vector<LevelMesh>& levels, const RenderOptions& o) {
  const Layout l = layout_for((int)levels.size(), o.width, o.height);
  Image img(l.width, l.height, kBackground);
  // The camera is fitted to the finest level given: coarser levels' vertices are a subset of it.
  size_t finest = 0;
  for (size_t i = 0; i < levels.size(); ++i)
    if (levels[i].level > levels[finest].level) finest = i;
  for (int i = 0; i < l.panels; ++i) {
    const LevelMesh& m = levels[(size_t)i];
    const int x0 = l.x_of(i), pw = l.x_of(i + 1) - x0;
    const Camera cam = make_camera(levels[finest], o, pw * kSuper, l.panel_h * kSuper);
    img.paste(downsample(rasterize(m, cam, o, pw * kSuper, l.panel_h * kSuper), kSuper), x0, 0);
    // The label strip, drawn into the panel's own image so that long text is clipped.
    Image label(pw, l.label_h, kBackground);
    const int s = l.text_scale, pad = 3 * s;  // top and side margins
    const uint64_t pct = m.stream_bytes ? (uint64_t)std::llround(100.0 * (double)m.bytes / (double)m.stream_bytes) : 0;
    char t[32] = "";
    if (m.morph >= 0) std::snprintf(t, sizeof t, ", t = %g", m.morph);
    const std::string lines[kLabelLines] = {
        "level " + std::to_string(m.level) + t,
        thousands(m.triangles) + (m.triangles == 1 ? " triangle" : " triangles"),
        thousands(m.bytes) + " bytes (" + std::to_string(pct) + "%)"};
    for (int k = 0; k < kLabelLines; ++k) {
      const int tw = text_width(lines[k], s);
      draw_text(label, std::max(pad, (pw - tw) / 2), pad + k * kLinePitch * s, lines[k], kInk, s);
    }
    img.paste(label, x0, l.panel_h);
    if (i > 0) img.fill_rect(x0, 0, 1, l.height, kRule);
  }
  img.fill_rect(0, l.panel_h, l.width, 1, kRule);
  return img;
}

GeomorphPop geomorph_pop(const std::vector<LevelMesh>& levels, size_t k, int panel_w, int height) {
  if (k == 0 || k >= levels.size()) throw std::runtime_error("geomorph_pop: no level before level " + std::to_string(k));
  RenderOptions o;
  o.width = 3 * panel_w;
  o.height = height;
  const Layout l = layout_for(3, o.width, o.height);
  const Image img = render_levels({levels[k - 1], geomorph(levels[k], 0), levels[k]}, o);
  auto far = [](Rgb a, Rgb b) { return std::abs(a.r - b.r) > 3 || std::abs(a.g - b.g) > 3 || std::abs(a.b - b.b) > 3; };
  GeomorphPop p;
  for (int y = 0; y < l.panel_h; ++y)
    for (int x = 1; x < l.x_of(1) - 1; ++x) {  // (not the panels' dividing rules)
      const Rgb before = img.at(x, y);
      p.mesh += before != kBackground;
      p.at_start += far(before, img.at(l.x_of(1) + x, y));
      p.at_level += far(before, img.at(l.x_of(2) + x, y));
    }
  return p;
}

Image render_stream(const uint8_t* data, size_t size, const RenderOptions& o, std::vector<LevelMesh>* decoded) {
  strata_header h;
  size_t need = 0;
  strata_status s = strata_peek_header(data, size, &h, &need);
  if (s == STRATA_NEED_INPUT) s = STRATA_E_TRUNCATED;
  if (s != STRATA_OK) throw std::runtime_error(std::string("not a valid Strata stream: ") + strata_status_name(s));
  std::vector<LevelMesh> lv = decode_levels(data, size, parse_levels(o.levels, h.level_count));
  if (!o.morph.empty()) {  // each level once per geomorph parameter
    std::vector<LevelMesh> frames;
    for (const LevelMesh& m : lv)
      for (double t : o.morph) frames.push_back(geomorph(m, t));
    lv = std::move(frames);
  }
  Image img = render_levels(lv, o);
  if (decoded) *decoded = std::move(lv);
  return img;
}

}  // namespace strata::render
