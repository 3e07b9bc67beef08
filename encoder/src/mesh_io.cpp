// Mesh file readers and writers: OFF/COFF, PLY (ascii and binary), OBJ (via tinyobjloader)
// and STL (ascii and binary). See strata/mesh.hpp for the contract.
//
// Every reader validates header counts against the bytes actually present before it
// allocates anything from them, and every error names the file and the line (ASCII) or
// the element index (binary). Anything a reader ignores is listed in LoadReport::notes.

#include "strata/mesh.hpp"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <istream>
#include <limits>
#include <map>
#include <memory>
#include <streambuf>
#include <string_view>
#include <system_error>
#include <utility>

namespace strata {
namespace {

using std::string_view;
using u128 = unsigned __int128;

constexpr uint64_t kMaxVertices = std::numeric_limits<uint32_t>::max();

std::string num(uint64_t v) { return std::to_string(v); }

// A token quoted for an error message: printable, at most 32 characters.
std::string show(string_view tok) {
  std::string s = "'";
  size_t n = 0;
  for (char ch : tok) {
    if (++n > 32) {
      s += "...";
      break;
    }
    unsigned char c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7f) {
      s += ch;
    } else {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      s += b;
    }
  }
  return s + "'";
}

bool ieq(string_view a, string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

// Error and note sink for one file.
class Ctx {
 public:
  Ctx(const std::string& name, LoadReport* report) : name_(name), report_(report ? report : &local_) {}
  [[noreturn]] void fail(const std::string& msg) const { throw MeshError(name_ + ": " + msg); }
  [[noreturn]] void fail_line(size_t line, const std::string& msg) const {
    throw MeshError(name_ + ":" + num(line) + ": " + msg);
  }
  void note(const std::string& msg) { report_->notes.push_back(name_ + ": " + msg); }
  LoadReport& report() { return *report_; }
  const std::string& name() const { return name_; }

 private:
  const std::string& name_;
  LoadReport local_;
  LoadReport* report_;
};

// ---- numbers ----------------------------------------------------------------------------

enum class Num { Ok, Bad, Range };

// Strips one leading '+' (from_chars does not take it).
bool strip_plus(const char*& b, const char* e) {
  if (b != e && *b == '+') {
    ++b;
    if (b == e || *b == '-' || *b == '+') return false;
  }
  return b != e;
}

template <class F>
Num to_real(string_view t, F& v) {
  const char* b = t.data();
  const char* e = b + t.size();
  if (!strip_plus(b, e)) return Num::Bad;
  auto r = std::from_chars(b, e, v);
  if (r.ptr != e) return Num::Bad;
  if (r.ec == std::errc::result_out_of_range) {
    // Overflow is an error; underflow rounds to zero or a denormal.
    char buf[128];
    if (t.size() >= sizeof buf) return Num::Range;
    std::memcpy(buf, t.data(), t.size());
    buf[t.size()] = 0;
    double d = std::strtod(buf, nullptr);
    if (!(std::fabs(d) < 1.0)) return Num::Range;
    v = static_cast<F>(d);
    return Num::Ok;
  }
  return r.ec == std::errc() ? Num::Ok : Num::Bad;
}

Num to_int(string_view t, int64_t& v) {
  const char* b = t.data();
  const char* e = b + t.size();
  if (!strip_plus(b, e)) return Num::Bad;
  auto r = std::from_chars(b, e, v);
  if (r.ptr != e) return Num::Bad;
  if (r.ec == std::errc::result_out_of_range) return Num::Range;
  return r.ec == std::errc() ? Num::Ok : Num::Bad;
}

std::string number_problem(string_view tok, Num r) {
  if (tok.empty()) return "unexpected end of line";
  return (r == Num::Range ? "number out of range " : "expected a number, got ") + show(tok);
}

// A token written with a decimal point or an exponent (a float rather than an integer).
bool float_syntax(string_view t) { return t.find_first_of(".eE") != string_view::npos; }

const char* nonfinite(double v) { return std::isnan(v) ? "NaN" : "infinite"; }

// ---- text cursor ------------------------------------------------------------------------

struct Text {
  const char* p;
  const char* end;
  size_t line = 1;
  bool hash_comments;  // '#' starts a comment running to the end of the line

  Text(const char* b, const char* e, bool comments) : p(b), end(e), hash_comments(comments) {}

  static bool space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

  // Skips blanks and a comment on the current line; stops at '\n' or the end.
  void skip_inline() {
    while (p < end && space(*p)) ++p;
    if (hash_comments && p < end && *p == '#')
      while (p < end && *p != '\n') ++p;
  }
  bool at_eol() {
    skip_inline();
    return p == end || *p == '\n';
  }
  void next_line() {
    while (p < end && *p != '\n') ++p;
    if (p < end) {
      ++p;
      ++line;
    }
  }
  // Skips blank and comment lines; false at the end of the data.
  bool skip_blank() {
    for (;;) {
      skip_inline();
      if (p == end) return false;
      if (*p != '\n') return true;
      ++p;
      ++line;
    }
  }
  // Next token on the current line; empty at the end of the line.
  string_view token_inline() {
    skip_inline();
    const char* b = p;
    while (p < end && !space(*p) && *p != '\n' && !(hash_comments && *p == '#')) ++p;
    return string_view(b, static_cast<size_t>(p - b));
  }
  // Next token, on this line or a later one; empty at the end of the data.
  string_view token() {
    if (!skip_blank()) return {};
    return token_inline();
  }
};

// ---- little helpers ---------------------------------------------------------------------

inline uint16_t ld16(const uint8_t* p, bool be) {
  return be ? static_cast<uint16_t>(p[0] << 8 | p[1]) : static_cast<uint16_t>(p[1] << 8 | p[0]);
}
inline uint32_t ld32(const uint8_t* p, bool be) {
  return be ? (uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3])
            : (uint32_t(p[3]) << 24 | uint32_t(p[2]) << 16 | uint32_t(p[1]) << 8 | p[0]);
}
inline uint64_t ld64(const uint8_t* p, bool be) {
  uint64_t a = ld32(p, be), b = ld32(p + 4, be);
  return be ? (a << 32 | b) : (b << 32 | a);
}
inline float f32_of(uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
inline double f64_of(uint64_t u) {
  double f;
  std::memcpy(&f, &u, 8);
  return f;
}
inline void st32le(uint8_t* p, uint32_t v) {
  p[0] = uint8_t(v);
  p[1] = uint8_t(v >> 8);
  p[2] = uint8_t(v >> 16);
  p[3] = uint8_t(v >> 24);
}
inline uint32_t bits_of(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

// Fan triangulation of one polygon, fed corner by corner.
struct Fan {
  std::vector<uint32_t>& tris;
  uint32_t first = 0, prev = 0;
  size_t k = 0;
  explicit Fan(std::vector<uint32_t>& t) : tris(t) {}
  void start() { k = 0; }
  void add(uint32_t v) {
    if (k == 0) {
      first = v;
    } else if (k >= 2) {
      tris.push_back(first);
      tris.push_back(prev);
      tris.push_back(v);
    }
    prev = v;
    ++k;
  }
};

// Welds positions by bit pattern (open addressing over indices into `pos`).
class Welder {
 public:
  Welder(std::vector<float>& pos, size_t expected) : pos_(pos) {
    size_t cap = 1024;
    while (cap < expected * 2) cap <<= 1;
    table_.assign(cap, kEmpty);
  }
  // Index of the vertex with these exact bits, adding it if new; false if the index would overflow.
  bool add(const float* xyz, uint32_t& id) {
    if ((count_ + 1) * 2 > table_.size()) grow();
    size_t mask = table_.size() - 1;
    for (size_t h = hash(xyz) & mask;; h = (h + 1) & mask) {
      uint32_t s = table_[h];
      if (s == kEmpty) {
        if (count_ >= kMaxVertices) return false;
        id = static_cast<uint32_t>(count_++);
        table_[h] = id;
        pos_.insert(pos_.end(), xyz, xyz + 3);
        return true;
      }
      if (std::memcmp(&pos_[size_t(s) * 3], xyz, 12) == 0) {
        id = s;
        return true;
      }
    }
  }
  size_t count() const { return count_; }

 private:
  static constexpr uint32_t kEmpty = 0xffffffffu;
  static size_t hash(const float* xyz) {
    uint64_t a = bits_of(xyz[0]), b = bits_of(xyz[1]), c = bits_of(xyz[2]);
    uint64_t h = (a << 32 | b) * 0x9E3779B97F4A7C15ull ^ (c + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full;
    h ^= h >> 31;
    h *= 0x94D049BB133111EBull;
    h ^= h >> 29;
    return static_cast<size_t>(h);
  }
  void grow() {
    std::vector<uint32_t> t(table_.size() * 2, kEmpty);
    size_t mask = t.size() - 1;
    for (size_t i = 0; i < count_; ++i) {
      size_t h = hash(&pos_[i * 3]) & mask;
      while (t[h] != kEmpty) h = (h + 1) & mask;
      t[h] = static_cast<uint32_t>(i);
    }
    table_.swap(t);
  }
  std::vector<float>& pos_;
  std::vector<uint32_t> table_;
  size_t count_ = 0;
};

// ======================================================================================
// OFF
// ======================================================================================

struct OffKind {
  bool st = false, color = false, normal = false;
};

// True if `k` is an OFF header keyword ([ST][C][N]OFF).
bool off_keyword(string_view k, OffKind& h, const Ctx& c, size_t line) {
  if (k == "off") return true;
  string_view s = k;
  if (s.substr(0, 2) == "ST") {
    h.st = true;
    s.remove_prefix(2);
  }
  if (!s.empty() && s[0] == 'C') {
    h.color = true;
    s.remove_prefix(1);
  }
  if (!s.empty() && s[0] == 'N') {
    h.normal = true;
    s.remove_prefix(1);
  }
  bool other = false;
  while (!s.empty() && (s[0] == '4' || s[0] == 'n')) {
    other = true;
    s.remove_prefix(1);
  }
  if (s != "OFF") return false;
  if (other) c.fail_line(line, "unsupported OFF variant " + show(k) + " (only 3D [ST][C][N]OFF)");
  return true;
}

Mesh parse_off(const char* b, const char* e, Ctx& c) {
  Text t(b, e, true);
  if (!t.skip_blank()) c.fail("empty file");
  OffKind h;
  size_t hline = t.line;
  {
    Text save = t;
    string_view tok = t.token_inline();
    unsigned char c0 = static_cast<unsigned char>(tok[0]);
    if (std::isdigit(c0) || c0 == '+' || c0 == '-') {
      t = save;  // no keyword: the counts come first
    } else {
      if (!off_keyword(tok, h, c, hline))
        c.fail_line(hline, "not an OFF file: expected OFF/COFF/NOFF or the vertex count, got " + show(tok));
      Text s2 = t;
      if (ieq(t.token_inline(), "BINARY")) c.fail_line(hline, "binary OFF is not supported");
      t = s2;
    }
  }
  auto count = [&](const char* what, bool same_line) -> uint64_t {
    string_view tk = same_line ? t.token_inline() : t.token();
    if (tk.empty()) c.fail_line(t.line, std::string("unexpected end of file: expected the ") + what + " count");
    int64_t v = 0;
    Num r = to_int(tk, v);
    if (r != Num::Ok || v < 0) c.fail_line(t.line, std::string("bad ") + what + " count " + show(tk));
    return static_cast<uint64_t>(v);
  };
  uint64_t nv = count("vertex", false);
  size_t cline = t.line;
  if (t.at_eol()) c.fail_line(cline, "expected the face count after the vertex count");
  uint64_t nf = count("face", true);
  if (!t.at_eol()) count("edge", true);  // the edge count is optional and unused
  if (!t.at_eol()) c.fail_line(cline, "unexpected " + show(t.token_inline()) + " after the counts");
  t.next_line();

  const int nn = h.normal ? 3 : 0, nst = h.st ? 2 : 0;
  const int base = 3 + nn + nst;  // values per vertex line without colors
  {
    // Each vertex line holds at least base(+3) one-character values with separators,
    // each face line at least "3 a b c".
    const uint64_t rem = static_cast<uint64_t>(e - t.p);
    const u128 need = u128(nv) * uint64_t(2 * (base + (h.color ? 3 : 0))) + u128(nf) * 8;
    if (need > u128(rem) + 2)
      c.fail_line(cline, "header claims " + num(nv) + " vertices and " + num(nf) +
                             " faces, which cannot fit in the remaining " + num(rem) + " bytes");
    if (nv > kMaxVertices) c.fail_line(cline, "too many vertices (" + num(nv) + ")");
  }

  Mesh m;
  m.positions.reserve(nv * 3);
  if (h.normal) m.normals.values.reserve(nv * 3);
  if (h.st) m.uvs.values.reserve(nv * 2);
  std::vector<float> rgba;
  if (h.color) rgba.reserve(nv * 4);
  bool any_alpha = false, color_float_syntax = false;
  float color_max = 0;
  size_t extra_lines = 0;

  constexpr int kMaxVals = 16;
  float vals[kMaxVals];
  bool fsyn[kMaxVals];
  for (uint64_t i = 0; i < nv; ++i) {
    if (!t.skip_blank())
      c.fail_line(t.line, "unexpected end of file: vertex " + num(i) + " of " + num(nv) + " missing");
    const size_t ln = t.line;
    int n = 0;
    for (;;) {
      string_view tk = t.token_inline();
      if (tk.empty()) break;
      float v;
      Num r = to_real(tk, v);
      if (r != Num::Ok) c.fail_line(ln, "vertex " + num(i) + ": " + number_problem(tk, r));
      if (n == kMaxVals) c.fail_line(ln, "vertex " + num(i) + ": too many values");
      vals[n] = v;
      fsyn[n] = float_syntax(tk);
      ++n;
    }
    int ncol = 0;
    if (h.color) {
      ncol = n - base;
      if (ncol != 3 && ncol != 4)
        c.fail_line(ln, "vertex " + num(i) + ": expected " + num(base + 3) + " or " + num(base + 4) +
                            " values (position" + (h.normal ? ", normal" : "") + ", RGB or RGBA" +
                            (h.st ? ", texture coordinates" : "") + "), got " + num(n));
    } else if (n < base) {
      c.fail_line(ln, "vertex " + num(i) + ": expected " + num(base) + " values, got " + num(n));
    } else if (n > base) {
      ++extra_lines;
    }
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(vals[k])) c.fail_line(ln, "vertex " + num(i) + ": " + nonfinite(vals[k]) + " coordinate");
    m.positions.insert(m.positions.end(), vals, vals + 3);
    int at = 3;
    if (h.normal) {
      for (int k = at; k < at + 3; ++k)
        if (!std::isfinite(vals[k])) c.fail_line(ln, "vertex " + num(i) + ": " + nonfinite(vals[k]) + " normal");
      m.normals.values.insert(m.normals.values.end(), vals + at, vals + at + 3);
      at += 3;
    }
    if (h.color) {
      for (int k = at; k < at + ncol; ++k) {
        if (!(vals[k] >= 0 && vals[k] <= 255))
          c.fail_line(ln, "vertex " + num(i) + ": color value " + show(std::to_string(vals[k])) + " out of range");
        color_float_syntax |= fsyn[k];
        color_max = std::max(color_max, vals[k]);
        rgba.push_back(vals[k]);
      }
      if (ncol == 4)
        any_alpha = true;
      else
        rgba.push_back(std::numeric_limits<float>::quiet_NaN());  // opaque, filled in below
      at += ncol;
    }
    if (h.st) {
      for (int k = at; k < at + 2; ++k)
        if (!std::isfinite(vals[k]))
          c.fail_line(ln, "vertex " + num(i) + ": " + nonfinite(vals[k]) + " texture coordinate");
      m.uvs.values.insert(m.uvs.values.end(), vals + at, vals + at + 2);
    }
    t.next_line();
  }
  if (h.normal) m.normals.components = 3;
  if (h.st) m.uvs.components = 2;
  if (h.color) {
    // Integers are 0-255 (Geomview); floats are 0-1 unless some value exceeds 1.
    const bool bytes = color_max > 1 || !color_float_syntax;
    const float div = bytes ? 255.0f : 1.0f;
    const int comps = any_alpha ? 4 : 3;
    m.colors.components = comps;
    m.colors.values.reserve(nv * comps);
    for (size_t i = 0; i < rgba.size(); i += 4) {
      for (int k = 0; k < 3; ++k) m.colors.values.push_back(rgba[i + k] / div);
      if (comps == 4) m.colors.values.push_back(std::isnan(rgba[i + 3]) ? 1.0f : rgba[i + 3] / div);
    }
    if (nv) c.note(std::string("vertex colors read as ") + (bytes ? "0-255 integers" : "0-1 floats"));
  }
  if (extra_lines) c.note("ignored extra values on " + num(extra_lines) + " vertex lines");

  m.triangles.reserve(nf * 3);
  Fan fan(m.triangles);
  size_t face_colors = 0, polys = 0;
  for (uint64_t f = 0; f < nf; ++f) {
    if (!t.skip_blank())
      c.fail_line(t.line, "unexpected end of file: face " + num(f) + " of " + num(nf) + " missing");
    const size_t ln = t.line;
    string_view tk = t.token_inline();
    int64_t n = 0;
    Num r = to_int(tk, n);
    if (r != Num::Ok) c.fail_line(ln, "face " + num(f) + ": bad vertex count " + show(tk));
    if (n < 3) c.fail_line(ln, "face " + num(f) + ": has " + std::to_string(n) + " vertices (at least 3 needed)");
    fan.start();
    for (int64_t k = 0; k < n; ++k) {
      tk = t.token_inline();
      if (tk.empty())
        c.fail_line(ln, "face " + num(f) + ": expected " + std::to_string(n) + " vertex indices, found " +
                            std::to_string(k));
      int64_t idx = 0;
      r = to_int(tk, idx);
      if (r != Num::Ok) c.fail_line(ln, "face " + num(f) + ": bad vertex index " + show(tk));
      if (idx < 0) c.fail_line(ln, "face " + num(f) + ": negative vertex index " + std::to_string(idx));
      if (uint64_t(idx) >= nv)
        c.fail_line(ln, "face " + num(f) + ": vertex index " + std::to_string(idx) + " out of range (" + num(nv) +
                            " vertices)");
      fan.add(static_cast<uint32_t>(idx));
    }
    if (n > 3) ++polys;
    bool colored = false;
    for (tk = t.token_inline(); !tk.empty(); tk = t.token_inline()) {
      float v;
      r = to_real(tk, v);
      if (r != Num::Ok) c.fail_line(ln, "face " + num(f) + ": after the indices: " + number_problem(tk, r));
      colored = true;
    }
    face_colors += colored;
    t.next_line();
  }
  c.report().polygons_triangulated += polys;
  if (face_colors) c.note("ignored per-face colors on " + num(face_colors) + " faces");
  if (t.skip_blank()) c.note("ignored content after the last face (from line " + num(t.line) + ")");
  return m;
}

// ======================================================================================
// PLY
// ======================================================================================

enum class PT : uint8_t { I8, U8, I16, U16, I32, U32, F32, F64 };

bool pt_of(string_view s, PT& t) {
  static const std::pair<const char*, PT> names[] = {
      {"char", PT::I8},   {"int8", PT::I8},     {"uchar", PT::U8},     {"uint8", PT::U8},
      {"short", PT::I16}, {"int16", PT::I16},   {"ushort", PT::U16},   {"uint16", PT::U16},
      {"int", PT::I32},   {"int32", PT::I32},   {"uint", PT::U32},     {"uint32", PT::U32},
      {"float", PT::F32}, {"float32", PT::F32}, {"double", PT::F64},   {"float64", PT::F64}};
  for (auto& n : names)
    if (s == n.first) {
      t = n.second;
      return true;
    }
  return false;
}
int pt_size(PT t) {
  switch (t) {
    case PT::I8: case PT::U8: return 1;
    case PT::I16: case PT::U16: return 2;
    case PT::I32: case PT::U32: case PT::F32: return 4;
    case PT::F64: return 8;
  }
  return 1;
}
bool pt_int(PT t) { return t != PT::F32 && t != PT::F64; }
bool pt_fits(PT t, int64_t v) {
  switch (t) {
    case PT::I8: return v >= -128 && v <= 127;
    case PT::U8: return v >= 0 && v <= 255;
    case PT::I16: return v >= -32768 && v <= 32767;
    case PT::U16: return v >= 0 && v <= 65535;
    case PT::I32: return v >= INT32_MIN && v <= INT32_MAX;
    case PT::U32: return v >= 0 && v <= int64_t(UINT32_MAX);
    default: return true;
  }
}

enum Role : uint8_t { kNone, kX, kY, kZ, kNX, kNY, kNZ, kR, kG, kB, kA, kU, kV, kIndices, kRoles };

struct PlyProp {
  std::string name;
  PT type = PT::F32;
  bool list = false;
  PT count_type = PT::U8;
  Role role = kNone;
};
struct PlyElem {
  std::string name;
  uint64_t count = 0;
  size_t line = 0;
  std::vector<PlyProp> props;
  bool has_list = false;
  uint64_t min_bytes = 0;  // binary: bytes per item with every list empty
};

Role vertex_role(string_view n) {
  static const std::pair<const char*, Role> names[] = {
      {"x", kX},           {"y", kY},           {"z", kZ},           {"nx", kNX},
      {"ny", kNY},         {"nz", kNZ},         {"normal_x", kNX},   {"normal_y", kNY},
      {"normal_z", kNZ},   {"red", kR},         {"green", kG},       {"blue", kB},
      {"alpha", kA},       {"r", kR},           {"g", kG},           {"b", kB},
      {"a", kA},           {"diffuse_red", kR}, {"diffuse_green", kG}, {"diffuse_blue", kB},
      {"diffuse_alpha", kA}, {"u", kU},         {"v", kV},           {"s", kU},
      {"t", kV},           {"texture_u", kU},   {"texture_v", kV},   {"texture_s", kU},
      {"texture_t", kV}};
  for (auto& p : names)
    if (n == p.first) return p.second;
  return kNone;
}

// Binary element reader.
struct PlyBin {
  const uint8_t* p;
  const uint8_t* end;
  bool be;
  const Ctx& c;
  const char* elem = "";
  uint64_t item = 0;

  [[noreturn]] void fail(const std::string& m) const { c.fail(std::string(elem) + " " + num(item) + ": " + m); }
  void need(u128 n) {
    if (u128(end - p) < n) fail("truncated: unexpected end of file");
  }
  double real(PT t) {
    need(pt_size(t));
    double v = 0;
    switch (t) {
      case PT::I8: v = int8_t(p[0]); break;
      case PT::U8: v = p[0]; break;
      case PT::I16: v = int16_t(ld16(p, be)); break;
      case PT::U16: v = ld16(p, be); break;
      case PT::I32: v = int32_t(ld32(p, be)); break;
      case PT::U32: v = ld32(p, be); break;
      case PT::F32: v = f32_of(ld32(p, be)); break;
      case PT::F64: v = f64_of(ld64(p, be)); break;
    }
    p += pt_size(t);
    return v;
  }
  int64_t integer(PT t) {
    need(pt_size(t));
    int64_t v = 0;
    switch (t) {
      case PT::I8: v = int8_t(p[0]); break;
      case PT::U8: v = p[0]; break;
      case PT::I16: v = int16_t(ld16(p, be)); break;
      case PT::U16: v = ld16(p, be); break;
      case PT::I32: v = int32_t(ld32(p, be)); break;
      case PT::U32: v = ld32(p, be); break;
      default: break;  // the header parser refuses float counts and indices
    }
    p += pt_size(t);
    return v;
  }
  void skip(PT t, uint64_t n) {
    u128 bytes = u128(n) * pt_size(t);
    need(bytes);
    p += static_cast<size_t>(bytes);
  }
  void expect_list(PT t, uint64_t n) { need(u128(n) * pt_size(t)); }
};

// ASCII element reader.
struct PlyAscii {
  Text t;
  const Ctx& c;
  const char* elem = "";
  uint64_t item = 0;

  [[noreturn]] void fail(const std::string& m) const {
    c.fail_line(t.line, std::string(elem) + " " + num(item) + ": " + m);
  }
  string_view tok() {
    string_view k = t.token();
    if (k.empty()) fail("unexpected end of file");
    return k;
  }
  double real(PT ty) {
    if (pt_int(ty)) return static_cast<double>(integer(ty));
    string_view k = tok();
    Num r;
    double v;
    if (ty == PT::F32) {
      float f;
      r = to_real(k, f);
      v = f;
    } else {
      r = to_real(k, v);
    }
    if (r != Num::Ok) fail(number_problem(k, r));
    return v;
  }
  int64_t integer(PT ty) {
    string_view k = tok();
    int64_t v;
    Num r = to_int(k, v);
    if (r != Num::Ok) fail((r == Num::Range ? "integer out of range " : "expected an integer, got ") + show(k));
    if (!pt_fits(ty, v)) fail("value " + std::to_string(v) + " out of range for its type");
    return v;
  }
  void skip(PT ty, uint64_t n) {
    for (uint64_t i = 0; i < n; ++i) real(ty);
  }
  void expect_list(PT, uint64_t) {}
};

struct PlyLayout {
  int vertex = -1, face = -1;
  bool normals = false, uvs = false, colors = false, alpha = false;
  float color_div[kRoles] = {};  // 255 for uchar colors, 1 for floats
};

template <class R>
void ply_skip_item(R& r, const PlyElem& e) {
  for (const PlyProp& p : e.props) {
    if (p.list) {
      int64_t n = r.integer(p.count_type);
      if (n < 0) r.fail("negative list count " + std::to_string(n));
      r.skip(p.type, static_cast<uint64_t>(n));
    } else {
      r.real(p.type);
    }
  }
}

template <class R>
void ply_body(R& r, const std::vector<PlyElem>& elems, const PlyLayout& L, Mesh& m, Ctx& c) {
  const uint64_t nv = L.vertex >= 0 ? elems[L.vertex].count : 0;
  size_t clamped = 0, polys = 0;
  for (size_t ei = 0; ei < elems.size(); ++ei) {
    const PlyElem& e = elems[ei];
    r.elem = e.name.c_str();
    if (int(ei) == L.vertex) {
      m.positions.reserve(e.count * 3);
      if (L.normals) m.normals.values.reserve(e.count * 3);
      if (L.uvs) m.uvs.values.reserve(e.count * 2);
      if (L.colors) m.colors.values.reserve(e.count * (L.alpha ? 4 : 3));
      double v[kRoles];
      for (uint64_t i = 0; i < e.count; ++i) {
        r.item = i;
        for (const PlyProp& p : e.props) {
          if (p.list) {
            int64_t n = r.integer(p.count_type);
            if (n < 0) r.fail("negative list count " + std::to_string(n));
            r.skip(p.type, static_cast<uint64_t>(n));
          } else {
            v[p.role] = r.real(p.type);
          }
        }
        for (int k = kX; k <= kZ; ++k) {
          float f = static_cast<float>(v[k]);
          if (!std::isfinite(f))
            r.fail(std::isfinite(v[k]) ? "coordinate out of float range" : std::string(nonfinite(v[k])) + " coordinate");
          m.positions.push_back(f);
        }
        if (L.normals)
          for (int k = kNX; k <= kNZ; ++k) {
            float f = static_cast<float>(v[k]);
            if (!std::isfinite(f)) r.fail(std::string(nonfinite(f)) + " normal");
            m.normals.values.push_back(f);
          }
        if (L.uvs)
          for (int k = kU; k <= kV; ++k) {
            float f = static_cast<float>(v[k]);
            if (!std::isfinite(f)) r.fail(std::string(nonfinite(f)) + " texture coordinate");
            m.uvs.values.push_back(f);
          }
        if (L.colors)
          for (int k = kR; k <= (L.alpha ? kA : kB); ++k) {
            float f = static_cast<float>(v[k]) / L.color_div[k];
            if (std::isnan(f)) r.fail("NaN color");
            if (f < 0 || f > 1) {
              f = f < 0 ? 0.0f : 1.0f;
              ++clamped;
            }
            m.colors.values.push_back(f);
          }
      }
    } else if (int(ei) == L.face) {
      m.triangles.reserve(e.count * 3);
      Fan fan(m.triangles);
      for (uint64_t i = 0; i < e.count; ++i) {
        r.item = i;
        for (const PlyProp& p : e.props) {
          if (!p.list) {
            r.real(p.type);
            continue;
          }
          int64_t n = r.integer(p.count_type);
          if (n < 0) r.fail("negative list count " + std::to_string(n));
          if (p.role != kIndices) {
            r.skip(p.type, static_cast<uint64_t>(n));
            continue;
          }
          if (n < 3) r.fail("has " + std::to_string(n) + " vertices (at least 3 needed)");
          r.expect_list(p.type, static_cast<uint64_t>(n));
          fan.start();
          for (int64_t k = 0; k < n; ++k) {
            int64_t idx = r.integer(p.type);
            if (idx < 0) r.fail("negative vertex index " + std::to_string(idx));
            if (uint64_t(idx) >= nv)
              r.fail("vertex index " + std::to_string(idx) + " out of range (" + num(nv) + " vertices)");
            fan.add(static_cast<uint32_t>(idx));
          }
          if (n > 3) ++polys;
        }
      }
    } else if (!e.props.empty()) {  // items without properties occupy no bytes
      for (uint64_t i = 0; i < e.count; ++i) {
        r.item = i;
        ply_skip_item(r, e);
      }
    }
  }
  c.report().polygons_triangulated += polys;
  if (clamped) c.note("clamped " + num(clamped) + " color values to [0,1]");
}

Mesh parse_ply(const uint8_t* data, size_t size, Ctx& c) {
  const char* b = reinterpret_cast<const char*>(data);
  const char* e = b + size;
  if (size == 0) c.fail("empty file");

  // ---- header
  enum { kAscii, kLE, kBE, kNoFormat } format = kNoFormat;
  std::vector<PlyElem> elems;
  const char* p = b;
  size_t line = 0;
  bool ended = false;
  while (p < e && !ended) {
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', size_t(e - p)));
    const char* le = nl ? nl : e;
    string_view ln(p, size_t(le - p));
    p = nl ? nl + 1 : e;
    ++line;
    if (!ln.empty() && ln.back() == '\r') ln.remove_suffix(1);
    std::vector<string_view> tk;
    for (size_t i = 0; i < ln.size();) {
      while (i < ln.size() && (ln[i] == ' ' || ln[i] == '\t')) ++i;
      size_t j = i;
      while (j < ln.size() && ln[j] != ' ' && ln[j] != '\t') ++j;
      if (j > i) tk.push_back(ln.substr(i, j - i));
      i = j;
    }
    if (line == 1) {
      if (tk.size() != 1 || tk[0] != "ply") c.fail("not a PLY file (no 'ply' magic line)");
      continue;
    }
    if (tk.empty()) continue;
    const string_view kw = tk[0];
    if (kw == "comment" || kw == "obj_info") continue;
    if (kw == "end_header") {
      ended = true;
    } else if (kw == "format") {
      if (tk.size() != 3) c.fail_line(line, "malformed format line");
      if (tk[1] == "ascii")
        format = kAscii;
      else if (tk[1] == "binary_little_endian")
        format = kLE;
      else if (tk[1] == "binary_big_endian")
        format = kBE;
      else
        c.fail_line(line, "unknown PLY format " + show(tk[1]));
      if (tk[2] != "1.0") c.note("PLY version " + std::string(tk[2]) + " read as 1.0");
    } else if (kw == "element") {
      if (tk.size() != 3) c.fail_line(line, "malformed element line");
      int64_t n = 0;
      if (to_int(tk[2], n) != Num::Ok || n < 0) c.fail_line(line, "bad element count " + show(tk[2]));
      PlyElem el;
      el.name = std::string(tk[1]);
      el.count = static_cast<uint64_t>(n);
      el.line = line;
      elems.push_back(std::move(el));
    } else if (kw == "property") {
      if (elems.empty()) c.fail_line(line, "property before any element");
      PlyProp pr;
      if (tk.size() == 5 && tk[1] == "list") {
        pr.list = true;
        if (!pt_of(tk[2], pr.count_type) || !pt_int(pr.count_type))
          c.fail_line(line, "bad list count type " + show(tk[2]));
        if (!pt_of(tk[3], pr.type)) c.fail_line(line, "unknown property type " + show(tk[3]));
        pr.name = std::string(tk[4]);
      } else if (tk.size() == 3 && tk[1] != "list") {
        if (!pt_of(tk[1], pr.type)) c.fail_line(line, "unknown property type " + show(tk[1]));
        pr.name = std::string(tk[2]);
      } else {
        c.fail_line(line, "malformed property line");
      }
      elems.back().props.push_back(std::move(pr));
    } else {
      c.fail_line(line, "unexpected header line starting with " + show(kw));
    }
  }
  if (!ended) c.fail("truncated header: no end_header line");
  if (format == kNoFormat) c.fail("header has no format line");
  const size_t body_line = line + 1;

  // ---- roles
  PlyLayout L;
  std::vector<std::string> ignored;
  for (size_t i = 0; i < elems.size(); ++i) {
    PlyElem& el = elems[i];
    if (el.name == "vertex" && L.vertex < 0) {
      L.vertex = int(i);
      bool seen[kRoles] = {};
      PT types[kRoles] = {};
      for (PlyProp& pr : el.props) {
        Role r = pr.list ? kNone : vertex_role(pr.name);
        if (r != kNone && seen[r]) r = kNone;
        if (r != kNone) {
          seen[r] = true;
          types[r] = pr.type;
        }
        pr.role = r;
      }
      if (!seen[kX] || !seen[kY] || !seen[kZ]) c.fail_line(el.line, "vertex element lacks x, y or z");
      L.normals = seen[kNX] && seen[kNY] && seen[kNZ];
      L.uvs = seen[kU] && seen[kV];
      L.colors = seen[kR] && seen[kG] && seen[kB];
      L.alpha = L.colors && seen[kA];
      for (int r = kR; r <= kA; ++r) {
        PT ty = types[r];
        L.color_div[r] = !pt_int(ty) ? 1.0f : (ty == PT::U16 || ty == PT::I16) ? 65535.0f : 255.0f;
      }
      for (PlyProp& pr : el.props) {
        bool used = pr.role >= kX && pr.role <= kZ;
        used |= L.normals && pr.role >= kNX && pr.role <= kNZ;
        used |= L.uvs && (pr.role == kU || pr.role == kV);
        used |= L.colors && pr.role >= kR && pr.role <= kB;
        used |= L.alpha && pr.role == kA;
        if (!used) {
          pr.role = kNone;
          ignored.push_back("vertex property '" + pr.name + "'");
        }
      }
    } else if (el.name == "face" && L.face < 0) {
      L.face = int(i);
      bool found = false;
      for (PlyProp& pr : el.props) {
        if (!found && (pr.name == "vertex_indices" || pr.name == "vertex_index")) {
          if (!pr.list) c.fail_line(el.line, "face property " + pr.name + " is not a list");
          if (!pt_int(pr.type)) c.fail_line(el.line, "face property " + pr.name + " has a non-integer type");
          pr.role = kIndices;
          found = true;
        } else {
          ignored.push_back("face property '" + pr.name + "'");
        }
      }
      if (el.count && !found) c.fail_line(el.line, "face element has no vertex_indices list");
    } else {
      ignored.push_back("element '" + el.name + "' (" + num(el.count) + " items)");
    }
  }
  if (L.vertex < 0) c.fail("no vertex element");

  // ---- counts against the bytes present, before allocating anything
  const uint64_t rem = static_cast<uint64_t>(e - p);
  u128 need = 0;
  for (PlyElem& el : elems) {
    uint64_t per = 0;
    for (const PlyProp& pr : el.props) {
      el.has_list |= pr.list;
      per += format == kAscii ? 2 : uint64_t(pt_size(pr.list ? pr.count_type : pr.type));
    }
    el.min_bytes = per;
    need += u128(el.count) * per;
    if (need > u128(rem) + (format == kAscii ? 1 : 0))
      c.fail_line(el.line, "header claims " + num(el.count) + " " + el.name + " elements, which cannot fit in the " +
                               num(rem) + " bytes after the header");
  }

  if (elems[L.vertex].count > kMaxVertices) c.fail_line(elems[L.vertex].line, "too many vertices");

  Mesh m;
  if (format == kAscii) {
    PlyAscii r{Text(p, e, false), c};
    r.t.line = body_line;
    ply_body(r, elems, L, m, c);
    if (!r.t.token().empty()) c.note("ignored content after the last element (line " + num(r.t.line) + ")");
  } else {
    PlyBin r{reinterpret_cast<const uint8_t*>(p), data + size, format == kBE, c};
    ply_body(r, elems, L, m, c);
    if (r.p != r.end) c.note("ignored " + num(uint64_t(r.end - r.p)) + " bytes after the last element");
  }
  if (L.normals) m.normals.components = 3;
  if (L.uvs) m.uvs.components = 2;
  if (L.colors) m.colors.components = L.alpha ? 4 : 3;
  if (!ignored.empty()) {
    std::string s = "ignored ";
    for (size_t i = 0; i < ignored.size(); ++i) s += (i ? ", " : "") + ignored[i];
    c.note(s);
  }
  return m;
}

// ======================================================================================
// STL
// ======================================================================================

bool stl_binary(const uint8_t* d, size_t size) {
  if (size >= 84 && 84 + 50 * uint64_t(ld32(d + 80, false)) == size) return true;
  size_t i = 0;
  while (i < size && (Text::space(char(d[i])) || d[i] == '\n')) ++i;
  if (size - i < 5 || !ieq(string_view(reinterpret_cast<const char*>(d + i), 5), "solid")) return true;
  // Starts with "solid": ascii unless the start has bytes that do not occur in text.
  for (size_t k = 0; k < std::min<size_t>(size, 1024); ++k) {
    uint8_t ch = d[k];
    if (ch < 0x20 && !Text::space(char(ch)) && ch != '\n') return true;
  }
  return false;
}

Mesh parse_stl_binary(const uint8_t* d, size_t size, Ctx& c) {
  if (size < 84) c.fail("truncated binary STL: " + num(size) + " bytes, the header alone needs 84");
  const uint64_t n = ld32(d + 80, false);
  const uint64_t need = 84 + 50 * n;
  if (need > size)
    c.fail("binary STL header claims " + num(n) + " facets (" + num(need) + " bytes) but the file has " + num(size) +
           " bytes");
  if (need < size) c.note("ignored " + num(size - need) + " bytes after the last facet");
  Mesh m;
  m.triangles.reserve(n * 3);
  m.positions.reserve(n * 3 / 2 * 3 + 9);
  Welder w(m.positions, n / 2 + 16);
  size_t attrs = 0;
  const uint8_t* p = d + 84;
  for (uint64_t f = 0; f < n; ++f, p += 50) {
    float xyz[9];
    for (int k = 0; k < 9; ++k) {
      xyz[k] = f32_of(ld32(p + 12 + 4 * k, false));
      if (!std::isfinite(xyz[k])) c.fail("facet " + num(f) + ": " + nonfinite(xyz[k]) + " coordinate");
    }
    for (int k = 0; k < 3; ++k) {
      uint32_t id;
      if (!w.add(xyz + 3 * k, id)) c.fail("facet " + num(f) + ": too many vertices");
      m.triangles.push_back(id);
    }
    attrs += ld16(p + 48, false) != 0;
  }
  c.report().welded_vertices += n * 3 - w.count();
  if (n) c.note("ignored facet normals (" + num(n) + " facets)");
  if (attrs) c.note("ignored nonzero attribute words (colors?) on " + num(attrs) + " facets");
  return m;
}

Mesh parse_stl_ascii(const char* b, const char* e, Ctx& c) {
  Text t(b, e, false);
  string_view tk = t.token();
  if (!ieq(tk, "solid")) c.fail_line(t.line, "expected 'solid', got " + show(tk));
  t.next_line();
  Mesh m;
  Welder w(m.positions, size_t(e - b) / 512 + 16);
  uint64_t facet = 0, corners = 0, polys = 0, solids = 1;
  bool ended = false;
  auto expect = [&](const char* kw) {
    string_view k = t.token();
    if (!ieq(k, kw))
      c.fail_line(t.line, "facet " + num(facet) + ": expected '" + kw + "', got " +
                              (k.empty() ? std::string("end of file") : show(k)));
  };
  auto number = [&](float& v) {
    string_view k = t.token();
    Num r = to_real(k, v);
    if (r != Num::Ok)
      c.fail_line(t.line, "facet " + num(facet) + ": " + (k.empty() ? std::string("unexpected end of file") : number_problem(k, r)));
  };
  std::vector<uint32_t> poly;
  Fan fan(m.triangles);
  for (;;) {
    tk = t.token();
    if (tk.empty()) break;
    if (ieq(tk, "endsolid")) {
      t.next_line();
      ended = true;
      continue;
    }
    if (ieq(tk, "solid") && ended) {
      t.next_line();
      ended = false;
      ++solids;
      continue;
    }
    if (!ieq(tk, "facet") || ended)
      c.fail_line(t.line, "expected 'facet' or 'endsolid', got " + show(tk));
    expect("normal");
    float v[3];
    for (float& x : v) number(x);
    expect("outer");
    expect("loop");
    size_t n = 0;
    fan.start();
    for (;;) {
      tk = t.token();
      if (ieq(tk, "endloop")) break;
      if (!ieq(tk, "vertex"))
        c.fail_line(t.line, "facet " + num(facet) + ": expected 'vertex' or 'endloop', got " +
                                (tk.empty() ? std::string("end of file") : show(tk)));
      for (float& x : v) number(x);
      for (float x : v)
        if (!std::isfinite(x)) c.fail_line(t.line, "facet " + num(facet) + ": " + nonfinite(x) + " coordinate");
      uint32_t id;
      if (!w.add(v, id)) c.fail_line(t.line, "too many vertices");
      fan.add(id);
      ++n;
    }
    if (n < 3) c.fail_line(t.line, "facet " + num(facet) + ": has " + num(n) + " vertices (at least 3 needed)");
    if (n > 3) ++polys;
    corners += n;
    expect("endfacet");
    ++facet;
  }
  if (!ended) c.note("missing endsolid");
  if (solids > 1) c.note("merged " + num(solids) + " solids");
  c.report().welded_vertices += corners - w.count();
  c.report().polygons_triangulated += polys;
  if (facet) c.note("ignored facet normals (" + num(facet) + " facets)");
  return m;
}

Mesh parse_stl(const uint8_t* d, size_t size, Ctx& c) {
  if (size == 0) c.fail("empty file");
  if (stl_binary(d, size)) return parse_stl_binary(d, size, c);
  return parse_stl_ascii(reinterpret_cast<const char*>(d), reinterpret_cast<const char*>(d) + size, c);
}

// ======================================================================================
// OBJ (tinyobjloader, after a validating scan of our own)
// ======================================================================================

// tinyobjloader maps unparsable numbers (garbage, "nan", "inf") silently to 0 and keeps
// only 8 bits of a polygon's corner count, so a first pass checks every number, index
// and statement and records each face's line and corner count.
struct ObjScan {
  uint64_t nv = 0, nvt = 0, nvn = 0;
  std::vector<uint32_t> face_line, face_corners;
  uint64_t colored = 0, vert_w = 0, vert_extra = 0, vt_w = 0, vn_extra = 0;
  std::map<std::string, uint64_t> ignored;  // statement keyword -> count
};

bool is_obj_space(char ch) { return ch == ' ' || ch == '\t'; }

void obj_scan(const char* b, const char* e, ObjScan& s, const Ctx& c) {
  size_t line = 0;
  string_view tk[8];
  for (const char* p = b; p < e;) {
    const char* le = p;
    while (le < e && *le != '\n' && *le != '\r') ++le;
    const char* next = le < e ? le + 1 : e;
    if (le < e && *le == '\r' && next < e && *next == '\n') ++next;
    ++line;
    // Tokenize [p, le).
    const char* q = p;
    p = next;
    auto tok = [&]() -> string_view {
      while (q < le && is_obj_space(*q)) ++q;
      const char* t0 = q;
      while (q < le && !is_obj_space(*q)) ++q;
      return string_view(t0, size_t(q - t0));
    };
    string_view kw = tok();
    if (kw.empty() || kw[0] == '#') continue;
    auto reals = [&](const char* what, uint64_t index, int at_least) -> int {
      int n = 0;
      for (string_view t = tok(); !t.empty(); t = tok()) {
        float v;
        Num r = to_real(t, v);
        if (r != Num::Ok) c.fail_line(line, std::string(what) + " " + num(index) + ": " + number_problem(t, r));
        if (!std::isfinite(v))
          c.fail_line(line, std::string(what) + " " + num(index) + ": " + nonfinite(v) + (n < 3 ? " coordinate" : " value"));
        if (n < 8) tk[n] = t;
        ++n;
      }
      if (n < at_least)
        c.fail_line(line, std::string(what) + " " + num(index) + ": expected " + num(at_least) + " values, got " + num(n));
      return n;
    };
    if (kw == "v") {
      int n = reals("vertex", s.nv, 3);
      if (n == 4) ++s.vert_w;
      if (n >= 6) ++s.colored;
      if (n == 5 || n > 6) ++s.vert_extra;
      ++s.nv;
    } else if (kw == "vt") {
      int n = reals("texture coordinate", s.nvt, 1);
      if (n >= 3) {
        float w = 0;
        to_real(tk[2], w);
        if (w != 0 || n > 3) ++s.vt_w;
      }
      ++s.nvt;
    } else if (kw == "vn") {
      if (reals("normal", s.nvn, 3) > 3) ++s.vn_extra;
      ++s.nvn;
    } else if (kw == "f") {
      uint32_t n = 0;
      for (string_view t = tok(); !t.empty(); t = tok(), ++n) {
        // v, v/t, v//n or v/t/n; 1-based, negative = relative to the count so far.
        string_view part[3];
        bool has[3] = {true, false, false};
        size_t s1 = t.find('/');
        part[0] = t.substr(0, s1);
        if (s1 != string_view::npos) {
          string_view rest = t.substr(s1 + 1);
          size_t s2 = rest.find('/');
          part[1] = rest.substr(0, s2);
          has[1] = s2 == string_view::npos || !part[1].empty();
          if (s2 != string_view::npos) {
            part[2] = rest.substr(s2 + 1);
            has[2] = true;
          }
        }
        const uint64_t limits[3] = {s.nv, s.nvt, s.nvn};
        static const char* const names[3] = {"vertex", "texture coordinate", "normal"};
        const std::string where = "face " + num(s.face_line.size()) + ": ";
        for (int k = 0; k < 3; ++k) {
          if (!has[k]) continue;
          int64_t idx = 0;
          Num r = to_int(part[k], idx);
          if (r == Num::Bad) c.fail_line(line, where + "bad corner " + show(t));
          if (idx == 0 && r == Num::Ok) c.fail_line(line, where + "index 0 in " + show(t) + " (OBJ indices start at 1)");
          if (r == Num::Range || idx > INT32_MAX || idx < INT32_MIN || (idx < 0 && uint64_t(-idx) > limits[k]))
            c.fail_line(line, where + names[k] + " index " + std::string(part[k]) + " out of range (" +
                                  num(limits[k]) + " defined so far)");
        }
      }
      if (n < 3) c.fail_line(line, "face " + num(s.face_line.size()) + ": has " + num(n) + " vertices (at least 3 needed)");
      s.face_line.push_back(static_cast<uint32_t>(std::min<size_t>(line, UINT32_MAX)));
      s.face_corners.push_back(n);
    } else {
      static const char* const known[] = {
          "l", "p", "o", "g", "s", "mg", "usemtl", "mtllib", "vp", "cstype", "deg", "bmat", "step",
          "curv", "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end", "con", "bevel",
          "c_interp", "d_interp", "lod", "usemap", "maplib", "shadow_obj", "trace_obj", "ctech",
          "stech", "call", "csh"};
      bool ok = std::any_of(std::begin(known), std::end(known), [&](const char* k) { return kw == k; });
      if (!ok) {
        ok = kw.size() <= 32 && std::all_of(kw.begin(), kw.end(), [](char ch) {
               return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_';
             });
        if (!ok) c.fail_line(line, "garbage: unknown statement " + show(kw));
      }
      ++s.ignored[std::string(kw)];
    }
  }
}

struct MemBuf : std::streambuf {
  MemBuf(const char* b, const char* e) {
    char* p = const_cast<char*>(b);
    setg(p, p, const_cast<char*>(e));
  }
};

// Builds an attribute from per-corner indices into `vals`: per-vertex when every vertex
// sees a single value, per-corner otherwise.
Attribute obj_attribute(int comps, const std::vector<float>& vals, const std::vector<uint32_t>& idx,
                        const std::vector<uint32_t>& tris, size_t nv) {
  Attribute a;
  a.components = comps;
  std::vector<int64_t> first(nv, -1);
  bool per_vertex = true;
  for (size_t i = 0; i < tris.size() && per_vertex; ++i) {
    int64_t& f = first[tris[i]];
    if (f < 0)
      f = idx[i];
    else if (f != idx[i])
      per_vertex = std::memcmp(&vals[size_t(f) * comps], &vals[size_t(idx[i]) * comps], sizeof(float) * comps) == 0;
  }
  if (per_vertex) {
    a.values.assign(nv * comps, 0.0f);
    for (size_t v = 0; v < nv; ++v)
      if (first[v] >= 0) std::memcpy(&a.values[v * comps], &vals[size_t(first[v]) * comps], sizeof(float) * comps);
  } else {
    a.values = vals;
    a.corners = idx;
  }
  return a;
}

Mesh parse_obj(const uint8_t* data, size_t size, Ctx& c) {
  const char* b = reinterpret_cast<const char*>(data);
  const char* e = b + size;
  ObjScan s;
  obj_scan(b, e, s, c);
  if (s.nv == 0 && s.face_line.empty() && s.ignored.empty()) c.fail("empty file");
  if (s.nv > kMaxVertices) c.fail("too many vertices");

  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  bool ok;
  {
    MemBuf buf(b, e);
    std::istream in(&buf);
    ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, nullptr, /*triangulate=*/false,
                          /*default_vcols_fallback=*/false);
  }
  auto lines_of = [](const std::string& text, const char* prefix, std::vector<std::string>& out) {
    std::map<std::string, size_t> seen;
    size_t i = 0;
    while (i < text.size()) {
      size_t j = text.find('\n', i);
      if (j == std::string::npos) j = text.size();
      std::string l = text.substr(i, j - i);
      i = j + 1;
      while (!l.empty() && std::isspace(static_cast<unsigned char>(l.back()))) l.pop_back();
      if (l.empty() || l == ".") continue;
      if (seen[l]++ == 0) out.push_back(prefix + l);
    }
  };
  if (!ok || !err.empty()) {
    std::vector<std::string> msgs;
    lines_of(err, "", msgs);
    std::string m = "tinyobjloader: ";
    for (size_t i = 0; i < msgs.size(); ++i) m += (i ? "; " : "") + msgs[i];
    if (msgs.empty()) m += "parse failed";
    c.fail(m);
  }

  const size_t nv = attrib.vertices.size() / 3, nvt = attrib.texcoords.size() / 2, nvn = attrib.normals.size() / 3;
  size_t nfaces = 0, ncorners = 0;
  for (auto& sh : shapes) {
    nfaces += sh.mesh.num_face_vertices.size();
    ncorners += sh.mesh.indices.size();
  }
  size_t scan_corners = 0;
  for (uint32_t n : s.face_corners) scan_corners += n;
  if (nv != s.nv || nvt != s.nvt || nvn != s.nvn || nfaces != s.face_line.size() || ncorners != scan_corners)
    c.fail("internal error: tinyobjloader read " + num(nv) + " vertices, " + num(nfaces) + " faces where " +
           num(s.nv) + " vertices, " + num(s.face_line.size()) + " faces were expected");

  // tinyobjloader's number parser is not ours: a value our scan accepted (say 0e510) can come
  // back infinite or NaN. Refuse it rather than pass it on.
  auto finite_or_fail = [&](const std::vector<float>& v, size_t per, const char* what) {
    for (size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        c.fail(std::string(what) + " " + num(i / per) + ": a coordinate does not parse to a finite float");
  };
  finite_or_fail(attrib.vertices, 3, "vertex");
  finite_or_fail(attrib.texcoords, 2, "texture coordinate");
  finite_or_fail(attrib.normals, 3, "normal");
  finite_or_fail(attrib.colors, 3, "vertex color");
  Mesh m;
  m.positions.assign(attrib.vertices.begin(), attrib.vertices.end());
  m.triangles.reserve((ncorners - 2 * nfaces) * 3);
  std::vector<uint32_t> tvt, tvn;  // per triangle corner
  size_t with_vt = 0, with_vn = 0, polys = 0;
  size_t face = 0;
  for (auto& sh : shapes) {
    const auto& ix = sh.mesh.indices;
    size_t at = 0;
    for (size_t k = 0; k < sh.mesh.num_face_vertices.size(); ++k, ++face) {
      const uint32_t n = s.face_corners[face];
      const size_t ln = s.face_line[face];
      auto check = [&](int i, size_t limit, const char* what, const char* plural) {
        if (i < 0 || size_t(i) >= limit)
          c.fail_line(ln, "face " + num(face) + ": " + what + " index " + std::to_string(int64_t(i) + 1) +
                              " out of range (" + num(limit) + " " + (limit == 1 ? what : plural) + ")");
      };
      for (uint32_t j = 0; j < n; ++j) {
        const tinyobj::index_t& x = ix[at + j];
        check(x.vertex_index, nv, "vertex", "vertices");
        if (x.texcoord_index != -1) check(x.texcoord_index, nvt, "texture coordinate", "texture coordinates");
        if (x.normal_index != -1) check(x.normal_index, nvn, "normal", "normals");
      }
      for (uint32_t j = 2; j < n; ++j) {
        const uint32_t cs[3] = {0, j - 1, j};
        for (uint32_t q : cs) {
          const tinyobj::index_t& x = ix[at + q];
          m.triangles.push_back(uint32_t(x.vertex_index));
          tvt.push_back(uint32_t(x.texcoord_index));
          tvn.push_back(uint32_t(x.normal_index));
          with_vt += x.texcoord_index != -1;
          with_vn += x.normal_index != -1;
        }
      }
      if (n > 3) ++polys;
      at += n;
    }
  }
  c.report().polygons_triangulated += polys;

  const size_t tc = m.triangles.size();
  if (with_vt == tc && tc) {
    m.uvs = obj_attribute(2, attrib.texcoords, tvt, m.triangles, nv);
  } else if (with_vt) {
    c.note("ignored texture coordinates: only " + num(with_vt) + " of " + num(tc) + " triangle corners have them");
  } else if (nvt) {
    c.note("ignored " + num(nvt) + " texture coordinates that no face uses");
  }
  if (with_vn == tc && tc) {
    m.normals = obj_attribute(3, attrib.normals, tvn, m.triangles, nv);
  } else if (with_vn) {
    c.note("ignored normals: only " + num(with_vn) + " of " + num(tc) + " triangle corners have them");
  } else if (nvn) {
    c.note("ignored " + num(nvn) + " normals that no face uses");
  }
  if (s.colored && s.colored == s.nv && attrib.colors.size() == nv * 3) {
    m.colors.components = 3;
    m.colors.values.assign(attrib.colors.begin(), attrib.colors.end());
    float mx = 0;
    for (float v : m.colors.values) mx = std::max(mx, v);
    const float div = mx > 1 ? 255.0f : 1.0f;
    if (mx > 1) c.note("vertex colors read as 0-255 values");
    size_t clamped = 0;
    for (float& v : m.colors.values) {
      v /= div;
      if (v < 0 || v > 1) {
        v = v < 0 ? 0.0f : 1.0f;
        ++clamped;
      }
    }
    if (clamped) c.note("clamped " + num(clamped) + " color values to [0,1]");
  } else if (s.colored) {
    c.note("ignored vertex colors: only " + num(s.colored) + " of " + num(s.nv) + " vertices have them");
  }
  if (s.vert_w) c.note("ignored the w coordinate of " + num(s.vert_w) + " vertices");
  if (s.vert_extra) c.note("ignored extra values on " + num(s.vert_extra) + " vertex lines");
  if (s.vt_w) c.note("ignored the third texture coordinate on " + num(s.vt_w) + " vt lines");
  if (s.vn_extra) c.note("ignored extra values on " + num(s.vn_extra) + " vn lines");
  for (auto& kv : s.ignored) c.note("ignored " + num(kv.second) + " '" + kv.first + "' statements");
  std::vector<std::string> msgs;
  lines_of(warn, "tinyobjloader warning: ", msgs);
  for (auto& w : msgs) c.note(w);
  return m;
}

// ======================================================================================
// Format detection
// ======================================================================================

MeshFormat sniff(const uint8_t* d, size_t size) {
  const char* b = reinterpret_cast<const char*>(d);
  if (size >= 4 && std::memcmp(b, "ply", 3) == 0 && (b[3] == '\n' || b[3] == '\r')) return MeshFormat::PLY;
  if (size >= 84 && 84 + 50 * uint64_t(ld32(d + 80, false)) == size) return MeshFormat::STL;
  Text t(b, b + size, true);
  if (!t.skip_blank()) return MeshFormat::Unknown;
  string_view tok = t.token_inline();
  OffKind k;
  std::string dummy;
  LoadReport rep;
  Ctx c(dummy, &rep);
  try {
    if (off_keyword(tok, k, c, 1)) return MeshFormat::OFF;
  } catch (const MeshError&) {
    return MeshFormat::OFF;  // an OFF variant we refuse; let the OFF reader say so
  }
  if (ieq(tok, "solid")) return MeshFormat::STL;
  static const char* const obj_kw[] = {"v", "vt", "vn", "f", "o", "g", "s", "mtllib", "usemtl"};
  for (auto* kw : obj_kw)
    if (tok == kw) return MeshFormat::OBJ;
  return MeshFormat::Unknown;
}

// ======================================================================================
// Writers
// ======================================================================================

class Out {
 public:
  explicit Out(const std::string& path) : path_(path) {
    f_ = std::fopen(path.c_str(), "wb");
    if (!f_) throw MeshError(path + ": cannot open for writing: " + std::strerror(errno));
    buf_.reserve(kCap + 256);
  }
  ~Out() {
    if (f_) std::fclose(f_);
  }
  Out(const Out&) = delete;
  Out& operator=(const Out&) = delete;

  void put(string_view s) {
    buf_.append(s.data(), s.size());
    if (buf_.size() >= kCap) flush();
  }
  void ch(char c) { buf_.push_back(c); }
  void u(uint64_t v) {
    char b[24];
    auto r = std::to_chars(b, b + sizeof b, v);
    buf_.append(b, r.ptr);
  }
  // Shortest representation that reads back to the same float.
  void f(float v, bool force_point = false) {
    char b[48];
    auto r = std::to_chars(b, b + sizeof b, v);
    buf_.append(b, r.ptr);
    if (force_point && string_view(b, size_t(r.ptr - b)).find_first_of(".e") == string_view::npos) buf_ += ".0";
  }
  // 9 significant digits (for readers whose number parsing is not correctly rounded).
  void f9(float v) {
    char b[48];
    auto r = std::to_chars(b, b + sizeof b, v, std::chars_format::general, 9);
    buf_.append(b, r.ptr);
  }
  void raw_f32(float v) {
    uint8_t b[4];
    st32le(b, bits_of(v));
    buf_.append(reinterpret_cast<const char*>(b), 4);
  }
  void raw_u32(uint32_t v) {
    uint8_t b[4];
    st32le(b, v);
    buf_.append(reinterpret_cast<const char*>(b), 4);
  }
  void raw_u8(uint8_t v) { buf_.push_back(static_cast<char>(v)); }
  void end_line() {
    buf_.push_back('\n');
    if (buf_.size() >= kCap) flush();
  }
  void maybe_flush() {
    if (buf_.size() >= kCap) flush();
  }
  void close() {
    flush();
    FILE* f = f_;
    f_ = nullptr;
    if (std::fclose(f) != 0) throw MeshError(path_ + ": write failed: " + std::strerror(errno));
  }

 private:
  static constexpr size_t kCap = 1 << 20;
  void flush() {
    if (!buf_.empty() && std::fwrite(buf_.data(), 1, buf_.size(), f_) != buf_.size())
      throw MeshError(path_ + ": write failed: " + std::strerror(errno));
    buf_.clear();
  }
  std::string path_;
  FILE* f_ = nullptr;
  std::string buf_;
};

// Checks a mesh before writing; returns which attributes are per-vertex and writable.
struct WriteSet {
  bool colors = false, normals = false, uvs = false;
  std::vector<std::string> skipped;  // per-corner attributes the format cannot hold
};

WriteSet check_mesh(const std::string& path, const Mesh& m, bool corners_ok) {
  const size_t nv = m.vertex_count();
  if (m.positions.size() % 3) throw MeshError(path + ": positions size is not a multiple of 3");
  if (m.triangles.size() % 3) throw MeshError(path + ": triangles size is not a multiple of 3");
  if (nv > kMaxVertices) throw MeshError(path + ": too many vertices");
  for (size_t i = 0; i < m.positions.size(); ++i)
    if (!std::isfinite(m.positions[i]))
      throw MeshError(path + ": vertex " + num(i / 3) + ": " + nonfinite(m.positions[i]) + " coordinate");
  for (size_t i = 0; i < m.triangles.size(); ++i)
    if (m.triangles[i] >= nv)
      throw MeshError(path + ": triangle " + num(i / 3) + ": vertex index " + num(m.triangles[i]) + " out of range (" +
                      num(nv) + " vertices)");
  WriteSet w;
  auto one = [&](const Attribute& a, const char* what, int c0, int c1, bool& flag, bool corners_allowed) {
    if (!a.present()) return;
    if (a.components < c0 || a.components > c1)
      throw MeshError(path + ": " + what + " have " + num(a.components) + " components");
    if (a.values.size() % a.components) throw MeshError(path + ": " + what + " size is not a multiple of components");
    if (a.per_corner()) {
      if (a.corners.size() != m.triangles.size())
        throw MeshError(path + ": " + what + " have " + num(a.corners.size()) + " corner indices for " +
                        num(m.triangles.size()) + " corners");
      const size_t n = a.values.size() / a.components;
      for (size_t i = 0; i < a.corners.size(); ++i)
        if (a.corners[i] >= n)
          throw MeshError(path + ": " + what + ": corner " + num(i) + " index " + num(a.corners[i]) + " out of range");
      if (corners_allowed)
        flag = true;
      else
        w.skipped.push_back(std::string("per-corner ") + what);
      return;
    }
    if (a.values.size() != nv * a.components)
      throw MeshError(path + ": " + what + " have " + num(a.values.size() / a.components) + " values for " + num(nv) +
                      " vertices");
    flag = true;
  };
  one(m.colors, "colors", 3, 4, w.colors, false);
  one(m.normals, "normals", 3, 3, w.normals, corners_ok);
  one(m.uvs, "uvs", 2, 2, w.uvs, corners_ok);
  return w;
}

uint8_t to_byte(float c) {
  if (!(c > 0)) return 0;
  if (c >= 1) return 255;
  return static_cast<uint8_t>(std::lround(c * 255.0f));
}

void write_ply(const std::string& path, const Mesh& m, bool ascii) {
  WriteSet w = check_mesh(path, m, false);
  const size_t nv = m.vertex_count(), nt = m.triangle_count();
  const int cc = w.colors ? m.colors.components : 0;
  Out o(path);
  o.put("ply\nformat ");
  o.put(ascii ? "ascii 1.0\n" : "binary_little_endian 1.0\n");
  o.put("comment written by Strata\n");
  for (auto& s : w.skipped) o.put("comment " + s + " not written (PLY holds per-vertex attributes)\n");
  o.put("element vertex ");
  o.u(nv);
  o.put("\nproperty float x\nproperty float y\nproperty float z\n");
  if (w.normals) o.put("property float nx\nproperty float ny\nproperty float nz\n");
  if (w.uvs) o.put("property float u\nproperty float v\n");
  if (cc) o.put("property uchar red\nproperty uchar green\nproperty uchar blue\n");
  if (cc == 4) o.put("property uchar alpha\n");
  o.put("element face ");
  o.u(nt);
  o.put(nv > uint64_t(INT32_MAX) ? "\nproperty list uchar uint vertex_indices\n"
                                 : "\nproperty list uchar int vertex_indices\n");
  o.put("end_header\n");
  for (size_t i = 0; i < nv; ++i) {
    float vals[8];
    int n = 0;
    for (int k = 0; k < 3; ++k) vals[n++] = m.positions[i * 3 + k];
    if (w.normals)
      for (int k = 0; k < 3; ++k) vals[n++] = m.normals.values[i * 3 + k];
    if (w.uvs)
      for (int k = 0; k < 2; ++k) vals[n++] = m.uvs.values[i * 2 + k];
    if (ascii) {
      for (int k = 0; k < n; ++k) {
        if (k) o.ch(' ');
        o.f(vals[k]);
      }
      for (int k = 0; k < cc; ++k) {
        o.ch(' ');
        o.u(to_byte(m.colors.values[i * cc + k]));
      }
      o.end_line();
    } else {
      for (int k = 0; k < n; ++k) o.raw_f32(vals[k]);
      for (int k = 0; k < cc; ++k) o.raw_u8(to_byte(m.colors.values[i * cc + k]));
      o.maybe_flush();
    }
  }
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t* tri = &m.triangles[t * 3];
    if (ascii) {
      o.put("3 ");
      o.u(tri[0]);
      o.ch(' ');
      o.u(tri[1]);
      o.ch(' ');
      o.u(tri[2]);
      o.end_line();
    } else {
      o.raw_u8(3);
      for (int k = 0; k < 3; ++k) o.raw_u32(tri[k]);
      o.maybe_flush();
    }
  }
  o.close();
}

void write_off(const std::string& path, const Mesh& m) {
  WriteSet w = check_mesh(path, m, false);
  const size_t nv = m.vertex_count(), nt = m.triangle_count();
  const int cc = w.colors ? m.colors.components : 0;
  Out o(path);
  if (w.uvs) o.put("ST");
  if (cc) o.put("C");
  if (w.normals) o.put("N");
  o.put("OFF\n# written by Strata\n");
  for (auto& s : w.skipped) o.put("# " + s + " not written (OFF holds per-vertex attributes)\n");
  o.u(nv);
  o.ch(' ');
  o.u(nt);
  o.put(" 0\n");
  for (size_t i = 0; i < nv; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (k) o.ch(' ');
      o.f(m.positions[i * 3 + k]);
    }
    if (w.normals)
      for (int k = 0; k < 3; ++k) {
        o.ch(' ');
        o.f(m.normals.values[i * 3 + k]);
      }
    for (int k = 0; k < cc; ++k) {  // floats with a decimal point: read back as 0-1
      o.ch(' ');
      o.f(std::min(1.0f, std::max(0.0f, m.colors.values[i * cc + k])), true);
    }
    if (w.uvs)
      for (int k = 0; k < 2; ++k) {
        o.ch(' ');
        o.f(m.uvs.values[i * 2 + k]);
      }
    o.end_line();
  }
  for (size_t t = 0; t < nt; ++t) {
    o.put("3 ");
    o.u(m.triangles[t * 3]);
    o.ch(' ');
    o.u(m.triangles[t * 3 + 1]);
    o.ch(' ');
    o.u(m.triangles[t * 3 + 2]);
    o.end_line();
  }
  o.close();
}

void write_obj(const std::string& path, const Mesh& m) {
  WriteSet w = check_mesh(path, m, true);
  const size_t nv = m.vertex_count(), nt = m.triangle_count();
  const int cc = w.colors ? m.colors.components : 0;
  Out o(path);
  o.put("# written by Strata\n");
  if (cc == 4) o.put("# vertex alpha not written (OBJ vertex colors are RGB)\n");
  for (auto& s : w.skipped) o.put("# " + s + " not written\n");
  for (size_t i = 0; i < nv; ++i) {
    o.put("v ");
    for (int k = 0; k < 3; ++k) {
      if (k) o.ch(' ');
      o.f9(m.positions[i * 3 + k]);
    }
    for (int k = 0; k < std::min(cc, 3); ++k) {
      o.ch(' ');
      o.f9(m.colors.values[i * cc + k]);
    }
    o.end_line();
  }
  auto values = [&](const Attribute& a, const char* kw) {
    const size_t n = a.values.size() / a.components;
    for (size_t i = 0; i < n; ++i) {
      o.put(kw);
      for (int k = 0; k < a.components; ++k) {
        o.ch(' ');
        o.f9(a.values[i * a.components + k]);
      }
      o.end_line();
    }
  };
  if (w.uvs) values(m.uvs, "vt");
  if (w.normals) values(m.normals, "vn");
  for (size_t t = 0; t < nt; ++t) {
    o.ch('f');
    for (int k = 0; k < 3; ++k) {
      const size_t c = t * 3 + k;
      o.ch(' ');
      o.u(uint64_t(m.triangles[c]) + 1);
      if (w.uvs || w.normals) {
        o.ch('/');
        if (w.uvs) o.u(uint64_t(m.uvs.per_corner() ? m.uvs.corners[c] : m.triangles[c]) + 1);
        if (w.normals) {
          o.ch('/');
          o.u(uint64_t(m.normals.per_corner() ? m.normals.corners[c] : m.triangles[c]) + 1);
        }
      }
    }
    o.end_line();
  }
  o.close();
}

std::string lower_ext(const std::string& path) {
  size_t slash = path.find_last_of("/\\");
  size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string e = path.substr(dot + 1);
  for (char& ch : e) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return e;
}

}  // namespace

