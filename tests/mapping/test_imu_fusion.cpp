// The fused IMU track (imu_track.hpp): gyro integral pulled toward the reported orientation. Checked
// against the exact orientation of a synthetic motion (sway + a fast turn) sampled at 200 Hz with the
// simulator's noise model (0.2 deg white on the reported roll/pitch/heading, 0.002 rad/s on the gyro).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "../../src/mapping/map_builder.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/core/trajectory.hpp"
#include "wearmap/mapping/imu_track.hpp"

using namespace wearmap;

namespace {
constexpr double kDeg = M_PI / 180.0;

// True R_ground_imu(t): a walker's sway (1-1.5 deg at 1-2 Hz) plus a 90 deg turn at ~180 deg/s at 5 s.
Eigen::Matrix3d truth(double t) {
  const double turn = 0.5 * M_PI / (1.0 + std::exp(-(t - 5.0) / 0.08));
  return rotation_from_rpy(1.5 * kDeg * std::sin(2 * M_PI * 0.95 * t), 1.0 * kDeg * std::sin(2 * M_PI * 1.9 * t + 0.5),
                           0.3 + turn + 1.5 * kDeg * std::sin(2 * M_PI * 0.95 * t + 1.0));
}

std::vector<ImuSample> samples(double orientation_sigma_deg, const Eigen::Vector3d& gyro_bias, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<ImuSample> out;
  for (int i = 0; i <= 2000; ++i) {  // 10 s at 200 Hz
    ImuSample s;
    s.t = i / 200.0;
    const Eigen::Matrix3d R = truth(s.t);
    constexpr double h = 1e-5;
    s.has_rates = true;
    s.gyro = so3_log(truth(s.t - h).transpose() * truth(s.t + h)) / (2 * h) + gyro_bias;  // body-frame rate
    for (int k = 0; k < 3; ++k) s.gyro[k] += 0.002 * n01(rng);
    Eigen::Vector3d rpy = rpy_from_rotation(R);
    for (int k = 0; k < 3; ++k) rpy[k] += orientation_sigma_deg * kDeg * n01(rng);
    s.q_ground_imu = Eigen::Quaterniond(rotation_from_rpy(rpy.x(), rpy.y(), rpy.z()));
    out.push_back(s);
  }
  return out;
}

struct Errors {
  double abs_rms_deg = 0, delta_rms_deg = 0;
};

// Absolute orientation and 0.1 s sweep-to-sweep deltas at mid-sample times over [0.5, 9.5] s.
Errors errors(const ImuTrack& track) {
  Errors e;
  int n = 0;
  for (double t = 0.5; t < 9.5; t += 0.0123) {
    const Eigen::Matrix3d q = track.q_ground_body(t).toRotationMatrix();
    e.abs_rms_deg += std::pow(rotation_angle_rad(truth(t).transpose() * q) / kDeg, 2);
    const Eigen::Matrix3d d_true = truth(t).transpose() * truth(t + 0.1);
    e.delta_rms_deg += std::pow(rotation_angle_rad(d_true.transpose() * track.delta(t, t + 0.1)) / kDeg, 2);
    ++n;
  }
  e.abs_rms_deg = std::sqrt(e.abs_rms_deg / n);
  e.delta_rms_deg = std::sqrt(e.delta_rms_deg / n);
  return e;
}
}  // namespace

TEST(ImuFusion, GyroRemovesTheReportedOrientationNoise_AbsBelow0p05Deg_DeltaBelow0p03Deg) {
  const std::vector<ImuSample> s = samples(0.2, Eigen::Vector3d::Zero(), 7);
  const ImuTrack raw(s, Eigen::Isometry3d::Identity(), 0.0);
  const ImuTrack fused(s, Eigen::Isometry3d::Identity());
  EXPECT_FALSE(raw.fused());
  EXPECT_TRUE(fused.fused());
  const Errors er = errors(raw), ef = errors(fused);
  std::printf("raw: abs %.3f deg, delta %.3f deg; fused: abs %.4f deg, delta %.4f deg\n", er.abs_rms_deg,
              er.delta_rms_deg, ef.abs_rms_deg, ef.delta_rms_deg);
  // The raw track carries the report's noise (0.2 deg per axis, ~0.3 deg total, x1.4 in a delta).
  EXPECT_GT(er.abs_rms_deg, 0.2);
  EXPECT_GT(er.delta_rms_deg, 0.3);
  EXPECT_LT(ef.abs_rms_deg, 0.05) << "raw " << er.abs_rms_deg;
  EXPECT_LT(ef.delta_rms_deg, 0.03) << "raw " << er.delta_rms_deg;
}

