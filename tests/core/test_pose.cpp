#include <gtest/gtest.h>

#include <random>

#include "wearmap/core/pose.hpp"
#include "wearmap/core/trajectory.hpp"

using namespace wearmap;

TEST(Pose, RpyRoundTripWithin1e9Rad) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-3.0, 3.0), up(-1.5, 1.5);
  for (int i = 0; i < 1000; ++i) {
    Eigen::Vector3d rpy(u(rng), up(rng), u(rng));
    Eigen::Matrix3d R = rotation_from_rpy(rpy.x(), rpy.y(), rpy.z());
    Eigen::Vector3d back = rpy_from_rotation(R);
    EXPECT_LT((rotation_from_rpy(back.x(), back.y(), back.z()) - R).norm(), 1e-9);
  }
}

TEST(Pose, RpyMatchesDatasetConventionRzRyRx) {
  // DATASET.md: R = Rz(yaw) * Ry(pitch) * Rx(roll); a pure 90 deg yaw maps x to y.
  Eigen::Matrix3d R = rotation_from_rpy(0, 0, M_PI / 2);
  EXPECT_LT((R * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  // pitch 90 deg maps x to -z
  R = rotation_from_rpy(0, M_PI / 2, 0);
  EXPECT_LT((R * Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitZ()).norm(), 1e-12);
}

TEST(Pose, Se3ExpLogRoundTrip) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0, 1);
  for (int i = 0; i < 200; ++i) {
    Eigen::Matrix<double, 6, 1> xi;
    for (int k = 0; k < 6; ++k) xi[k] = n(rng);
    xi.head<3>() *= 0.5;
    EXPECT_LT((se3_log(se3_exp(xi)) - xi).norm(), 1e-9);
  }
}

TEST(Trajectory, InterpolatesAndExtrapolatesConstantVelocity) {
  Trajectory tr;
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d B = pose_from_xyz_rpy(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 0.2));
  tr.push_back(0.0, A);
  tr.push_back(1.0, B);
  Eigen::Isometry3d mid = tr.at(0.5);
  EXPECT_NEAR(mid.translation().x(), 0.5, 1e-12);
  EXPECT_NEAR(rpy_from_rotation(mid.linear()).z(), 0.1, 1e-12);
  Eigen::Isometry3d ext = tr.at(2.0, true);  // two constant steps: B * (A^-1 B)
  EXPECT_LT(translation_error_m(ext, B * B), 1e-9);
  EXPECT_LT(translation_error_m(tr.at(2.0, false), B), 1e-12);
  EXPECT_THROW(tr.push_back(0.5, A), std::exception);
}