// ======================================================================================
// Public interface
// ======================================================================================

MeshFormat format_from_path(const std::string& path) {
  const std::string e = lower_ext(path);
  if (e == "off" || e == "coff") return MeshFormat::OFF;
  if (e == "ply") return MeshFormat::PLY;
  if (e == "obj") return MeshFormat::OBJ;
  if (e == "stl") return MeshFormat::STL;
  return MeshFormat::Unknown;
}

Mesh parse_mesh(const uint8_t* data, size_t size, MeshFormat format, const std::string& name, LoadReport* report) {
  Ctx c(name, report);
  if (size == 0) c.fail("empty file");
  if (!data) c.fail("no data");
  if (format == MeshFormat::Unknown) {
    format = sniff(data, size);
    if (format == MeshFormat::Unknown) c.fail("cannot tell the mesh format from the content");
  }
  const char* b = reinterpret_cast<const char*>(data);
  switch (format) {
    case MeshFormat::OFF: return parse_off(b, b + size, c);
    case MeshFormat::PLY: return parse_ply(data, size, c);
    case MeshFormat::OBJ: return parse_obj(data, size, c);
    case MeshFormat::STL: return parse_stl(data, size, c);
    default: break;
  }
  c.fail("unknown mesh format");
}

Mesh load_mesh(const std::string& path, LoadReport* report) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw MeshError(path + ": cannot open: " + std::strerror(errno));
  std::unique_ptr<FILE, int (*)(FILE*)> guard(f, &std::fclose);
  std::vector<uint8_t> data;
  std::error_code ec;
  const uintmax_t expect = std::filesystem::file_size(path, ec);  // fails for pipes: read in chunks
  if (!ec && expect > 0) {
    data.resize(static_cast<size_t>(expect));
    data.resize(std::fread(data.data(), 1, data.size(), f));
  }
  uint8_t buf[1 << 16];  // the rest, if the file grew, or all of a pipe
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) data.insert(data.end(), buf, buf + n);
  if (std::ferror(f)) throw MeshError(path + ": read failed: " + std::strerror(errno));
  return parse_mesh(data.data(), data.size(), format_from_path(path), path, report);
}

void save_mesh(const std::string& path, const Mesh& mesh, bool ascii) {
  switch (format_from_path(path)) {
    case MeshFormat::PLY: write_ply(path, mesh, ascii); return;
    case MeshFormat::OFF: write_off(path, mesh); return;
    case MeshFormat::OBJ: write_obj(path, mesh); return;
    case MeshFormat::STL: throw MeshError(path + ": writing STL is not supported (use .ply, .obj or .off)");
    default: break;
  }
  throw MeshError(path + ": unknown mesh file extension (use .ply, .obj or .off)");
}

}  // namespace strata
