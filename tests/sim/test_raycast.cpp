// Ray casting: the BVH agrees with brute force, and hits land where the geometry says.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "wearmap/sim/raycast.hpp"
#include "wearmap/sim/site.hpp"

using namespace wearmap;
using namespace wearmap::sim;

TEST(SimRaycast, BvhMatchesBruteForceOnBothBuiltinSites) {
  for (const std::string& name : builtin_site_names()) {
    const Site site = builtin_site(name);
    const RayCaster caster(site.boxes);
    EXPECT_GT(caster.node_count(), site.boxes.size() / 2);
    std::mt19937_64 rng(7);
    auto u = [&](double a, double b) { return a + (b - a) * static_cast<double>(rng() >> 11) * 0x1.0p-53; };
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (const auto& b : site.boxes) lo = lo.cwiseMin(b.min), hi = hi.cwiseMax(b.max);
    int hits = 0;
    for (int i = 0; i < 20000; ++i) {
      const Eigen::Vector3d o(u(lo.x(), hi.x()), u(lo.y(), hi.y()), u(0.1, 2.7));
      const Eigen::Vector3d d = Eigen::Vector3d(u(-1, 1), u(-1, 1), u(-1, 1)).normalized();
      RayHit a, b;
      const bool ha = caster.cast(o, d, 0.0, 100.0, a);
      const bool hb = caster.cast_brute_force(o, d, 0.0, 100.0, b);
      ASSERT_EQ(ha, hb) << name << " ray " << i;
      if (!ha) continue;
      ++hits;
      ASSERT_NEAR(a.range, b.range, 1e-12) << name << " ray " << i;
      ASSERT_NEAR((a.normal - b.normal).norm(), 0.0, 1e-12);
    }
    EXPECT_GT(hits, 15000) << name << ": rays from inside the building should mostly hit";
  }
}

TEST(SimRaycast, ExactRangeAndNormalToAWall_1e9m) {
  const Site site = builtin_site("university-floor");
  const RayCaster caster(site.boxes);
  // From the middle of R1's north aisle, horizontally west to the west wall (x = 0).
  RayHit h;
  ASSERT_TRUE(caster.cast({4.5, 8.7, 1.5}, {-1, 0, 0}, 0.0, 100.0, h));
  EXPECT_NEAR(h.range, 4.5, 1e-9);
  EXPECT_NEAR(h.normal.x(), 1.0, 1e-12);
  // Straight up to R1's ceiling at 3.0 m, down to the floor.
  ASSERT_TRUE(caster.cast({4.5, 8.7, 1.5}, {0, 0, 1}, 0.0, 100.0, h));
  EXPECT_NEAR(h.range, 1.5, 1e-9);
  ASSERT_TRUE(caster.cast({4.5, 8.7, 1.5}, {0, 0, -1}, 0.0, 100.0, h));
  EXPECT_NEAR(h.range, 1.5, 1e-9);
  // Through R1's back door (x 1..2, 2.1 m high) into the corridor to its south wall (y = 0).
  ASSERT_TRUE(caster.cast({1.5, 5.0, 1.0}, {0, -1, 0}, 0.0, 100.0, h));
  EXPECT_NEAR(h.range, 5.0, 1e-9);
  // The same at 2.5 m height hits the lintel (room side of the corridor wall, y = 2.4).
  ASSERT_TRUE(caster.cast({1.5, 5.0, 2.5}, {0, -1, 0}, 0.0, 100.0, h));
  EXPECT_NEAR(h.range, 2.6, 1e-9);
  // t_max limits the range.
  EXPECT_FALSE(caster.cast({4.5, 8.7, 1.5}, {-1, 0, 0}, 0.0, 4.0, h));
}

TEST(SimRaycast, RotatedBoxIsHitOnItsRotatedFace) {
  SiteBox b;
  b.min = {-1, -0.5, 0};
  b.max = {1, 0.5, 1};
  b.yaw_rad = M_PI / 4;  // a 2 x 1 box turned 45 deg about (0, 0)
  const RayCaster caster({b});
  RayHit h;
  // Along +x from x = -3 at y = 0: enters the face at distance 0.5 / cos 45 deg... from centre the
  // long axis points along (1,1)/sqrt2: the ray meets the short-side face? Check analytically:
  // in the box frame the ray is o' = R^T o, d' = R^T d; the entry is max over axes of the slab entry.
  const Eigen::Vector3d o(-3, 0, 0.5), d(1, 0, 0);
  ASSERT_TRUE(caster.cast(o, d, 0.0, 10.0, h));
  const double c = std::cos(M_PI / 4), s = std::sin(M_PI / 4);
  const Eigen::Vector2d ol(c * o.x() + s * o.y(), -s * o.x() + c * o.y()), dl(c, -s);
  const double tx = (-1.0 - ol.x()) / dl.x(), ty = (0.5 - ol.y()) / dl.y();  // entry slabs
  EXPECT_NEAR(h.range, std::max(tx, ty), 1e-12);
  const Eigen::Vector3d p = o + h.range * d;
  // The hit point lies on the box surface: in box coordinates one of |x'| = 1 or |y'| = 0.5.
  const Eigen::Vector2d pl(c * p.x() + s * p.y(), -s * p.x() + c * p.y());
  EXPECT_TRUE(std::abs(std::abs(pl.x()) - 1.0) < 1e-9 || std::abs(std::abs(pl.y()) - 0.5) < 1e-9);
  EXPECT_NEAR(h.normal.norm(), 1.0, 1e-12);
  EXPECT_LT(h.normal.dot(d), 0.0);
  // A ray starting inside the box sees nothing of it.
  EXPECT_FALSE(caster.cast({0, 0, 0.5}, {1, 0, 0}, 0.0, 10.0, h));
}
