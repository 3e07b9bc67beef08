// strata render: pictures of a stream's levels, read back with libpng.
#include <png.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstring>
#include <set>
#include <stdexcept>

#include "meshgen.hpp"
#include "render.hpp"
#include "strata/decoder.h"
#include "strata/encoder.hpp"

namespace {

using strata::render::Image;
using strata::render::RenderOptions;

std::vector<uint8_t> stream_of(const strata::Mesh& m) {
  strata::EncodeOptions o;
  return strata::encode(m, o);
}

// Decodes a PNG with libpng's simplified API into 8-bit RGB.
Image read_png(const std::vector<uint8_t>& png) {
  png_image im;
  std::memset(&im, 0, sizeof im);
  im.version = PNG_IMAGE_VERSION;
  REQUIRE(png_image_begin_read_from_memory(&im, png.data(), png.size()) != 0);
  im.format = PNG_FORMAT_RGB;
  Image out;
  out.width = (int)im.width;
  out.height = (int)im.height;
  out.rgb.resize(PNG_IMAGE_SIZE(im));
  REQUIRE(png_image_finish_read(&im, nullptr, out.rgb.data(), 0, nullptr) != 0);
  return out;
}

// Pixels of [x0, x1) x [y0, y1) that differ from the background.
size_t ink(const Image& img, int x0, int x1, int y0, int y1) {
  size_t n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) n += img.at(x, y) != strata::render::kBackground;
  return n;
}

uint32_t level_count(const std::vector<uint8_t>& s) {
  strata_header h;
  size_t need = 0;
  REQUIRE(strata_peek_header(s.data(), s.size(), &h, &need) == STRATA_OK);
  return h.level_count;
}

}  // namespace

TEST_CASE("render: every level of a sphere, as a PNG that reads back", "[render]") {
  const std::vector<uint8_t> s = stream_of(meshgen::sphere(24, 32));
  const uint32_t L = level_count(s);
  REQUIRE(L >= 3);
  RenderOptions o;
  o.levels = "all";
  o.edges = true;
  o.width = 200 * (int)L;
  o.height = 260;
  std::vector<strata::render::LevelMesh> lv;
  const Image img = strata::render::render_stream(s.data(), s.size(), o, &lv);
  const std::vector<uint8_t> png = strata::render::encode_png(img);
  const std::vector<uint8_t> png2 = strata::render::encode_png(strata::render::render_stream(s.data(), s.size(), o));
  CHECK(png == png2);  // deterministic, byte for byte

  const Image back = read_png(png);
  REQUIRE(back.width == o.width);
  REQUIRE(back.height == o.height);
  CHECK(back.rgb == img.rgb);  // lossless

  // One panel per level, coarsest first, with the decoder's counts and byte offsets.
  REQUIRE(lv.size() == L);
  std::vector<strata_level_info> info(L);
  uint32_t complete = 0;
  REQUIRE(strata_stream_levels(s.data(), s.size(), info.data(), L, &complete) == STRATA_OK);
  REQUIRE(complete == L);
  for (uint32_t k = 0; k < L; ++k) {
    CHECK(lv[k].level == k);
    CHECK(lv[k].triangles == info[k].triangle_count);
    CHECK(lv[k].bytes == info[k].end_offset);
  }
  CHECK(lv.back().bytes == s.size());

  const strata::render::Layout l = strata::render::layout_for((int)L, o.width, o.height);
  REQUIRE(l.panel_h + l.label_h == o.height);
  std::vector<std::vector<uint8_t>> panels;
  for (int i = 0; i < (int)L; ++i) {
    const int x0 = l.x_of(i) + 1, x1 = l.x_of(i + 1);
    const size_t area = (size_t)(x1 - x0) * (size_t)l.panel_h;
    const size_t mesh_ink = ink(back, x0, x1, 0, l.panel_h);
    INFO("panel " << i);
    // Not blank. The coarsest levels of a sphere are small and flat (level 0 is a handful
    // of triangles), so only the finest must fill a good part of its panel.
    CHECK(mesh_ink > area / 500);
    CHECK(mesh_ink < area * 9 / 10);  // the camera leaves a margin around the mesh
    if (i + 1 == (int)L) CHECK(mesh_ink > area / 5);
    CHECK(ink(back, x0, x1, l.panel_h + 1, o.height) > 0);  // the label
    std::vector<uint8_t> px;
    for (int y = 0; y < l.panel_h; ++y)
      for (int x = x0; x < x0 + 150; ++x) {
        strata::render::Rgb c = back.at(x, y);
        px.insert(px.end(), {c.r, c.g, c.b});
      }
    panels.push_back(px);
  }
  // The levels look different: the coarsest and the finest panel are not the same picture.
  CHECK(panels.front() != panels.back());
}

