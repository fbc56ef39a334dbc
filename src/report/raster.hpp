#pragma once
// A tiny RGB raster with the few drawing primitives the map pictures need (internal).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace wearmap {

using Rgb = std::array<uint8_t, 3>;

struct Raster {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, 3 bytes per pixel, row 0 at the top

  Raster(int w, int h, Rgb fill);
  void set(int x, int y, Rgb c);
  Rgb get(int x, int y) const;
  void fill_rect(int x0, int y0, int x1, int y1, Rgb c);     // inclusive corners, clipped
  void line(int x0, int y0, int x1, int y1, Rgb c, int thickness = 1);  // Bresenham
  // 5x7 pixel font scaled by `scale`, for digits, '.', '-', 'm', ' ' (others drawn as blanks).
  void text(int x, int y_top, const std::string& s, Rgb c, int scale = 2);
  static int text_width(const std::string& s, int scale = 2);
  // PNG bytes (8-bit RGB; libdeflate).
  std::vector<uint8_t> encode_png() const;
};

}  // namespace wearmap
