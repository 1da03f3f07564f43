/// \file
/// A small RGB canvas with a built-in 5x7 bitmap font, written as PNG through libpng.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

namespace rotorsweep {

struct rgb {
  std::uint8_t r, g, b;
};

class rgb_image {
 public:
  rgb_image(int width, int height, rgb background);
  int width() const { return w_; }
  int height() const { return h_; }
  void set(int x, int y, rgb c);
  rgb get(int x, int y) const;
  void fill_rect(int x0, int y0, int x1, int y1, rgb c);  // inclusive corners
  void hline(int x0, int x1, int y, rgb c);
  void vline(int x, int y0, int y1, rgb c);
  /// Draws ASCII text with the top-left corner at (x, y); each font pixel is scale x scale.
  void text(int x, int y, std::string_view s, rgb c, int scale = 1);
  /// Text drawn bottom-to-top (rotated 90 degrees), its first letter at the bottom.
  void text_vertical(int x, int y, std::string_view s, rgb c, int scale = 1);
  static int text_width(std::string_view s, int scale = 1) { return static_cast<int>(s.size()) * 6 * scale; }
  static int text_height(int scale = 1) { return 7 * scale; }
  const std::vector<std::uint8_t>& pixels() const { return px_; }

 private:
  int w_, h_;
  std::vector<std::uint8_t> px_;
};

/// Writes an 8-bit RGB PNG atomically; std::runtime_error on failure.
void write_png(const std::filesystem::path& path, const rgb_image& img);

}  // namespace rotorsweep
