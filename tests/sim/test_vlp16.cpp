// The VLP-16 model: firing geometry and timing, point counts, exactness of the returns.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "sim_test_util.hpp"
#include "wearmap/sim/vlp16.hpp"

using namespace wearmap;
using namespace wearmap::sim;

namespace {
Site office() { return load_site(std::filesystem::path(WEARMAP_SOURCE_DIR) / "data/sites/office.yaml"); }

double wrap_deg(double a) { return a - 360.0 * std::round(a / 360.0); }

// Distance from x to the surface of box b (0 on the surface).
double surface_distance(const SiteBox& b, const Eigen::Vector3d& x) {
  const Eigen::Vector3d c = 0.5 * (b.min + b.max), h = 0.5 * (b.max - b.min);
  Eigen::Vector3d q = x - c;
  const double cs = std::cos(b.yaw_rad), sn = std::sin(b.yaw_rad);
  q = Eigen::Vector3d(cs * q.x() + sn * q.y(), -sn * q.x() + cs * q.y(), q.z());
  const Eigen::Vector3d d = q.cwiseAbs() - h;
  const double outside = d.cwiseMax(0.0).norm();
  return outside > 0.0 ? outside : -d.maxCoeff();
}
}  // namespace

TEST(SimVlp16, FiringOrderElevationsAndRings) {
  const double expected[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
  for (int l = 0; l < 16; ++l) {
    EXPECT_EQ(vlp16::elevation_deg(l), expected[l]);
    EXPECT_EQ(vlp16::ring(l), static_cast<int>((expected[l] + 15) / 2));
  }
  uint64_t a, b;
  sweep_cycles(0, 10.0, a, b);
  EXPECT_EQ(a, 0u);
  EXPECT_EQ(b, 1809u);  // ceil(0.1 s / 55.296 us) = ceil(1808.45)
  sweep_cycles(1, 10.0, a, b);
  EXPECT_EQ(a, 1809u);
  EXPECT_EQ(b, 3617u);
  // 0.2 deg azimuth resolution at 10 Hz: 10 * 360 * 55.296 us.
  EXPECT_NEAR(10.0 * 360.0 * vlp16::kCycle_s, 0.199, 0.001);
}

TEST(SimVlp16, EnclosedRoomSweepCountRingsTimesAzimuths) {
  const Site site = office();
  const RayCaster caster(site.boxes);
  const Walk walk(site.route, site.floor_z, WalkConfig{});
  for (double rate : {10.0, 20.0}) {
    LidarSimConfig cfg;
    cfg.rate_hz = rate;
    BodyModel body;
    const uint64_t k = 7;
    uint64_t first, end;
    sweep_cycles(k, rate, first, end);
    const PointCloud c = simulate_sweep(caster, site.boxes, walk, SimConfig::default_T_body_lidar1(), cfg, body, k,
                                        1, 1);
    const double expected = 16.0 * static_cast<double>(end - first) * (1.0 - cfg.dropout);
    const double binomial_sigma = std::sqrt(16.0 * (end - first) * cfg.dropout * (1 - cfg.dropout));
    EXPECT_NEAR(static_cast<double>(c.size()), expected, 5.0 * binomial_sigma) << rate << " Hz";
    EXPECT_NEAR(static_cast<double>(end - first), 1.0 / (rate * vlp16::kCycle_s), 1.0);
    const double t_sweep = sweep_start_time(k, rate);
    ASSERT_TRUE(c.has_ring() && c.has_time() && c.has_intensity());
    for (size_t i = 0; i < c.size(); ++i) {
      const Eigen::Vector3d& p = c.xyz[i];
      const double el = std::asin(p.z() / p.norm()) * 180.0 / M_PI;
      ASSERT_NEAR(el, -15.0 + 2.0 * c.ring[i], 1e-9) << "ring " << c.ring[i];
      ASSERT_GE(c.time[i], 0.0);
      ASSERT_LT(c.time[i], 1.0 / rate);
      if (i > 0) { ASSERT_GT(c.time[i], c.time[i - 1]); }
      // Clockwise azimuth of the return = head angle at its firing time.
      const double az = std::atan2(-p.y(), p.x()) * 180.0 / M_PI;
      ASSERT_NEAR(wrap_deg(az - 360.0 * rate * (t_sweep + c.time[i])), 0.0, 1e-6);
      ASSERT_GE(c.intensity[i], 0.0f);
      ASSERT_LE(c.intensity[i], 255.0f);
    }
    // The sweep covers a full turn: first point near 0 deg, last near 360 - step.
    EXPECT_LT(c.time.front(), 1e-3);
    EXPECT_GT(c.time.back(), 1.0 / rate - 1e-3);
  }
}

TEST(SimVlp16, NoiseFreeReturnsLieOnTheGeometry_1um) {
  const Site site = office();
  const RayCaster caster(site.boxes);
  const Walk walk(site.route, site.floor_z, WalkConfig{});
  LidarSimConfig cfg;
  cfg.range_sigma_m = 0.0;
  BodyModel body;
  body.enabled = false;
  for (const Eigen::Isometry3d& T_bl : {SimConfig::default_T_body_lidar1(), SimConfig::default_T_body_lidar2()}) {
    const uint64_t k = 31;  // mid-turn at the corner (6.4, 1.2)
    const PointCloud c = simulate_sweep(caster, site.boxes, walk, T_bl, cfg, body, k, 3, 2);
    const double t_sweep = sweep_start_time(k, cfg.rate_hz);
    double worst = 0.0;
    for (size_t i = 0; i < c.size(); ++i) {
      const Eigen::Vector3d x = walk.T_world_body(t_sweep + c.time[i]) * T_bl * c.xyz[i];
      double best = 1e9;
      for (const SiteBox& b : site.boxes) best = std::min(best, std::abs(surface_distance(b, x)));
      worst = std::max(worst, best);
    }
    EXPECT_LT(worst, 1e-6) << "a noise-free return is off every surface (m)";
  }
}

TEST(SimVlp16, InclinedLidarSeesTheWearerUnlessDisabled) {
  const Site site = office();
  const RayCaster caster(site.boxes);
  const Walk walk(site.route, site.floor_z, WalkConfig{});
  const Eigen::Isometry3d T_bl = SimConfig::default_T_body_lidar2();
  LidarSimConfig cfg;
  cfg.range_sigma_m = 0.0;
  for (bool enabled : {true, false}) {
    BodyModel body;
    body.enabled = enabled;
    const PointCloud c = simulate_sweep(caster, site.boxes, walk, T_bl, cfg, body, 5, 1, 2);
    const double t_sweep = sweep_start_time(5, cfg.rate_hz);
    size_t on_body = 0;
    for (size_t i = 0; i < c.size(); ++i) {
      const Eigen::Isometry3d T_wb = walk.T_world_body(t_sweep + c.time[i]);
      const Eigen::Vector3d x = T_wb * T_bl * c.xyz[i];
      const double r = (x.head<2>() - T_wb.translation().head<2>()).norm();
      if (r < 0.25 + 1e-6 && x.z() > site.floor_z + 0.01) {  // not the floor at the feet
        ++on_body;
        EXPECT_NEAR(r, 0.25, 1e-6) << "body returns lie on the cylinder";
      }
    }
    if (enabled) EXPECT_GT(on_body, 100u);
    else EXPECT_EQ(on_body, 0u);
  }
}
