// The walk: speed, gait, sudden turns and smoothness of the true trajectory.
#include <gtest/gtest.h>

#include <cmath>

#include "wearmap/core/pose.hpp"
#include "wearmap/sim/site.hpp"
#include "wearmap/sim/walk.hpp"

using namespace wearmap;
using namespace wearmap::sim;

namespace {
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }
}

TEST(SimWalk, StraightSpeedAndBobAndStart) {
  const Site site = builtin_site("university-floor");
  const WalkConfig cfg;
  const Walk walk(site.route, site.floor_z, cfg);
  // Starts at route[0] heading towards route[1] (west).
  const Eigen::Isometry3d T0 = walk.T_world_body(0.0);
  EXPECT_NEAR((T0.translation().head<2>() - site.route[0]).norm(), 0.0, 0.01);
  EXPECT_NEAR(std::abs(wrap(walk.heading(0.0) - M_PI)), 0.0, 1e-3);
  // The leg P1 -> P2 (7.7 m south) is straight between t = 3.0/1.2 + 1 s and +5.4 s.
  const double ta = 3.0 / 1.2 + 1.0, tb = ta + 4.4;
  Eigen::Vector2d pa, pb, v;
  walk.smoothed_xy(ta, pa, v);
  EXPECT_NEAR(v.norm(), cfg.speed_mps, 1e-3);
  walk.smoothed_xy(tb, pb, v);
  EXPECT_NEAR((pb - pa).norm() / (tb - ta), cfg.speed_mps, 1e-3);
  double zmin = 1e9, zmax = -1e9;
  for (double t = ta; t < tb; t += 0.002) {
    const double z = walk.T_world_body(t).translation().z();
    zmin = std::min(zmin, z), zmax = std::max(zmax, z);
  }
  EXPECT_NEAR(zmax - zmin, 2.0 * cfg.bob_amplitude_m, 1e-4) << "vertical bob peak to peak (m)";
  EXPECT_NEAR(0.5 * (zmax + zmin), site.floor_z + cfg.body_height_m, 1e-4);
  EXPECT_NEAR(walk.route_length_m(), 78.0, 1.0);
  EXPECT_GT(walk.loop_duration_s(), 60.0);
}

TEST(SimWalk, NinetyDegreeTurnTakesAboutZeroPointSevenSeconds) {
  const Site site = builtin_site("university-floor");
  const Walk walk(site.route, site.floor_z, WalkConfig{});
  // Corner P1 = (1.5, 8.7) at t = 2.5 s: west (pi) -> south (-pi/2).
  const double tc = 3.0 / 1.2;
  double t5 = -1, t85 = -1;
  for (double t = tc - 1.5; t < tc + 1.5; t += 0.001) {
    const double turned = std::abs(wrap(walk.heading(t) - M_PI));
    if (t5 < 0 && turned > 5.0 * M_PI / 180) t5 = t;
    if (t85 < 0 && turned > 85.0 * M_PI / 180) t85 = t;
  }
  ASSERT_GT(t5, 0);
  ASSERT_GT(t85, 0);
  EXPECT_NEAR(t85 - t5, 0.7, 0.15) << "time for the 90 deg turn (5..85 deg), s";
  EXPECT_NEAR(std::abs(wrap(walk.heading(tc + 1.5) + M_PI / 2)), 0.0, 1e-3);
  // Peak yaw rate of a sudden turn: > 120 deg/s.
  const double rate = std::abs(wrap(walk.heading(tc + 0.01) - walk.heading(tc - 0.01))) / 0.02;
  EXPECT_GT(rate * 180 / M_PI, 120.0);
}

TEST(SimWalk, TrajectoryIsSmoothC2AndSwayIsDegrees) {
  const Site site = builtin_site("lab-corridor");
  const WalkConfig cfg;
  const Walk walk(site.route, site.floor_z, cfg);
  // Second differences at 1 ms: the acceleration changes by less than 0.05 m/s^2 per ms
  // everywhere (no kinks, no jumps), over a whole round including corners and loop closure.
  const double h = 1e-3;
  auto acc = [&](double t) {
    return ((walk.T_world_body(t + h).translation() - 2.0 * walk.T_world_body(t).translation() +
             walk.T_world_body(t - h).translation()) / (h * h)).eval();
  };
  double worst_jerk = 0.0, max_acc = 0.0, max_roll = 0.0, max_pitch = 0.0;
  Eigen::Vector3d prev = acc(0.0);
  for (double t = h; t < walk.loop_duration_s() + 1.0; t += h) {
    const Eigen::Vector3d a = acc(t);
    worst_jerk = std::max(worst_jerk, (a - prev).norm());
    max_acc = std::max(max_acc, a.norm());
    prev = a;
    const Eigen::Vector3d rpy = rpy_from_rotation(walk.T_world_body(t).rotation());
    max_roll = std::max(max_roll, std::abs(rpy.x()));
    max_pitch = std::max(max_pitch, std::abs(rpy.y()));
  }
  EXPECT_LT(worst_jerk, 0.05);
  EXPECT_LT(max_acc, 6.0) << "m/s^2: a walking person";
  EXPECT_NEAR(max_roll * 180 / M_PI, cfg.sway_roll_deg, 0.05);
  EXPECT_NEAR(max_pitch * 180 / M_PI, cfg.sway_pitch_deg, 0.05);
  // Looping: one round later the person is back at the same place.
  const Eigen::Isometry3d A = walk.T_world_body(3.0), B = walk.T_world_body(3.0 + walk.loop_duration_s());
  // (to 1e-5 m: the Gaussian's samples sit at other phases of the path one round later)
  EXPECT_LT((A.translation().head<2>() - B.translation().head<2>()).norm(), 1e-5);
}
