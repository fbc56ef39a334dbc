// render_png's colour range (1st and 99th percentile of the drawn points' values) against
// nth_element on a copy of all the values, the way it was computed before the histogram selection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "wearmap/report/render.hpp"

using namespace wearmap;

namespace {

std::pair<double, double> brute_range(const PointCloud& c, ColorBy by, double max_z) {
  std::vector<double> v;
  for (size_t i = 0; i < c.size(); ++i) {
    if (max_z < std::numeric_limits<double>::infinity() && !(c.xyz[i].z() <= max_z)) continue;
    const double x = by == ColorBy::Height ? c.xyz[i].z() : by == ColorBy::Sweep ? c.sweep[i] : c.intensity[i];
    if (std::isfinite(x)) v.push_back(x);
  }
  if (v.empty()) return {0.0, 1.0};
  const size_t n = v.size() - 1;
  const size_t ilo = static_cast<size_t>(std::floor(0.01 * double(n))), ihi = static_cast<size_t>(std::ceil(0.99 * double(n)));
  std::nth_element(v.begin(), v.begin() + long(ilo), v.end());
  const double lo = v[ilo];
  std::nth_element(v.begin(), v.begin() + long(ihi), v.end());
  return {lo, v[ihi]};
}

PointCloud cloud(unsigned seed, size_t n) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> z(1.2, 0.8);  // heavy middle, long tails: the ranks fall in busy bins
  std::uniform_real_distribution<double> u(0.0, 30.0);
  PointCloud c;
  for (size_t i = 0; i < n; ++i) {
    c.xyz.emplace_back(u(rng), u(rng), i % 97 == 0 ? 1e3 * z(rng) : z(rng));  // a few stray points
    c.sweep.push_back(static_cast<uint32_t>(i / 700));
    c.intensity.push_back(static_cast<float>(std::round(255.0 * u(rng) / 30.0)));  // many equal values
  }
  if (n > 5) c.xyz[5].z() = std::numeric_limits<double>::quiet_NaN();  // no height (still a sweep index)
  return c;
}

}  // namespace

TEST(RenderRange, PercentilesEqualNthElementOnAllValues) {
  const auto dir = std::filesystem::temp_directory_path() / "wearmap_test_render_range";
  std::filesystem::create_directories(dir);
  for (unsigned seed : {1u, 2u})
    for (size_t n : {size_t{1}, size_t{3}, size_t{250}, size_t{200000}}) {
      const PointCloud c = cloud(seed, n);
      for (ColorBy by : {ColorBy::Height, ColorBy::Sweep, ColorBy::Intensity})
        for (double max_z : {std::numeric_limits<double>::infinity(), 1.0}) {
          RenderOptions o;
          o.color = by;
          o.max_z = max_z;
          o.max_size_px = 200;
          const RenderInfo info = render_png(dir / "r.png", c, o);
          const auto [lo, hi] = brute_range(c, by, max_z);
          EXPECT_EQ(info.value_lo, lo) << seed << ' ' << n << ' ' << int(by) << ' ' << max_z;
          EXPECT_EQ(info.value_hi, hi) << seed << ' ' << n << ' ' << int(by) << ' ' << max_z;
        }
    }
  std::filesystem::remove_all(dir);
}