TEST_CASE("render: a chosen list of levels, flat and smooth, and the default size", "[render]") {
  const std::vector<uint8_t> s = stream_of(meshgen::genus3());
  const uint32_t L = level_count(s);
  RenderOptions o;
  o.levels = "last,0";
  std::vector<strata::render::LevelMesh> lv;
  const Image flat = strata::render::render_stream(s.data(), s.size(), o, &lv);
  REQUIRE(lv.size() == 2);
  CHECK(lv[0].level == L - 1);
  CHECK(lv[1].level == 0);
  const strata::render::Layout l = strata::render::layout_for(2, 0, 0);
  CHECK(flat.width == l.width);
  CHECK(flat.height == l.height);
  CHECK(flat.width == 2 * (l.x_of(1) - l.x_of(0)));
  o.smooth = true;
  const Image smooth = strata::render::render_stream(s.data(), s.size(), o);
  CHECK(smooth.width == flat.width);
  CHECK(smooth.rgb != flat.rgb);
  o.smooth = false;
  o.azimuth = 120;
  o.elevation = -30;
  CHECK(strata::render::render_stream(s.data(), s.size(), o).rgb != flat.rgb);
}

TEST_CASE("render: --stream-normals shades with the decoded normals, a coarse level's are its own surface's", "[render]") {
  // Normals at the finest level (the default): a coarse level's normals are its stars'
  // area-weighted normals, what --smooth computes itself; the finest level's are the input's.
  strata::Mesh m = meshgen::genus3();
  meshgen::with_attributes(m, false, true, false);
  const std::vector<uint8_t> s = stream_of(m);
  strata_header h;
  size_t need = 0;
  REQUIRE(strata_peek_header(s.data(), s.size(), &h, &need) == STRATA_OK);
  REQUIRE((h.flags & STRATA_FLAG_NORMALS_LAST));
  RenderOptions o;
  o.levels = "1";
  const Image flat = strata::render::render_stream(s.data(), s.size(), o);
  o.smooth = true;
  const Image smooth = strata::render::render_stream(s.data(), s.size(), o);
  o.smooth = false;
  o.stream_normals = true;
  std::vector<strata::render::LevelMesh> lv;
  const Image given = strata::render::render_stream(s.data(), s.size(), o, &lv);
  REQUIRE(lv.size() == 1);
  REQUIRE(lv[0].normals.size() == lv[0].positions.size());
  REQUIRE(given.rgb.size() == smooth.rgb.size());
  // Pixel by pixel: within a few levels of --smooth (10-bit octahedral codes), far from flat.
  double d_smooth = 0, d_flat = 0;
  for (size_t i = 0; i < given.rgb.size(); ++i) {
    d_smooth += std::abs((int)given.rgb[i] - (int)smooth.rgb[i]);
    d_flat += std::abs((int)given.rgb[i] - (int)flat.rgb[i]);
  }
  INFO("mean differences: from smooth " << d_smooth / given.rgb.size() << ", from flat " << d_flat / given.rgb.size());
  CHECK(d_smooth < 0.25 * d_flat);
  CHECK(d_smooth / given.rgb.size() < 0.5);
}

TEST_CASE("render: --morph 0 draws the level before's surface, 1 the level itself", "[render]") {
  // A geomorph starts every vertex at its parent. A contraction level's new vertices come out
  // of the point they expand from and its survivors start where they were, so at t = 0 it is
  // the level before, pixel for pixel but for rounding (its new triangles are degenerate). A
  // layering level's contour vertex starts at the end vR of the edge it splits: exact with at
  // most two neighbours on each side; with more, the rest of each side's polygon is fanned
  // from vR instead of vL. A returning contour's vertex starts at the middle chord of its gap.
  // So a layering level starts close to the level before (on a smooth sphere within 0.5% of
  // the pixels), not exactly (on the corners of blocky meshes, within 2% of the pixels or the
  // level's own difference). At t = 1 every level is itself. Every level of a sphere
  // (layering levels), genus 3 and a voxel surface (contraction levels, then layering ones).
  size_t contraction_levels = 0;
  int mesh_index = 0;
  for (const strata::Mesh& m : {meshgen::sphere(24, 32), meshgen::genus3(),
                                meshgen::voxel_surface(9, 5, 2, {{1, 1, 0}, {3, 3, 1}, {6, 2, 0}})}) {
    const bool smooth = mesh_index++ == 0;
    const std::vector<uint8_t> s = stream_of(m);
    const uint32_t L = level_count(s);
    REQUIRE(L >= 3);
    std::vector<strata_level_info> info(L);
    uint32_t got = 0;
    REQUIRE(strata_stream_levels(s.data(), s.size(), info.data(), L, &got) == STRATA_OK);
    REQUIRE(got == L);
    std::vector<uint32_t> all;
    for (uint32_t k = 0; k < L; ++k) all.push_back(k);
    const std::vector<strata::render::LevelMesh> lv = strata::render::decode_levels(s.data(), s.size(), all);
    CHECK(lv[0].parents == lv[0].positions);  // the base has no level before
    size_t changed = 0;
    for (uint32_t k = 1; k < L; ++k) {
      // The level before, level k at t = 0 and at t = 1, drawn with one camera.
      const strata::render::LevelMesh t0 = strata::render::geomorph(lv[k], 0), t1 = strata::render::geomorph(lv[k], 1);
      CHECK(t0.positions == lv[k].parents);
      CHECK(t1.positions == lv[k].positions);
      const strata::render::GeomorphPop p = strata::render::geomorph_pop(lv, k, 160, 200);
      const size_t inked = p.mesh, off_start = p.at_start, off_level = p.at_level;
      INFO("level " << k << " (kind " << info[k].kind << "): " << inked << " mesh pixels, " << off_start
                    << " differ at t = 0, " << off_level << " at t = 1");
      REQUIRE(inked > 500);
      if (info[k].kind == STRATA_LEVEL_CONTRACTION) {
        ++contraction_levels;
        CHECK(off_start * 1000 <= inked);  // (a few pixels of rounding at most: none here so far)
      } else if (smooth) {
        CHECK(off_start * 200 <= inked);
      } else {
        CHECK(off_start <= std::max(inked / 50, off_level));
      }
      changed += off_level * 50 > inked;  // the level itself looks different (2% of the pixels)
    }
    CHECK(changed >= 1);  // so the comparisons can see a difference
  }
  CHECK(contraction_levels >= 5);
  CHECK(strata::render::parse_morph("0,0.5,1") == std::vector<double>{0, 0.5, 1});
  CHECK(strata::render::parse_morph("1,.25,0.") == std::vector<double>{1, 0.25, 0});
  for (const char* bad : {"", "1.5", "-0.1", "0,,1", "x", "0.5x", " 0.5", "0x0.8", "1e-1", ".", "0..5", "nan"})
    CHECK_THROWS_WITH(strata::render::parse_morph(bad), Catch::Contains("--morph takes"));
}

