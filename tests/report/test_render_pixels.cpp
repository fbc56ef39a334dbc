// render_png pixel by pixel against a brute-force rendering of the documented layout: each pixel
// shows its nearest point (top view: highest z; side view: smallest y), the first of equally near
// ones, coloured by turbo over the colour range; many points per pixel and exact depth ties; also at
// UTM-sized coordinates (the depth buffer holds floats from a reference depth: absolute floats
// would round a northing of 5e6 m to 0.5 m and merge every depth of the side view).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include "png_read.hpp"
#include "wearmap/report/render.hpp"

using namespace wearmap;

namespace {

void expect_nearest_points_drawn(const Eigen::Vector3d& offset) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 6.0), uz(0.0, 2.0);
  PointCloud c;
  for (uint32_t i = 0; i < 60000; ++i) {
    // Depths on a 5 cm lattice: many exact ties in a pixel, told apart by the sweep colour.
    c.xyz.emplace_back(u(rng), u(rng), std::round(uz(rng) * 20.0) / 20.0);
    if (i % 7 == 0) c.xyz.back().y() = std::round(c.xyz.back().y() * 20.0) / 20.0;
    c.xyz.back() += offset;
    c.sweep.push_back(i % 997);
  }
  c.xyz[17].z() = std::numeric_limits<double>::quiet_NaN();  // not drawn
  // A folder of its own: ctest runs the two tests of this file at once, in two processes.
  const auto dir = std::filesystem::temp_directory_path() /
                   ("wearmap_test_render_pixels_" + std::to_string(::getpid()) + "_" +
                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(dir);
  // The same points on disk, read in chunks of 4999 (an output map past map_memory_mb): the same
  // picture, byte for byte (both passes run over the chunks; ties across chunk boundaries too).
  ChunkedCloud::Writer writer(dir, false);
  writer.chunk_points(4999);
  writer.append(c);
  const ChunkedCloud on_disk = writer.finish();
  const auto bytes = [](const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  for (View view : {View::Top, View::Side})
    for (double max_z : {std::numeric_limits<double>::infinity(), 1.2}) {
      RenderOptions o;
      o.view = view;
      o.color = ColorBy::Sweep;
      o.max_size_px = 300;
      o.max_z = max_z + offset.z();
      const RenderInfo info = render_png(dir / "p.png", c, o);
      const RenderInfo chunked = render_png(dir / "q.png", on_disk, o);
      EXPECT_EQ(chunked.points_drawn, info.points_drawn);
      EXPECT_TRUE(bytes(dir / "q.png") == bytes(dir / "p.png")) << "the map on disk renders another picture";
      DecodedPng img;
      std::string err;
      ASSERT_TRUE(read_png((dir / "p.png").string(), &img, &err)) << err;
      const bool top = view == View::Top;
      const int m = kRenderMarginPx;
      ASSERT_GT(info.width, 200);  // wider than the minimum: the points' columns fill it
      const int cols = info.width - 2 * m, rows = info.height - 2 * m - kRenderLegendPx;
      std::vector<double> best(size_t(cols) * size_t(rows), -std::numeric_limits<double>::infinity());
      std::vector<size_t> who(best.size(), SIZE_MAX);
      for (size_t i = 0; i < c.size(); ++i) {
        const Eigen::Vector3d& p = c.xyz[i];
        if (!p.allFinite() || !(p.z() <= o.max_z)) continue;
        const double uu = p.x(), vv = top ? p.y() : p.z();
        const int col = std::min(cols - 1, int((uu - info.u_min) / info.pixel_m));
        const int row = rows - 1 - std::min(rows - 1, int((vv - info.v_min) / info.pixel_m));
        const double d = top ? p.z() : -p.y();
        const size_t k = size_t(row) * size_t(cols) + size_t(col);
        if (d > best[k]) best[k] = d, who[k] = i;  // strictly nearer: the first of equals stays
      }
      const double span = info.value_hi > info.value_lo ? info.value_hi - info.value_lo : 1.0;
      size_t drawn = 0, wrong = 0;
      for (int row = 0; row < rows; ++row)
        for (int col = 0; col < cols; ++col) {
          const size_t i = who[size_t(row) * size_t(cols) + size_t(col)];
          if (i == SIZE_MAX) continue;
          ++drawn;
          if (img.at(m + col, m + row) != turbo_rgb((c.sweep[i] - info.value_lo) / span)) ++wrong;
        }
      EXPECT_EQ(info.points_drawn, drawn);
      EXPECT_GT(drawn, 5000u);
      EXPECT_EQ(wrong, 0u) << "view " << int(view) << " max_z " << max_z;
    }
  std::filesystem::remove_all(dir);
}

}  // namespace

TEST(RenderPixels, EachPixelShowsTheFirstOfItsNearestPoints) { expect_nearest_points_drawn(Eigen::Vector3d::Zero()); }

TEST(RenderPixels, EachPixelShowsTheFirstOfItsNearestPointsAtUtmCoordinates) {
  expect_nearest_points_drawn(Eigen::Vector3d(612345.0, 5123456.0, 250.0));
}
