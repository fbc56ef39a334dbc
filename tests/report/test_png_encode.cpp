// Raster::encode_png (its own PNG container around libdeflate, 'sub' filter on every row) against
// libpng's decoder: every pixel back exactly, on random pixels (every byte value, the filter's
// wrap-around) and on the flat pictures the map views mostly are.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "../../src/report/raster.hpp"
#include "png_read.hpp"

namespace fs = std::filesystem;
using namespace wearmap;

namespace {

DecodedPng round_trip(const Raster& img) {
  const std::vector<uint8_t> png = img.encode_png();
  const fs::path p = fs::temp_directory_path() / ("wearmap_test_png_" + std::to_string(::getpid()) + ".png");
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  DecodedPng out;
  std::string err;
  EXPECT_TRUE(read_png(p.string(), &out, &err)) << err;
  fs::remove(p);
  return out;
}

}  // namespace

TEST(PngEncode, RandomPixelsDecodeExactly) {
  for (const auto& [w, h] : {std::pair{1, 1}, std::pair{2, 3}, std::pair{317, 45}, std::pair{1024, 700}}) {
    Raster img(w, h, Rgb{0, 0, 0});
    std::mt19937 rng(static_cast<unsigned>(w * 1000 + h));
    std::uniform_int_distribution<int> byte(0, 255);
    for (auto& b : img.rgb) b = static_cast<uint8_t>(byte(rng));
    const DecodedPng d = round_trip(img);
    ASSERT_EQ(d.width, w);
    ASSERT_EQ(d.height, h);
    EXPECT_TRUE(d.rgb == img.rgb) << w << " x " << h;
  }
}

TEST(PngEncode, FlatPictureDecodesExactlyAndIsSmall) {
  Raster img(1600, 1200, Rgb{255, 255, 255});
  img.line(10, 10, 1500, 1100, Rgb{20, 20, 20}, 2);
  img.fill_rect(100, 200, 400, 260, Rgb{200, 30, 40});
  img.text(50, 1150, "12.5 m", Rgb{0, 0, 0});
  const std::vector<uint8_t> png = img.encode_png();
  EXPECT_LT(png.size(), size_t{100000}) << "bytes: a mostly white 1600 x 1200 picture (5.8 MB raw)";
  const DecodedPng d = round_trip(img);
  ASSERT_EQ(d.width, 1600);
  EXPECT_TRUE(d.rgb == img.rgb);
}