TEST(ImuFusion, GyroBiasOf0p2DegPerSecondKeepsTheTrackWithin0p15Deg_DeltaBelow0p03Deg) {
  // The forward and backward passes lag by +-bias * tau; their mean cancels it except within ~tau
  // of the ends (where one pass has not settled yet: up to bias * tau = 0.2 deg per axis there).
  const std::vector<ImuSample> s = samples(0.2, Eigen::Vector3d(0.2, -0.2, 0.2) * kDeg, 3);
  const Errors e = errors(ImuTrack(s, Eigen::Isometry3d::Identity()));
  std::printf("gyro bias 0.2 deg/s: abs %.4f deg, delta %.4f deg\n", e.abs_rms_deg, e.delta_rms_deg);
  EXPECT_LT(e.abs_rms_deg, 0.15);
  EXPECT_LT(e.delta_rms_deg, 0.03);
}

TEST(ImuFusion, WithoutRatesTheReportsAreSlerpedAsTheyAre) {
  std::vector<ImuSample> s = samples(0.0, Eigen::Vector3d::Zero(), 1);
  for (auto& x : s) x.has_rates = false;
  const ImuTrack track(s, pose_from_xyz_rpy_deg({0, 0, 0}, {0, 0, 90}));
  EXPECT_FALSE(track.fused());
  // R_ground_body = R_ground_imu * R_imu_body at a sample time: exact.
  const Eigen::Matrix3d expect = truth(2.0) * rotation_from_rpy(0, 0, -M_PI / 2);
  EXPECT_LT(rotation_angle_rad(expect.transpose() * track.q_ground_body(2.0).toRotationMatrix()) / kDeg, 1e-9);
}

// The other LiDARs' points are placed between the 10 Hz registered poses (MapBuilder). A slerp
// between the poses misses the motion inside the 0.1 s (the sway, the fast turn's curvature); the
// IMU-aided pose follows it. Registered poses: the true orientation in a world frame turned 40 deg
// from the IMU's ground frame (the deltas must not care) and moving at 1.2 m/s.
TEST(ImuAidedPose, BetweenTenHzPosesFollowsTheImu_Below0p03DegRms_SlerpOver0p1Deg) {
  const Eigen::Matrix3d R_world_ground = rotation_from_rpy(0, 0, 40 * kDeg);
  const auto T_true = [&](double t) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R_world_ground * truth(t);
    T.translation() = Eigen::Vector3d(1.2 * t, 0.3, 1.5);
    return T;
  };
  Trajectory poses;
  for (int k = 0; k <= 100; ++k) poses.push_back(0.1 * k, T_true(0.1 * k));
  const ImuTrack imu(samples(0.2, Eigen::Vector3d::Zero(), 5), Eigen::Isometry3d::Identity());
  double aided = 0, slerped = 0, at_poses = 0, aided_max = 0;
  int n = 0;
  for (double t = 0.5; t < 9.5; t += 0.0071) {
    const Eigen::Matrix3d R = T_true(t).linear();
    const Eigen::Isometry3d A = imu_aided_pose(poses, imu, t);
    const double ea = rotation_angle_rad(R.transpose() * A.linear()) / kDeg;
    const double es = rotation_angle_rad(R.transpose() * poses.at(t).linear()) / kDeg;
    aided += ea * ea;
    slerped += es * es;
    aided_max = std::max(aided_max, ea);
    EXPECT_LT((A.translation() - poses.at(t).translation()).norm(), 1e-12) << "the translation is the trajectory's";
    ++n;
  }
  for (int k = 5; k < 95; ++k) {  // at a pose time the pose itself
    const Eigen::Isometry3d A = imu_aided_pose(poses, imu, 0.1 * k);
    at_poses = std::max(at_poses, rotation_angle_rad(T_true(0.1 * k).linear().transpose() * A.linear()) / kDeg);
  }
  aided = std::sqrt(aided / n);
  slerped = std::sqrt(slerped / n);
  std::printf("between 10 Hz poses: IMU-aided %.4f deg rms (max %.4f), slerp %.4f deg rms; at the poses %.2g deg\n",
              aided, aided_max, slerped, at_poses);
  EXPECT_LT(aided, 0.03);
  EXPECT_GT(slerped, 0.1);
  EXPECT_LT(at_poses, 1e-5);  // (rotation_angle_rad resolves ~1e-8 rad)
}

TEST(ImuAidedPose, WithoutImuCoverageItIsTheTrajectorysPose) {
  Trajectory poses;
  poses.push_back(20.0, pose_from_xyz_rpy_deg({0, 0, 0}, {0, 0, 0}));
  poses.push_back(20.1, pose_from_xyz_rpy_deg({0.1, 0, 0}, {0, 0, 10}));
  const ImuTrack imu(samples(0.0, Eigen::Vector3d::Zero(), 1), Eigen::Isometry3d::Identity());  // 0-10 s
  const Eigen::Isometry3d A = imu_aided_pose(poses, imu, 20.05), B = poses.at(20.05, true);
  EXPECT_LT((A.matrix() - B.matrix()).norm(), 1e-12);
}
