// Ground truth applied per point stacks the sweeps into a crisp map that reproduces the site's
// reference distances; sweep-start poses (no deskewing) visibly thicken walls during a turn.
#include <gtest/gtest.h>

#include <cmath>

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
  const Eigen::Isometry3d T_bl[2] = {SimConfig::default_T_body_lidar1(), SimConfig::default_T_body_lidar2()};
  for (uint64_t k = k0; k < k1; ++k)
    for (int l = 0; l < 2; ++l) {
      const PointCloud c = simulate_sweep(caster, site.boxes, walk, T_bl[l], cfg, body, k, 5, l + 1);
      simtest::add_world_points(c, sweep_start_time(k, cfg.rate_hz), walk, T_bl[l], per_point, m.pts);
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
  const Map per_point = build(site, walk, 21, 29, true, 0.015);
  const Map start_only = build(site, walk, 21, 29, false, 0.015);
  int compared = 0;
  for (const ReferenceDistance& r : site.references)
    for (const Box& box : r.between) {
      const BoxFit good = fit_box(per_point, box, 0.015), skewed = fit_box(start_only, box, 0.015);
      if (good.plane.count < 200 || skewed.plane.count < 200) continue;
      ++compared;
      EXPECT_GT(skewed.plane.rms, 2.0 * good.plane.rms)
          << r.name << ": plane RMS without deskewing " << skewed.plane.rms << " m vs " << good.plane.rms;
    }
  EXPECT_GE(compared, 2);
}
