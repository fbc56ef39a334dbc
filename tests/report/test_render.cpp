// render_png: the file decodes, has the documented size, and known points land on known pixels
// with the expected colours.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "png_read.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/report/render.hpp"

namespace fs = std::filesystem;
using namespace wearmap;
using Rgb3 = std::array<uint8_t, 3>;

namespace {

fs::path tmp(const std::string& name) {
  return fs::temp_directory_path() / ("wearmap_test_render_" + std::to_string(::getpid()) + "_" + name);
}

DecodedPng render_and_read(const PointCloud& c, const RenderOptions& o, RenderInfo* info) {
  const fs::path p = tmp("img.png");
  *info = render_png(p, c, o);
  DecodedPng img;
  std::string err;
  EXPECT_TRUE(read_png(p.string(), &img, &err)) << err;
  fs::remove(p);
  return img;
}

// Corners (0,0,0) and (10,5,2) fix the bounds; pixel 0.125 m is exact in binary.
PointCloud corner_cloud() {
  PointCloud c;
  c.xyz = {{0, 0, 0}, {10, 5, 2}};
  return c;
}

}  // namespace

TEST(Turbo, EndpointsOfThePolynomial) {
  // c0 and sum(c) of the published coefficients, times 255, rounded and clamped (hand-computed).
  EXPECT_EQ(turbo_rgb(0.0), (Rgb3{35, 23, 27}));
  EXPECT_EQ(turbo_rgb(1.0), (Rgb3{144, 13, 0}));
  EXPECT_EQ(turbo_rgb(-5.0), turbo_rgb(0.0));
  EXPECT_EQ(turbo_rgb(7.0), turbo_rgb(1.0));
  // Blue dominates the low end, red the high end, green the middle.
  const Rgb3 lo = turbo_rgb(0.15), mid = turbo_rgb(0.5), hi = turbo_rgb(0.85);
  EXPECT_GT(lo[2], lo[0]);
  EXPECT_GT(mid[1], mid[0]);
  EXPECT_GT(mid[1], mid[2]);
  EXPECT_GT(hi[0], hi[2]);
}

TEST(Render, TopViewKnownPixelSizeAndColour) {
  PointCloud c = corner_cloud();
  c.xyz.push_back({3.0625, 2.0625, 0.5});    // lower point first ...
  c.xyz.push_back({3.1, 2.1, 2.0});          // ... then the highest point in the same pixel
  c.xyz.push_back({6.0625, 1.0625, 1.0});    // mid height, alone
  c.xyz.push_back({6.07, 1.07, 0.25});       // lower, later in the same pixel: must not win
  RenderOptions o;
  o.pixel_m = 0.125;
  RenderInfo info;
  const DecodedPng img = render_and_read(c, o, &info);
  const int m = kRenderMarginPx, cols = 81, rows = 41;  // 10 / 0.125 + 1, 5 / 0.125 + 1
  ASSERT_EQ(img.width, std::max(cols + 2 * m, 200));
  ASSERT_EQ(img.height, rows + 2 * m + kRenderLegendPx);
  EXPECT_EQ(info.width, img.width);
  EXPECT_DOUBLE_EQ(info.value_lo, 0.0);  // 1st/99th percentile of 6 heights = min/max
  EXPECT_DOUBLE_EQ(info.value_hi, 2.0);
  // (3.0625, 2.0625): column 24, row 40 - 16 = 24 from the margin; highest z (2.0) -> top colour.
  EXPECT_EQ(img.at(m + 24, m + 24), turbo_rgb(1.0));
  // (6.0625, 1.0625): column 48, row 40 - 8 = 32; z 1.0 -> middle of the range.
  EXPECT_EQ(img.at(m + 48, m + 32), turbo_rgb(0.5));
  // Corners: (0,0) bottom-left, (10,5) top-right.
  EXPECT_EQ(img.at(m, m + rows - 1), turbo_rgb(0.0));
  EXPECT_EQ(img.at(m + cols - 1, m), turbo_rgb(1.0));
  // Background elsewhere, white by default.
  EXPECT_EQ(img.at(m + 10, m + 10), (Rgb3{255, 255, 255}));
  EXPECT_EQ(img.at(0, 0), (Rgb3{255, 255, 255}));
  EXPECT_EQ(info.points_drawn, 4u);
}

TEST(Render, SideViewAndDarkBackground) {
  PointCloud c = corner_cloud();
  c.xyz.push_back({3.0625, 4.0, 1.0625});  // far (large y): hidden behind the next point
  c.xyz.push_back({3.0625, 0.5, 1.0625});   // near (small y): visible
  RenderOptions o;
  o.view = View::Side;
  o.pixel_m = 0.125;
  o.dark_background = true;
  o.color = ColorBy::Intensity;
  c.intensity = {0.f, 100.f, 10.f, 60.f};
  RenderInfo info;
  const DecodedPng img = render_and_read(c, o, &info);
  const int m = kRenderMarginPx, rows = 17;  // z extent 2 m / 0.125 + 1
  ASSERT_EQ(img.height, rows + 2 * m + kRenderLegendPx);
  // (x 3.0625, z 1.0625): column 24, row 16 - 8 = 8; the nearer point (intensity 60) wins.
  EXPECT_EQ(img.at(m + 24, m + 8), turbo_rgb(0.6));
  EXPECT_EQ(img.at(0, 0), (Rgb3{18, 18, 22}));
}

TEST(Render, TrajectoryAndScaleBarAreDrawn) {
  PointCloud c = corner_cloud();
  Trajectory t;
  t.push_back(0.0, Eigen::Isometry3d(Eigen::Translation3d(1.0, 2.5, 0.0)));
  t.push_back(1.0, Eigen::Isometry3d(Eigen::Translation3d(9.0, 2.5, 0.0)));
  RenderOptions o;
  o.pixel_m = 0.125;
  o.trajectory = &t;
  RenderInfo info;
  const DecodedPng img = render_and_read(c, o, &info);
  const int m = kRenderMarginPx;
  const Rgb3 ink{20, 20, 20};
  // y = 2.5 -> row 40 - 20 = 20; the line runs from column 8 to 72.
  EXPECT_EQ(img.at(m + 40, m + 20), ink);
  EXPECT_EQ(img.at(m + 40, m + 10), (Rgb3{255, 255, 255}));
  // Scale bar: ink in the legend strip below the points.
  int ink_px = 0;
  for (int y = img.height - kRenderLegendPx; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) ink_px += img.at(x, y) == ink;
  EXPECT_GT(ink_px, 50);
}

TEST(Render, FitsMaxSizeAndRejectsBadOptions) {
  PointCloud c = corner_cloud();
  RenderOptions o;
  o.max_size_px = 400;
  RenderInfo info;
  const DecodedPng img = render_and_read(c, o, &info);
  EXPECT_LE(img.width, 400);
  EXPECT_LE(img.height, 400);
  EXPECT_GE(img.width, 390);  // the longer (x) side is filled

  o.color = ColorBy::Sweep;  // no sweep attribute
  try {
    render_png(tmp("bad.png"), c, o);
    FAIL() << "missing sweep attribute accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_code(), 2);
  }
  EXPECT_FALSE(fs::exists(tmp("bad.png")));
  RenderOptions tiny;
  tiny.max_size_px = 10;
  EXPECT_THROW(render_png(tmp("bad.png"), c, tiny), Error);
  // An empty cloud gives an empty frame, not an error.
  EXPECT_NO_THROW(render_and_read(PointCloud{}, RenderOptions{}, &info));
}
