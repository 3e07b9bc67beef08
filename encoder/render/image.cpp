// The image toolkit: pixels, lines, and the PNG writer (libpng).
#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "render.hpp"

namespace strata::render {

Image::Image(int w, int h, Rgb fill) : width(w), height(h) {
  if (w <= 0 || h <= 0 || (int64_t)w * h > ((int64_t)1 << 28))
    throw std::runtime_error("image size " + std::to_string(w) + "x" + std::to_string(h) + " is out of range");
  rgb.resize(3 * (size_t)w * (size_t)h);
  for (size_t i = 0; i < rgb.size(); i += 3) rgb[i] = fill.r, rgb[i + 1] = fill.g, rgb[i + 2] = fill.b;
}

Rgb Image::at(int x, int y) const {
  const size_t i = 3 * ((size_t)y * (size_t)width + (size_t)x);
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

void Image::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  const size_t i = 3 * ((size_t)y * (size_t)width + (size_t)x);
  rgb[i] = c.r, rgb[i + 1] = c.g, rgb[i + 2] = c.b;
}

void Image::blend(int x, int y, Rgb c, double alpha) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  alpha = std::clamp(alpha, 0.0, 1.0);
  const size_t i = 3 * ((size_t)y * (size_t)width + (size_t)x);
  auto mix = [&](uint8_t a, uint8_t b) { return (uint8_t)std::lround(a * (1 - alpha) + b * alpha); };
  rgb[i] = mix(rgb[i], c.r), rgb[i + 1] = mix(rgb[i + 1], c.g), rgb[i + 2] = mix(rgb[i + 2], c.b);
}

void Image::fill_rect(int x0, int y0, int w, int h, Rgb c) {
  const int xa = std::max(0, x0), ya = std::max(0, y0);
  const int xb = std::min(width, x0 + w), yb = std::min(height, y0 + h);
  for (int y = ya; y < yb; ++y)
    for (int x = xa; x < xb; ++x) set(x, y, c);
}

void Image::paste(const Image& src, int x, int y) {
  for (int j = 0; j < src.height; ++j)
    for (int i = 0; i < src.width; ++i) set(x + i, y + j, src.at(i, j));
}

void draw_line(Image& img, double x0, double y0, double x1, double y1, Rgb c, int width) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
  const double dx = x1 - x0, dy = y1 - y0;
  const int steps = (int)std::ceil(std::max(std::fabs(dx), std::fabs(dy))) + 1;
  if (steps > 1 << 20) return;  // far outside any image this draws
  const int lo = -(width - 1) / 2;
  for (int s = 0; s <= steps; ++s) {
    const double t = (double)s / steps;
    const int x = (int)std::lround(x0 + dx * t), y = (int)std::lround(y0 + dy * t);
    img.fill_rect(x + lo, y + lo, width, width, c);
  }
}

std::string thousands(uint64_t v) {
  std::string d = std::to_string(v), out;
  for (size_t i = 0; i < d.size(); ++i) {
    if (i && (d.size() - i) % 3 == 0) out += ',';
    out += d[i];
  }
  return out;
}

namespace {

void png_write_cb(png_structp p, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(p));
  out->insert(out->end(), data, data + n);
}
void png_flush_cb(png_structp) {}

// Kept free of objects with destructors: libpng reports errors by longjmp.
bool png_encode(const Image& img, std::vector<uint8_t>* out, char* err, size_t err_size) {
  png_structp p = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!p) {
    std::snprintf(err, err_size, "png_create_write_struct failed");
    return false;
  }
  png_infop info = png_create_info_struct(p);
  if (!info) {
    png_destroy_write_struct(&p, nullptr);
    std::snprintf(err, err_size, "png_create_info_struct failed");
    return false;
  }
  if (setjmp(png_jmpbuf(p))) {
    png_destroy_write_struct(&p, &info);
    std::snprintf(err, err_size, "libpng failed to write the image");
    return false;
  }
  png_set_write_fn(p, out, png_write_cb, png_flush_cb);
  png_set_compression_level(p, 9);
  png_set_IHDR(p, info, (png_uint_32)img.width, (png_uint_32)img.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(p, info);
  for (int y = 0; y < img.height; ++y)
    png_write_row(p, const_cast<png_bytep>(img.rgb.data() + 3 * (size_t)y * (size_t)img.width));
  png_write_end(p, nullptr);
  png_destroy_write_struct(&p, &info);
  return true;
}

}  // namespace

std::vector<uint8_t> encode_png(const Image& img) {
  if (img.width <= 0 || img.height <= 0 || img.rgb.size() != 3 * (size_t)img.width * (size_t)img.height)
    throw std::runtime_error("encode_png: the image is empty or its pixel buffer has the wrong size");
  std::vector<uint8_t> out;
  out.reserve(img.rgb.size() / 4 + 1024);
  char err[128] = {0};
  if (!png_encode(img, &out, err, sizeof err)) throw std::runtime_error(std::string("encode_png: ") + err);
  return out;
}

void write_png(const std::string& path, const Image& img) {
  std::vector<uint8_t> png = encode_png(img);
  std::ofstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  f.write(reinterpret_cast<const char*>(png.data()), (std::streamsize)png.size());
  if (!f) throw std::runtime_error(path + ": write failed");
}

}  // namespace strata::render