TEST_CASE("render: level lists", "[render]") {
  using strata::render::parse_levels;
  CHECK(parse_levels("all", 3) == std::vector<uint32_t>{0, 1, 2});
  CHECK(parse_levels("0,2,last", 5) == std::vector<uint32_t>{0, 2, 4});
  CHECK(parse_levels("last", 1) == std::vector<uint32_t>{0});
  CHECK_THROWS_WITH(parse_levels("0,7", 5), Catch::Contains("no level 7") && Catch::Contains("0 to 4"));
  CHECK_THROWS_WITH(parse_levels("1,1", 5), Catch::Contains("twice"));
  CHECK_THROWS_WITH(parse_levels("0,,2", 5), Catch::Contains("comma-separated"));
  CHECK_THROWS_WITH(parse_levels("-1", 5), Catch::Contains("comma-separated"));
  CHECK_THROWS_WITH(parse_levels("", 5), Catch::Contains("comma-separated"));
}

TEST_CASE("render: bad streams and sizes are refused with a message", "[render]") {
  const std::vector<uint8_t> s = stream_of(meshgen::sphere(12, 16));
  RenderOptions o;
  std::vector<uint8_t> junk(200, 0x55);
  CHECK_THROWS_WITH(strata::render::render_stream(junk.data(), junk.size(), o), Catch::Contains("STRATA_E_MAGIC"));
  CHECK_THROWS_WITH(strata::render::render_stream(s.data(), 10, o), Catch::Contains("STRATA_E_TRUNCATED"));
  std::vector<uint8_t> cut(s.begin(), s.begin() + (long)s.size() - 1);
  CHECK_THROWS_WITH(strata::render::render_stream(cut.data(), cut.size(), o), Catch::Contains("level"));
  o.width = 40;
  o.height = 300;
  CHECK_THROWS_WITH(strata::render::render_stream(s.data(), s.size(), o), Catch::Contains("too small"));
}

TEST_CASE("render: the font has every character the labels and plots use", "[render]") {
  for (char c : std::string("0123456789 .,:;-+/()[]%=_#<>?*|'"))
    CHECK(strata::render::has_glyph(c));
  for (char c = 'a'; c <= 'z'; ++c) CHECK(strata::render::has_glyph(c));
  for (char c = 'A'; c <= 'Z'; ++c) CHECK(strata::render::has_glyph(c));
  CHECK_FALSE(strata::render::has_glyph('~'));
  CHECK(strata::render::text_width("ab", 2) == 2 * (2 * strata::render::kCellW - 1));
  // Distinct characters look different, and each has ink (except the space).
  std::set<std::vector<uint8_t>> seen;
  const std::string all = "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.,:;-+/()[]%=_#<>?*|'";
  for (char c : all) {
    Image img(strata::render::kGlyphW, strata::render::kGlyphH, strata::render::kBackground);
    strata::render::draw_text(img, 0, 0, std::string(1, c), {0, 0, 0});
    INFO("glyph '" << c << "'");
    CHECK(ink(img, 0, img.width, 0, img.height) > 0);
    CHECK(seen.insert(img.rgb).second);
  }
  CHECK(strata::render::thousands(75408) == "75,408");
  CHECK(strata::render::thousands(999) == "999");
  CHECK(strata::render::thousands(1000000) == "1,000,000");
}
