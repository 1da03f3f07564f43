#include "rotorsweep/image.hpp"

#include <png.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "font5x7.hpp"
#include "rotorsweep/output.hpp"

namespace rotorsweep {

rgb_image::rgb_image(int width, int height, rgb bg)
    : w_(width), h_(height), px_(std::size_t(width) * height * 3) {
  for (std::size_t i = 0; i < px_.size(); i += 3) {
    px_[i] = bg.r;
    px_[i + 1] = bg.g;
    px_[i + 2] = bg.b;
  }
}

void rgb_image::set(int x, int y, rgb c) {
  if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
  auto* p = &px_[(std::size_t(y) * w_ + x) * 3];
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

rgb rgb_image::get(int x, int y) const {
  const auto* p = &px_[(std::size_t(y) * w_ + x) * 3];
  return {p[0], p[1], p[2]};
}

void rgb_image::fill_rect(int x0, int y0, int x1, int y1, rgb c) {
  for (int y = std::min(y0, y1); y <= std::max(y0, y1); ++y)
    for (int x = std::min(x0, x1); x <= std::max(x0, x1); ++x) set(x, y, c);
}

void rgb_image::hline(int x0, int x1, int y, rgb c) { fill_rect(x0, y, x1, y, c); }
void rgb_image::vline(int x, int y0, int y1, rgb c) { fill_rect(x, y0, x, y1, c); }

namespace {
// Calls ink(letter, col, row) for every lit font pixel of s (row counted with descenders).
template <class F>
void for_each_ink(std::string_view s, F&& ink) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int ch = static_cast<unsigned char>(s[i]);
    const auto& g = detail::font5x7[(ch >= 32 && ch < 127) ? ch - 32 : '?' - 32];
    const int drop = detail::has_descender(ch) ? 1 : 0;
    for (int row = 0; row < 7; ++row)
      for (int col = 0; col < 5; ++col)
        if (g[row] & (0x10 >> col)) ink(static_cast<int>(i), col, row + drop);
  }
}
}  // namespace

void rgb_image::text(int x, int y, std::string_view s, rgb c, int scale) {
  for_each_ink(s, [&](int i, int col, int row) {
    const int px = x + (i * 6 + col) * scale, py = y + row * scale;
    fill_rect(px, py, px + scale - 1, py + scale - 1, c);
  });
}

void rgb_image::text_vertical(int x, int y, std::string_view s, rgb c, int scale) {
  // Glyph column `col` of letter i goes up from y; glyph row `row` goes right from x.
  for_each_ink(s, [&](int i, int col, int row) {
    const int px = x + row * scale, py = y - (i * 6 + col) * scale;
    fill_rect(px, py - scale + 1, px + scale - 1, py, c);
  });
}

namespace {
void png_write_to_stream(png_structp png, png_bytep data, png_size_t len) {
  auto* out = static_cast<std::ofstream*>(png_get_io_ptr(png));
  out->write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(len));
}
void png_flush_stream(png_structp png) { static_cast<std::ofstream*>(png_get_io_ptr(png))->flush(); }
}  // namespace

void write_png(const std::filesystem::path& path, const rgb_image& img) {
  atomic_file f(path);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) throw std::runtime_error("libpng: cannot create write struct");
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    throw std::runtime_error("libpng: failed writing " + path.string());
  }
  png_set_write_fn(png, &f.stream(), png_write_to_stream, png_flush_stream);
  png_set_IHDR(png, info, static_cast<png_uint_32>(img.width()), static_cast<png_uint_32>(img.height()), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  const auto& px = img.pixels();
  for (int y = 0; y < img.height(); ++y)
    png_write_row(png, const_cast<png_bytep>(&px[std::size_t(y) * img.width() * 3]));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  f.commit();
}

}  // namespace rotorsweep
