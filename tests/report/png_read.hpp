#pragma once
// Test helper: decode a PNG with libpng (simplified API) into 8-bit RGB.
#include <png.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

struct DecodedPng {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  std::array<uint8_t, 3> at(int x, int y) const {
    const size_t k = (size_t(y) * size_t(width) + size_t(x)) * 3;
    return {rgb[k], rgb[k + 1], rgb[k + 2]};
  }
};

inline bool read_png(const std::string& path, DecodedPng* out, std::string* err) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str())) {
    *err = img.message;
    return false;
  }
  img.format = PNG_FORMAT_RGB;
  out->width = int(img.width), out->height = int(img.height);
  out->rgb.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out->rgb.data(), 0, nullptr)) {
    *err = img.message;
    return false;
  }
  return true;
}
