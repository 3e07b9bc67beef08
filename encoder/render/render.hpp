// Strata render: pictures of a stream's levels, and the small image toolkit behind them
// (an RGB image, lines, a built-in 5x7 bitmap font and a PNG writer through libpng).
// Encoder-side tool code: host C++17 with the STL; errors are std::runtime_error with a
// message that says what was wrong. Nothing here is used by the decoder.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace strata::render {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
  bool operator!=(const Rgb& o) const { return !(*this == o); }
};

// 8-bit RGB, rows top to bottom.
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // 3 * width * height

  Image() = default;
  Image(int w, int h, Rgb fill);
  Rgb at(int x, int y) const;
  void set(int x, int y, Rgb c);                // ignored outside the image
  void blend(int x, int y, Rgb c, double alpha);  // alpha in [0, 1]
  void fill_rect(int x0, int y0, int w, int h, Rgb c);
  // Copies `src` with its top-left corner at (x, y), clipped.
  void paste(const Image& src, int x, int y);
};

// A straight line from (x0, y0) to (x1, y1), `width` pixels wide (square pen), clipped.
void draw_line(Image& img, double x0, double y0, double x1, double y1, Rgb c, int width = 1);

// ---- Text: a built-in 5x7 font (ASCII letters, digits and . , : ; - + / ( ) [ ] % = _ # < > ? * | ' and space).
// A glyph cell is 6x8 pixels at scale 1 (one column and one row of spacing); a character the
// font lacks is drawn as '?'.
constexpr int kGlyphW = 5, kGlyphH = 7, kCellW = 6, kCellH = 8;
bool has_glyph(char ch);
int text_width(const std::string& s, int scale = 1);  // pixels, without the trailing spacing
int text_height(int scale = 1);                       // kGlyphH * scale
// Draws s with its top-left corner at (x, y).
void draw_text(Image& img, int x, int y, const std::string& s, Rgb c, int scale = 1);

// ---- PNG (libpng): 8-bit RGB, no time stamp or other varying chunk, so the same image gives
// the same bytes.
std::vector<uint8_t> encode_png(const Image& img);
void write_png(const std::string& path, const Image& img);

// "75,408"
std::string thousands(uint64_t v);

// ---- Levels of a stream, side by side.
struct RenderOptions {
  // Levels to draw: "all", or a comma-separated list of level numbers and "last" (e.g.
  // "0,2,last"). In the order given; a level may not repeat.
  std::string levels = "all";
  int width = 0, height = 0;  // the whole image; 0: 320 per panel by 360
  bool edges = false;         // overlay the triangle edges
  bool smooth = false;        // Gouraud (vertex normals) instead of flat shading
  bool stream_normals = false;  // Gouraud with the stream's decoded normals (streams with normals;
                                // with STRATA_FLAG_NORMALS_LAST a coarse level's are computed)
  int uv_checker = 0;         // > 0: modulate by a checkerboard of this many squares per uv unit
                              // (streams with uvs; shows the texture mapping and its seams)
  double azimuth = 30, elevation = 20;  // degrees: camera direction around the vertical (y) axis
  // Geomorph parameters in [0, 1]: each level is drawn once per value t, its vertices at
  // parent + t * (position - parent) (the export's parent positions, and parent normals with
  // stream_normals): 0 is the level before's surface with this level's triangles, 1 the level.
  // Empty: every level as it is.
  std::vector<double> morph;
};

// One decoded level, as the panel label reports it.
struct LevelMesh {
  uint32_t level = 0;
  uint32_t triangles = 0, vertices = 0;
  uint64_t bytes = 0;  // stream bytes needed to reach this level (strata_decode_result.bytes_used)
  uint64_t stream_bytes = 0;  // the whole stream
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  std::vector<float> uvs;      // 2 per vertex, when the stream has them
  std::vector<float> normals;  // 3 per vertex, when the stream has them
  std::vector<float> parents;         // 3 per vertex: geomorph starts (strata_mesh_view.parent_positions)
  std::vector<float> parent_normals;  // 3 per vertex, when the stream has normals
  double morph = -1;  // >= 0: positions (and normals) blended from the parents by this much
};

// Parses a --morph list: comma-separated numbers in [0, 1]. Throws on a bad list.
std::vector<double> parse_morph(const std::string& spec);

// The level blended from its parents by t (geomorph), as RenderOptions::morph draws it.
LevelMesh geomorph(const LevelMesh& m, double t);

// How far level k's geomorph starts from the level before, in pictures: the level before,
// level k at t = 0 and level k itself drawn side by side with one camera (flat shading, no
// edges; panels of panel_w x height). mesh: the level before's mesh pixels; at_start,
// at_level: those where the t = 0 picture and level k's differ from it (a channel by more
// than 3 of 255). levels: decode_levels of every level; 1 <= k < levels.size().
struct GeomorphPop {
  size_t mesh = 0, at_start = 0, at_level = 0;
};
GeomorphPop geomorph_pop(const std::vector<LevelMesh>& levels, size_t k, int panel_w, int height);

// Parses a level list against a stream with `level_count` levels. Throws on a bad list.
std::vector<uint32_t> parse_levels(const std::string& spec, uint32_t level_count);

// Decodes the given levels of a stream through the public decoder API (strata_decode_ex with
// max_level). Throws with the decoder's status name on a bad stream.
std::vector<LevelMesh> decode_levels(const uint8_t* data, size_t size, const std::vector<uint32_t>& levels);

// Layout of the picture: panels left to right, each a mesh area of panel_h rows above a label
// strip of label_h rows; panel i spans columns [x_of(i), x_of(i + 1)).
struct Layout {
  int width = 0, height = 0, panels = 0;
  int panel_h = 0, label_h = 0, text_scale = 1;
  int x_of(int i) const { return (int)((int64_t)width * i / panels); }
};
Layout layout_for(int panels, int width, int height);  // width/height 0: the defaults. Throws if too small.

// Draws the levels with one camera, fitted to the bounding box of the finest level given.
Image render_levels(const std::vector<LevelMesh>& levels, const RenderOptions& options);

// parse_levels + decode_levels + render_levels.
Image render_stream(const uint8_t* data, size_t size, const RenderOptions& options,
                    std::vector<LevelMesh>* decoded = nullptr);

constexpr Rgb kBackground{255, 255, 255};

}  // namespace strata::render
