// Convergence honesty, degeneracy reporting, thread-count independence and the rotation prior.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <limits>

#include "scenes.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/registration/registration.hpp"

namespace wearmap {
namespace {

struct RoomPair {
  std::vector<Eigen::Vector3d> target, source;
  Eigen::Isometry3d T_true;
};

RoomPair room_pair(const Eigen::Isometry3d& T_true) {
  const test::Scene s = test::room_scene();
  return {test::sample_scene(s, 40.0, 0.002, 11),
          test::transform(T_true.inverse(), test::sample_scene(s, 40.0, 0.002, 12)), T_true};
}

// From a 0.3 m / 5 deg offset: more than one iteration, converged, accurate (5 mm, 0.05 deg).
TEST(Convergence, FromOffsetTakesSeveralIterationsAndConverges) {
  const RoomPair p = room_pair(pose_from_xyz_rpy_deg({0.3, 0, 0}, {0, 0, 5}));
  RegistrationSettings s;
  s.resolution_m = 0.5;
  s.coarse_resolutions_m = {1.5};
  for (RegistrationMethod m : {RegistrationMethod::Ndt, RegistrationMethod::PointToPlane}) {
    s.method = m;
    const RegistrationResult r = align(p.target, p.source, Eigen::Isometry3d::Identity(), s);
    EXPECT_GT(r.iterations, 1) << to_string(m);
    EXPECT_TRUE(r.converged) << to_string(m);
    EXPECT_LT(translation_error_m(r.T_target_source, p.T_true), 0.005) << to_string(m);
    EXPECT_LT(rotation_error_deg(r.T_target_source, p.T_true), 0.05) << to_string(m);
  }
}

// Hitting max_iterations is never reported as converged.
TEST(Convergence, MaxIterationsIsNotConverged) {
  const RoomPair p = room_pair(pose_from_xyz_rpy_deg({0.3, 0.1, 0}, {0, 0, 5}));
  RegistrationSettings s;
  s.max_iterations = 2;
  const RegistrationResult r = align(p.target, p.source, Eigen::Isometry3d::Identity(), s);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_FALSE(r.converged);
}

// The damping schedule is validated, and a slower lambda decrease still converges to the same pose.
TEST(Convergence, LambdaDecreaseIsValidatedAndConverges) {
  const RoomPair p = room_pair(pose_from_xyz_rpy_deg({0.3, 0.1, 0}, {0, 0, 5}));
  RegistrationSettings s;
  for (double bad : {0.0, 1.0, -0.1, std::numeric_limits<double>::quiet_NaN()}) {
    s.lambda_decrease = bad;
    EXPECT_THROW(align(p.target, p.source, Eigen::Isometry3d::Identity(), s), Error) << bad;
  }
  s.lambda_decrease = 0.3;
  const RegistrationResult r = align(p.target, p.source, Eigen::Isometry3d::Identity(), s);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(translation_error_m(r.T_target_source, p.T_true), 0.005);
  EXPECT_LT(rotation_error_deg(r.T_target_source, p.T_true), 0.05);
}

// With the thinned warm-up stage (a room of >= 2 * warmup_points points): both stages together stay
// within max_iterations and a capped run is still not converged; the full run lands where the
// single-stage solve does (within 1 mm / 0.01 deg) and on the truth.
TEST(Convergence, WarmupKeepsTheCapAndTheResult) {
  const RoomPair p = room_pair(pose_from_xyz_rpy_deg({0.3, 0.1, 0}, {0, 0, 5}));
  RegistrationSettings s;
  ASSERT_GE(p.source.size(), size_t(2 * s.warmup_points)) << "the warm-up must be exercised";
  for (int cap : {4, 5, 7}) {
    s.max_iterations = cap;
    const RegistrationResult r = align(p.target, p.source, Eigen::Isometry3d::Identity(), s);
    EXPECT_LE(r.iterations, cap);
    if (r.iterations == cap) {
      EXPECT_FALSE(r.converged) << "cap " << cap;
    }
  }
  s.max_iterations = 40;
  const RegistrationResult warm = align(p.target, p.source, Eigen::Isometry3d::Identity(), s);
  s.warmup_points = 0;
  const RegistrationResult single = align(p.target, p.source, Eigen::Isometry3d::Identity(), s);
  EXPECT_TRUE(warm.converged);
  EXPECT_LT(translation_error_m(warm.T_target_source, single.T_target_source), 0.001);
  EXPECT_LT(rotation_error_deg(warm.T_target_source, single.T_target_source), 0.01);
  EXPECT_LT(translation_error_m(warm.T_target_source, p.T_true), 0.005);
  EXPECT_LT(rotation_error_deg(warm.T_target_source, p.T_true), 0.05);
}

// A floor patch registered on itself: the thinned warm-up alone would shift the solution along the
// floor (its subset's optimum differs where only the patch edges constrain x, y); the degenerate
// translation makes align redo the full solve from the start, which stays at the identity.
TEST(Convergence, WarmupOnADegeneratePlaneFallsBackToTheSingleStage) {
  const auto floor = test::floor_points(16000, 3, 5.0);
  RegistrationSettings s;
  const RegistrationResult r = align(floor, floor, Eigen::Isometry3d::Identity(), s);
  EXPECT_LT(r.T_target_source.translation().norm(), 0.001);
  EXPECT_LT(rotation_error_deg(r.T_target_source, Eigen::Isometry3d::Identity()), 0.01);
}

// A flat floor leaves x, y and yaw unconstrained: the smallest Hessian eigenvalue is tiny compared
// with the room's, and the condition number huge.
TEST(Convergence, FlatFloorReportsDegeneracy) {
  const auto floor_t = test::floor_points(16000, 1, 8.0), floor_s = test::floor_points(4000, 2, 4.0);
  RegistrationSettings s;
  const RegistrationResult f = align(floor_t, floor_s, Eigen::Isometry3d::Identity(), s);
  const RoomPair p = room_pair(Eigen::Isometry3d::Identity());
  const RegistrationResult r = align(p.target, p.source, Eigen::Isometry3d::Identity(), s);
  const Eigen::VectorXd ev_room = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r.H).eigenvalues();
  EXPECT_GT(r.min_eigenvalue, 0.0);
  EXPECT_LT(std::abs(f.min_eigenvalue), 1e-2 * r.min_eigenvalue)
      << "floor " << f.min_eigenvalue << " room " << r.min_eigenvalue;
  EXPECT_GT(f.condition_number, 10 * r.condition_number)
      << "floor " << f.condition_number << " room " << r.condition_number;
  EXPECT_GT(ev_room(0), 0.0);
}

// 1 vs 2 threads: the chunked reduction makes the results agree (1e-6 m, 1e-5 deg asked; the
// chunk order is fixed, so they are in fact identical).
TEST(Convergence, ThreadCountDoesNotChangeTheResult) {
  const RoomPair p = room_pair(pose_from_xyz_rpy_deg({0.2, -0.1, 0.05}, {2, -1, 4}));
  for (RegistrationMethod m : {RegistrationMethod::Ndt, RegistrationMethod::Icp, RegistrationMethod::PointToPlane}) {
    RegistrationSettings s;
    s.method = m;
    s.num_threads = 1;
    const RegistrationResult r1 = align(p.target, p.source, Eigen::Isometry3d::Identity(), s);
    s.num_threads = 2;
    const RegistrationResult r2 = align(p.target, p.source, Eigen::Isometry3d::Identity(), s);
    EXPECT_LT(translation_error_m(r1.T_target_source, r2.T_target_source), 1e-6) << to_string(m);
    EXPECT_LT(rotation_error_deg(r1.T_target_source, r2.T_target_source), 1e-5) << to_string(m);
    EXPECT_EQ(r1.iterations, r2.iterations) << to_string(m);
  }
}

// Degenerate case (floor only, true motion includes a tilt): a prior with the true rotation keeps
// the rotation at the truth within 0.05 deg; 4-DoF keeps roll/pitch exactly at the prior's.
TEST(RotationPrior, PriorWithTrueRotationHelpsOnFloorAndFourDofKeepsRollPitch) {
  const Eigen::Isometry3d T_true = pose_from_xyz_rpy_deg({0.1, 0.1, 0.05}, {1.0, -1.5, 3.0});
  const auto target = test::floor_points(16000, 3, 8.0);
  const auto source = test::transform(T_true.inverse(), test::floor_points(4000, 4, 4.0));
  RegistrationSettings s;
  s.max_iterations = 60;
  const RegistrationResult free = align(target, source, Eigen::Isometry3d::Identity(), s);
  s.prior.enabled = true;
  s.prior.R_target_source = T_true.linear();
  s.prior.yaw_stddev_rad = 0.0035;
  const RegistrationResult with = align(target, source, Eigen::Isometry3d::Identity(), s);
  const double err_with = rotation_error_deg(with.T_target_source, T_true);
  const double err_free = rotation_error_deg(free.T_target_source, T_true);
  EXPECT_LT(err_with, 0.05);
  // Yaw is weakly observed on a floor (only by the patch's edges): the free solve ends off by an
  // amount that depends on its path (0.19 deg with the thinned warm-up, > 0.5 deg without); the
  // prior is what brings it in.
  EXPECT_GT(err_free, 3.0 * err_with) << "free " << err_free << " deg, with prior " << err_with << " deg";
  // The floor fixes z, roll and pitch; the prior adds yaw: z within 5 mm.
  EXPECT_NEAR(with.T_target_source.translation().z(), T_true.translation().z(), 0.005);

  s.prior.fix_roll_pitch = true;
  s.prior.yaw_stddev_rad = std::numeric_limits<double>::infinity();
  s.prior.R_target_source = rotation_from_rpy(0.01, -0.02, 0.0);  // deliberately not the truth
  const RegistrationResult four = align(target, source, Eigen::Isometry3d::Identity(), s);
  const Eigen::Vector3d rpy = rpy_from_rotation(four.T_target_source.linear());
  EXPECT_NEAR(rpy.x(), 0.01, 1e-12);
  EXPECT_NEAR(rpy.y(), -0.02, 1e-12);
}

}  // namespace
}  // namespace wearmap
