// Ground truth applied per point stacks the sweeps into a crisp map that reproduces the site's
// reference distances; sweep-start poses (no deskewing) visibly thicken walls during a turn.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "sim_test_util.hpp"

using namespace wearmap;
using namespace wearmap::sim;
using simtest::WorldPoint;

namespace {

struct Map {
  std::vector<WorldPoint> pts;
};

// Sweeps [k0, k1) of both lidars of the default rig on the university floor.
Map build(const Site& site, const Walk& walk, uint64_t k0, uint64_t k1, bool per_point, double sigma) {
  const RayCaster caster(site.boxes);
  LidarSimConfig cfg;
  cfg.range_sigma_m = sigma;
  BodyModel body;
  Map m;
  std::vector<Box> keep;
  for (const auto& r : site.references) keep.insert(keep.end(), r.between.begin(), r.between.end());
  const Eigen::Isometry3d T_bl[2] = {SimConfig::default_T_body_lidar1(), SimConfig::default_T_body_lidar2()};
  for (uint64_t k = k0; k < k1; ++k)
    for (int l = 0; l < 2; ++l) {
      const PointCloud c = simulate_sweep(caster, site.boxes, walk, T_bl[l], cfg, body, k, 5, l + 1);
      simtest::add_world_points(c, sweep_start_time(k, cfg.rate_hz), walk, T_bl[l], per_point, keep, m.pts);
    }
  return m;
}

struct BoxFit {
  simtest::Plane plane;
  double expected_rms = 0.0;  // sigma * sqrt(mean cos^2 incidence): noise is along the ray
};
BoxFit fit_box(const Map& m, const Box& b, double sigma) {
  std::vector<Eigen::Vector3d> in;
  std::vector<Eigen::Vector3d> rays;
  for (const auto& p : m.pts)
    if (simtest::inside(b, p.x)) in.push_back(p.x), rays.push_back(p.ray);
  BoxFit f;
  f.plane = simtest::fit_plane(in);
  double c2 = 0.0;
  for (const auto& r : rays) c2 += std::pow(r.dot(f.plane.n), 2);
  f.expected_rms = in.empty() ? 0.0 : sigma * std::sqrt(c2 / static_cast<double>(in.size()));
  return f;
}

}  // namespace

TEST(SimMap, PerPointTruthGivesNoiseLevelWallsAndReferenceDistancesWithin5mm) {
  const Site site = builtin_site("university-floor");
  const Walk walk(site.route, site.floor_z, WalkConfig{});
  const double sigma = 0.015;
  // The first 8 s: R1's north aisle, the sudden turn at its west end, down to the back door.
  const Map m = build(site, walk, 0, 80, true, sigma);
  int checked = 0;
  for (const ReferenceDistance& r : site.references) {
    const BoxFit a = fit_box(m, r.between[0], sigma), b = fit_box(m, r.between[1], sigma);
    if (a.plane.count < 300 || b.plane.count < 300) continue;  // not seen in these 8 s
    ++checked;
    for (const BoxFit* f : {&a, &b}) {
      EXPECT_NEAR(f->plane.rms, f->expected_rms, 0.2 * f->expected_rms)
          << r.name << ": wall thickness (m) vs the range noise projected on the normal";
      EXPECT_LE(f->plane.rms, 1.2 * sigma) << r.name;
    }
    // Mean of the two centroid-to-other-plane distances.
    const double d = 0.5 * (std::abs(a.plane.n.dot(b.plane.c - a.plane.c)) + std::abs(b.plane.n.dot(a.plane.c - b.plane.c)));
    EXPECT_NEAR(d, r.value_m, 0.005) << r.name << " (m)";
    EXPECT_GT(std::abs(a.plane.n.dot(b.plane.n)), 0.9999) << r.name << ": planes parallel";
  }
  EXPECT_GE(checked, 3) << "R1 length, width and height are all in view during the first 8 s";
}

TEST(SimMap, SweepStartPosesThickenWallsDuringASuddenTurn) {
  const Site site = builtin_site("university-floor");
  const Walk walk(site.route, site.floor_z, WalkConfig{});
  // The 90 deg turn at R1's north-west corner happens at t = 2.5 s (yaw rate up to ~180 deg/s).
  // Whole walls of R1 (0.3 m slabs, clear of doors and furniture) span a wide azimuth range,
  // i.e. tens of milliseconds of each sweep, so the motion within a sweep shows up as thickness.
  const std::vector<std::pair<std::string, Box>> walls = {
      {"R1 north wall", {{0.5, 9.2, 0.3}, {8.5, 9.5, 2.6}}},
      {"R1 west wall", {{-0.15, 2.9, 0.3}, {0.15, 6.0, 2.6}}},
      {"R1 south wall", {{2.2, 2.25, 0.3}, {6.8, 2.55, 2.6}}},
  };
  std::vector<Box> keep;
  for (const auto& w : walls) keep.push_back(w.second);
  const RayCaster caster(site.boxes);
  LidarSimConfig cfg;
  BodyModel body;
  Map per_point, start_only;
  const Eigen::Isometry3d T_bl[2] = {SimConfig::default_T_body_lidar1(), SimConfig::default_T_body_lidar2()};
  for (uint64_t k = 21; k < 29; ++k)
    for (int l = 0; l < 2; ++l) {
      const PointCloud c = simulate_sweep(caster, site.boxes, walk, T_bl[l], cfg, body, k, 5, l + 1);
      const double ts = sweep_start_time(k, cfg.rate_hz);
      simtest::add_world_points(c, ts, walk, T_bl[l], true, keep, per_point.pts);
      simtest::add_world_points(c, ts, walk, T_bl[l], false, keep, start_only.pts);
    }
  for (const auto& [name, box] : walls) {
    const BoxFit good = fit_box(per_point, box, cfg.range_sigma_m), skewed = fit_box(start_only, box, cfg.range_sigma_m);
    std::cout << name << ": plane RMS " << good.plane.rms << " m with per-point poses, " << skewed.plane.rms
              << " m with sweep-start poses (" << good.plane.count << " / " << skewed.plane.count << " points)\n";
    ASSERT_GT(good.plane.count, 500u) << name;
    ASSERT_GT(skewed.plane.count, 200u) << name;
    EXPECT_LT(good.plane.rms, 1.2 * cfg.range_sigma_m) << name;
    EXPECT_GT(skewed.plane.rms, 2.0 * good.plane.rms) << name << ": walls must thicken without deskewing";
  }
}
