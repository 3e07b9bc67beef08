// Encoder side of the vertex attributes: quantization and the per-level sections.
#include "attributes.hpp"
#include "byteform.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "conn.h"
#include "strata/decoder.h"

namespace strata {

namespace {

constexpr uint32_t kUnsetIndex = 0xFFFFFFFFu;

void put_f32(std::vector<uint8_t>& out, float f) {
  out.resize(out.size() + 4);
  store_lef32(&out[out.size() - 4], f);
}

// One value per kept vertex (components floats each). Per-corner attributes take the value of
// the vertex's first corner; *seams counts the corners that differ from it.
std::vector<float> per_vertex(const Mesh& mesh, const Attribute& at, const std::vector<uint32_t>& kept,
                              const std::vector<uint32_t>& compact, const char* what, size_t* seams) {
  const size_t V = kept.size(), n = (size_t)at.components;
  std::vector<float> out(V * n, 0.0f);
  *seams = 0;
  if (!at.per_corner()) {
    if (at.values.size() < n * mesh.vertex_count())
      throw EncodeError(std::string(what) + ": " + std::to_string(at.values.size() / n) + " values for " +
                        std::to_string(mesh.vertex_count()) + " vertices");
    for (size_t i = 0; i < V; ++i) std::memcpy(&out[i * n], &at.values[(size_t)kept[i] * n], n * sizeof(float));
    return out;
  }
  if (at.corners.size() != mesh.triangles.size())
    throw EncodeError(std::string(what) + ": " + std::to_string(at.corners.size()) + " corner indices for " +
                      std::to_string(mesh.triangles.size()) + " triangle corners");
  std::vector<char> seen(V, 0);
  for (size_t c = 0; c < mesh.triangles.size(); ++c) {
    const uint32_t v = compact[mesh.triangles[c]];
    if (v == kUnsetIndex) continue;
    const size_t idx = at.corners[c];
    if ((idx + 1) * n > at.values.size())
      throw EncodeError(std::string(what) + ": triangle " + std::to_string(c / 3) + " corner " + std::to_string(c % 3) +
                        ": index " + std::to_string(idx) + " out of range");
    const float* x = &at.values[idx * n];
    if (!seen[v]) {
      std::memcpy(&out[(size_t)v * n], x, n * sizeof(float));
      seen[v] = 1;
    } else if (std::memcmp(&out[(size_t)v * n], x, n * sizeof(float)) != 0) {
      ++*seams;
    }
  }
  return out;
}

int check_bits(int bits, int lo, const char* opt) {
  if (bits < lo || bits > kMaxAttrBits)
    throw EncodeError(std::string(opt) + " must be between " + std::to_string(lo) + " and " + std::to_string(kMaxAttrBits) +
                      " (got " + std::to_string(bits) + ")");
  return bits;
}

}  // namespace

AttrSet quantize_attributes(const Mesh& mesh, const std::vector<uint32_t>& kept, const std::vector<uint32_t>& compact,
                            const EncodeOptions& opt, std::vector<std::string>& notes) {
  AttrSet a;
  const int cbits = check_bits(opt.color_bits, 1, "--color-bits");
  const int nbits = check_bits(opt.normal_bits, 2, "--normal-bits");
  const int ubits = check_bits(opt.uv_bits, 1, "--uv-bits");
  if (!opt.attributes) {
    if (mesh.colors.present() || mesh.normals.present() || mesh.uvs.present())
      notes.push_back("attributes not coded (--no-attributes)");
    return a;
  }
  const bool colors = mesh.colors.present() && (mesh.colors.components == 3 || mesh.colors.components == 4);
  const bool normals = mesh.normals.present() && mesh.normals.components == 3;
  const bool uvs = mesh.uvs.present() && mesh.uvs.components == 2;
  if (mesh.colors.present() && !colors) notes.push_back("colors with " + std::to_string(mesh.colors.components) + " components: dropped");
  if (mesh.normals.present() && !normals) notes.push_back("normals with " + std::to_string(mesh.normals.components) + " components: dropped");
  if (mesh.uvs.present() && !uvs) notes.push_back("texture coordinates with " + std::to_string(mesh.uvs.components) + " components: dropped");
  a.flags = (colors ? kFlagColors | (mesh.colors.components == 4 ? kFlagColorAlpha : 0u) : 0u) | (normals ? kFlagNormals : 0u) |
            (uvs ? kFlagUVs : 0u);
  attr_layout_from_flags(a.flags, &a.L);
  if (!a.present()) return a;
  const size_t V = kept.size(), S = a.L.comps;
  a.val.assign(V * S, 0);
  for (uint32_t ci = 0; ci < a.L.count; ++ci) {
    AttrChannel& ch = a.L.ch[ci];
    const Attribute& at = ch.kind == kAttrColor ? mesh.colors : ch.kind == kAttrNormal ? mesh.normals : mesh.uvs;
    const char* what = ch.kind == kAttrColor ? "colors" : ch.kind == kAttrNormal ? "normals" : "texture coordinates";
    size_t seams = 0;
    const std::vector<float> f = per_vertex(mesh, at, kept, compact, what, &seams);
    if (seams)
      notes.push_back(std::string(what) + ": " + std::to_string(seams) +
                      " corner(s) differ from their vertex's first value; seams are not coded yet, they take that value");
    ch.bits = (uint32_t)(ch.kind == kAttrColor ? cbits : ch.kind == kAttrNormal ? nbits : ubits);
    const uint32_t M = (1u << ch.bits) - 1;
    const size_t n = (size_t)at.components;
    auto put = [&](size_t v, uint32_t k, double x) {
      long q = std::lround(x);
      a.val[v * S + ch.offset + k] = (uint16_t)std::min<long>(std::max<long>(q, 0), (long)M);
    };
    if (ch.kind == kAttrColor) {
      for (size_t v = 0; v < V; ++v)
        for (uint32_t k = 0; k < ch.comps; ++k) put(v, k, std::min(1.0, std::max(0.0, (double)f[v * n + k])) * M);
    } else if (ch.kind == kAttrNormal) {
      for (size_t v = 0; v < V; ++v) {
        double x = f[v * 3], y = f[v * 3 + 1], z = f[v * 3 + 2];
        double l1 = std::fabs(x) + std::fabs(y) + std::fabs(z);
        if (!(l1 > 0) || !std::isfinite(l1)) { x = 0; y = 0; z = 1; l1 = 1; }
        double u = x / l1, w = y / l1;
        if (z < 0) {
          const double nu = (1 - std::fabs(w)) * (u < 0 ? -1 : 1), nw = (1 - std::fabs(u)) * (w < 0 ? -1 : 1);
          u = nu;
          w = nw;
        }
        put(v, 0, (u + 1) / 2 * M);
        put(v, 1, (w + 1) / 2 * M);
      }
    } else {
      for (int k = 0; k < 2; ++k) {
        float mn = INFINITY, mx = -INFINITY;
        for (size_t v = 0; v < V; ++v) {
          mn = std::min(mn, f[v * 2 + k]);
          mx = std::max(mx, f[v * 2 + k]);
        }
        const double extent = (double)mx - mn;
        float step = extent > 0 ? (float)(extent / M) : 1.0f;
        step = std::max(step, FLT_MIN);
        while ((double)step * M < extent) step = std::nextafter(step, INFINITY);
        if (!std::isfinite(mn + (float)M * step))
          throw EncodeError("texture coordinates span more than the float range: they cannot be quantized");
        ch.min[k] = mn;
        ch.step[k] = step;
        for (size_t v = 0; v < V; ++v) put(v, (uint32_t)k, ((double)f[v * 2 + k] - mn) / step);
      }
    }
  }
  for (uint32_t ci = 0; ci < a.L.count; ++ci) {
    const AttrChannel& ch = a.L.ch[ci];
    a.descriptor.push_back((uint8_t)ch.bits);
    if (ch.kind == kAttrUV) {
      put_f32(a.descriptor, ch.min[0]);
      put_f32(a.descriptor, ch.min[1]);
      put_f32(a.descriptor, ch.step[0]);
      put_f32(a.descriptor, ch.step[1]);
    }
  }
  return a;
}

std::vector<std::vector<uint8_t>> code_attribute_levels(const std::vector<uint8_t>& stream, const AttrSet& a,
                                                        int predictor, std::vector<std::vector<uint8_t>>* bytes) {
  strata_header h;
  size_t need = 0, wsz = 0;
  if (strata_peek_header(stream.data(), stream.size(), &h, &need) != STRATA_OK ||
      strata_decoder_workspace_size(&h, &wsz) != STRATA_OK)
    throw EncodeError("internal error: attributes: the stream header does not parse");
  std::unique_ptr<uint8_t, decltype(&std::free)> ws(
      (uint8_t*)std::aligned_alloc(STRATA_WORKSPACE_ALIGN, (wsz + 15) & ~(size_t)15), &std::free);
  strata_decoder* d = nullptr;
  if (strata_decoder_init(ws.get(), wsz, &h, &d) != STRATA_OK) throw EncodeError("internal error: attributes: decoder init");
  const uint32_t V = h.vertex_count, T = h.triangle_count;
  std::vector<float> pos(3 * (size_t)V);
  std::vector<uint16_t> q(3 * (size_t)V);
  std::vector<uint32_t> idx(3 * (size_t)T), off((size_t)V + 1), list(3 * (size_t)T);
  AttrModels md;
  md.init();
  std::vector<std::vector<uint8_t>> sections;
  const uint64_t work_limit = attr_work_limit(V, T);
  uint32_t prev = 0;
  size_t at = 0;
  for (;;) {
    strata_status s = strata_decoder_step(d);
    if (s == STRATA_END) break;
    if (s == STRATA_NEED_INPUT) {
      size_t used = 0;
      s = strata_decoder_feed(d, stream.data() + at, stream.size() - at, &used);
      if (strata_is_error(s) || (used == 0 && at == stream.size()))
        throw EncodeError("internal error: attributes: the stream does not decode");
      at += used;
      continue;
    }
    if (s != STRATA_LEVEL_READY) throw EncodeError(std::string("internal error: attributes: ") + strata_status_name(s));
    strata_mesh_view view{};
    view.positions = pos.data();
    view.vertex_capacity = V;
    view.indices = idx.data();
    view.index_size = 4;
    view.triangle_capacity = T;
    if (strata_decoder_export(d, &view, q.data()) != STRATA_OK) throw EncodeError("internal error: attributes: export");
    const uint32_t nv = view.vertex_count, nt = view.triangle_count;
    build_incidence(idx.data(), nt, nv, off.data(), list.data());
    const CsrStar star{idx.data(), off.data(), list.data()};
    // Per channel, the predictor that codes this level's vertices in the fewest bits.
    uint32_t preds[kAttrKinds] = {0, 0, 0};
    for (uint32_t ci = 0; ci < a.L.count; ++ci) {
      AttrLayout one = a.L;
      one.count = 1;
      one.ch[0] = a.L.ch[ci];
      double best = INFINITY;
      for (uint32_t p = 0; p < kAttrPredCount; ++p) {
        if (p >= kAttrPredNormal && a.L.ch[ci].kind != kAttrNormal) break;
        if (predictor >= 0 && p != (uint32_t)predictor &&
            !(p == kAttrPredMean && predictor >= (int)kAttrPredNormal && a.L.ch[ci].kind != kAttrNormal))
          continue;
        AttrModels trial = md;
        std::vector<uint8_t> buf(64 + 4 * (size_t)(nv - prev) * a.L.comps);
        ConnEncCoder c;
        c.rc.init(buf.data(), buf.size());
        c.rc.cost_acc = &c.cost;
        uint64_t work = 0;
        uint32_t pp[1] = {p};
        if (attr_code(c, star, q.data(), one, trial, const_cast<uint16_t*>(a.val.data()), prev, nv, pp, &work, work_limit) !=
            STRATA_OK)
          continue;
        if (c.cost < best) {
          best = c.cost;
          preds[ci] = p;
        }
      }
    }
    std::vector<uint8_t> sec;
    for (size_t cap = 64 + 4 * (size_t)(nv - prev) * a.L.comps;;) {
      sec.assign(cap, 0);
      ConnEncCoder c;
      c.rc.init(sec.data(), sec.size());
      ByteForm form;
      if (bytes) form.attach(c);
      AttrModels m2 = md;
      uint32_t pp[kAttrKinds] = {preds[0], preds[1], preds[2]};
      uint64_t work = 0;
      const strata_status cs =
          attr_code(c, star, q.data(), a.L, m2, const_cast<uint16_t*>(a.val.data()), prev, nv, pp, &work, work_limit);
      if (cs != STRATA_OK) throw EncodeError(std::string("internal error: attributes: ") + strata_status_name(cs));
      const size_t n = c.rc.finish();
      if (c.rc.overflow) {
        cap = n + n / 4 + 1024;
        continue;
      }
      sec.resize(n);
      md = m2;
      if (bytes) bytes->push_back(form.take());
      break;
    }
    sections.push_back(std::move(sec));
    prev = nv;
  }
  if (prev != V || sections.size() != h.level_count) throw EncodeError("internal error: attributes: the levels do not reach the input");
  return sections;
}

}  // namespace strata
