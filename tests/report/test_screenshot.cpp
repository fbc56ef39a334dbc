// A generated report opened in headless Chromium renders to a non-blank screenshot.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <set>

#include "png_read.hpp"
#include "wearmap/report/html.hpp"
#include "wearmap/report/render.hpp"

namespace fs = std::filesystem;
using namespace wearmap;

TEST(Screenshot, ReportRendersInChromium) {
  const char* chromium = "/usr/bin/chromium";
  if (!fs::exists(chromium)) GTEST_SKIP() << "Debian chromium is not installed (/usr/bin/chromium): screenshot skipped";
  const fs::path dir = fs::temp_directory_path() / ("wearmap_test_screenshot_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "profile");

  PointCloud c;
  for (int i = 0; i < 20000; ++i) {
    const double a = i * 0.001;
    c.xyz.push_back({10 * std::cos(a), 6 * std::sin(a), 0.3 * std::sin(5 * a)});
  }
  render_png(dir / "map_top.png", c, RenderOptions{});
  HtmlReport r("Screenshot test");
  r.paragraph("A chart and a map picture.");
  r.table({"measure", "value"}, {{"RMSE", "0.05 m"}});
  r.line_chart("RMSE per sweep", "sweep", "RMSE (m)", {{"a", {0, 1, 2, 3}, {1, 3, 2, 4}}, {"b", {0, 3}, {2, 1}}});
  r.image("map_top.png", "Top view");
  r.write(dir / "report.html");

  const fs::path shot = dir / "shot.png";
  const std::string cmd = std::string("timeout 120 ") + chromium +
                          " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                          " --disable-background-networking --disable-component-update --disable-sync"
                          " --user-data-dir=" + (dir / "profile").string() + " --screenshot=" + shot.string() +
                          " --window-size=1200,900 file://" + (dir / "report.html").string() + " >/dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(fs::exists(shot)) << "chromium wrote no screenshot (exit status " << rc << ")";
  DecodedPng img;
  std::string err;
  ASSERT_TRUE(read_png(shot.string(), &img, &err)) << err;
  EXPECT_EQ(img.width, 1200);
  EXPECT_EQ(img.height, 900);
  // Not blank: a good share of non-white pixels and many distinct colours (text, chart, map).
  size_t non_white = 0;
  std::set<uint32_t> colours;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto p = img.at(x, y);
      non_white += !(p[0] > 245 && p[1] > 245 && p[2] > 245);
      colours.insert(uint32_t(p[0]) << 16 | uint32_t(p[1]) << 8 | p[2]);
    }
  EXPECT_GT(non_white, size_t(img.width) * size_t(img.height) / 100) << "screenshot is (nearly) blank";
  EXPECT_GT(colours.size(), 50u);
  if (std::getenv("WEARMAP_KEEP_TEST_OUTPUT")) std::cout << "kept " << dir << "\n";  // to look at it
  else fs::remove_all(dir);
}
