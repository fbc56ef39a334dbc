// The IMU model: noise statistics as configured, noise-free values consistent with the walk.
#include <gtest/gtest.h>

#include <cmath>

#include "wearmap/core/pose.hpp"
#include "wearmap/sim/imu_sim.hpp"
#include "wearmap/sim/simulator.hpp"

using namespace wearmap;
using namespace wearmap::sim;

namespace {
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }
struct Fixture {
  Site site = builtin_site("university-floor");
  Walk walk{site.route, site.floor_z, WalkConfig{}};
  Eigen::Isometry3d T_bi = SimConfig::default_T_body_imu();
};
}  // namespace

TEST(SimImu, NoiseStatisticsMatchTheConfigWithin10Percent) {
  Fixture f;
  ImuSimConfig noisy;
  ImuSimConfig clean;
  clean.orientation_sigma_deg = 0.0;
  clean.gyro_sigma_rad_s = 0.0;
  clean.accel_sigma_m_s2 = 0.0;
  const auto a = simulate_imu(f.walk, f.T_bi, noisy, 0.0, 60.0, 11);
  const auto b = simulate_imu(f.walk, f.T_bi, clean, 0.0, 60.0, 11);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), 12001u);  // 200 Hz for 60 s, both ends included
  double s_roll = 0, s_pitch = 0, s_yaw = 0, s_gyro = 0, s_acc = 0, m_roll = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_DOUBLE_EQ(a[i].t, b[i].t);
    const Eigen::Vector3d ra = rpy_from_rotation(a[i].q_ground_imu.toRotationMatrix());
    const Eigen::Vector3d rb = rpy_from_rotation(b[i].q_ground_imu.toRotationMatrix());
    const double dr = wrap(ra.x() - rb.x()), dp = wrap(ra.y() - rb.y()), dy = wrap(ra.z() - rb.z());
    s_roll += dr * dr, s_pitch += dp * dp, s_yaw += dy * dy, m_roll += dr;
    s_gyro += (a[i].gyro - b[i].gyro).squaredNorm();
    s_acc += (a[i].accel - b[i].accel).squaredNorm();
  }
  const double n = static_cast<double>(a.size()), deg = 180.0 / M_PI;
  EXPECT_NEAR(std::sqrt(s_roll / n) * deg, 0.2, 0.02);
  EXPECT_NEAR(std::sqrt(s_pitch / n) * deg, 0.2, 0.02);
  EXPECT_NEAR(std::sqrt(s_yaw / n) * deg, 0.2, 0.02);
  EXPECT_NEAR(m_roll / n * deg, 0.0, 0.01) << "zero-mean orientation noise";
  EXPECT_NEAR(std::sqrt(s_gyro / (3 * n)), noisy.gyro_sigma_rad_s, 0.1 * noisy.gyro_sigma_rad_s);
  EXPECT_NEAR(std::sqrt(s_acc / (3 * n)), noisy.accel_sigma_m_s2, 0.1 * noisy.accel_sigma_m_s2);
}

TEST(SimImu, NoiseFreeSamplesAgreeWithTheWalk) {
  Fixture f;
  ImuSimConfig clean;
  clean.orientation_sigma_deg = clean.gyro_sigma_rad_s = clean.accel_sigma_m_s2 = 0.0;
  const auto s = simulate_imu(f.walk, f.T_bi, clean, 0.0, 30.0, 1);
  // Orientation = R_world_body * R_body_imu exactly.
  for (size_t i = 0; i < s.size(); i += 97) {
    const Eigen::Matrix3d R = (f.walk.T_world_body(s[i].t) * f.T_bi).rotation();
    EXPECT_LT(rotation_angle_rad(R.transpose() * s[i].q_ground_imu.toRotationMatrix()), 1e-7)
        << "rad (roll-pitch-yaw round trip)";
  }
  // Gyro integrates to the orientation change: R(t_end) = R(t0) * prod exp(w dt) (midpoint rule).
  Eigen::Matrix3d R = s.front().q_ground_imu.toRotationMatrix();
  for (size_t i = 1; i < s.size(); ++i) {
    const double dt = s[i].t - s[i - 1].t;
    R = R * so3_exp(0.5 * (s[i].gyro + s[i - 1].gyro) * dt);
  }
  EXPECT_LT(rotation_angle_rad(R.transpose() * s.back().q_ground_imu.toRotationMatrix()) * 180 / M_PI, 0.5)
      << "30 s of integrated gyro through sudden turns drifts < 0.5 deg";
  // Accelerometer: mean specific force over a whole number of steps ~ gravity, and
  // double-integrating R * f - g over 2 s reproduces the displacement of the IMU.
  const double t0 = 4.0, t1 = 6.0;
  const Eigen::Isometry3d A = f.walk.T_world_body(t0) * f.T_bi, B = f.walk.T_world_body(t1) * f.T_bi;
  const double h = 1e-4;
  Eigen::Vector3d v = ((f.walk.T_world_body(t0 + h) * f.T_bi).translation() -
                       (f.walk.T_world_body(t0 - h) * f.T_bi).translation()) / (2 * h);
  Eigen::Vector3d p = A.translation();
  const size_t i0 = static_cast<size_t>(std::lround(t0 * clean.rate_hz));
  const size_t i1 = static_cast<size_t>(std::lround(t1 * clean.rate_hz));
  auto a_world = [&](size_t i) {
    return (s[i].q_ground_imu * s[i].accel - Eigen::Vector3d(0, 0, kGravity_m_s2)).eval();
  };
  for (size_t i = i0; i < i1; ++i) {  // trapezoid on v, exact-quadratic step on p
    const double dt = s[i + 1].t - s[i].t;
    const Eigen::Vector3d a0 = a_world(i), a1 = a_world(i + 1);
    p += v * dt + (a0 / 3.0 + a1 / 6.0) * dt * dt;
    v += 0.5 * (a0 + a1) * dt;
  }
  EXPECT_LT((p - B.translation()).norm(), 0.01) << "m after 2 s of double integration";
}

TEST(SimImu, HeadingDriftIsLinear) {
  Fixture f;
  ImuSimConfig cfg;
  cfg.orientation_sigma_deg = 0.0;
  cfg.heading_drift_deg_per_min = 3.0;
  const auto s = simulate_imu(f.walk, f.T_bi, cfg, 10.0, 40.0, 1);
  for (size_t i = 0; i < s.size(); i += 500) {
    const Eigen::Vector3d r = rpy_from_rotation(s[i].q_ground_imu.toRotationMatrix());
    const Eigen::Vector3d t = rpy_from_rotation((f.walk.T_world_body(s[i].t) * f.T_bi).rotation());
    EXPECT_NEAR(wrap(r.z() - t.z()) * 180 / M_PI, 3.0 * (s[i].t - 10.0) / 60.0, 1e-6);
  }
}
