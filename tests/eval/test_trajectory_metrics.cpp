// ATE and RPE against known injected errors and a brute-force computation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "wearmap/core/error.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/eval/trajectory_metrics.hpp"

using namespace wearmap;

namespace {

// A walk: a curving path at 1 m/s sampled at 10 Hz, with heading along the path and some sway.
Trajectory walk(double seconds = 60.0, double rate_hz = 10.0) {
  Trajectory t;
  for (int i = 0; i <= static_cast<int>(seconds * rate_hz); ++i) {
    const double s = i / rate_hz;
    const Eigen::Vector3d p(10.0 * std::sin(s / 10.0) + 0.3 * s, 10.0 * (1 - std::cos(s / 10.0)), 0.05 * std::sin(s));
    t.push_back(s, pose_from_xyz_rpy({p}, {0.02 * std::sin(2 * s), 0.01 * std::cos(s), s / 10.0}));
  }
  return t;
}

Trajectory map_poses(const Trajectory& in, const std::function<Eigen::Isometry3d(size_t, const StampedPose&)>& f) {
  Trajectory out;
  for (size_t i = 0; i < in.size(); ++i) out.push_back(in[i].t, f(i, in[i]));
  return out;
}

}  // namespace

TEST(Ate, AlignmentRemovesRigidOffsetExactly) {
  const Trajectory gt = walk();
  const Eigen::Isometry3d T_off = pose_from_xyz_rpy_deg({5.0, -3.0, 1.0}, {2.0, -1.0, 30.0});
  const Trajectory est = map_poses(gt, [&](size_t, const StampedPose& p) { return T_off * p.T; });
  const AteResult r = compute_ate(est, gt, true);
  EXPECT_EQ(r.pairs, gt.size());
  EXPECT_LT(r.rmse_m, 1e-9) << "aligned ATE of a rigidly offset copy must vanish (1e-9 m)";
  EXPECT_LT(r.max_m, 1e-9);
  EXPECT_LT(r.rot_rmse_deg, 1e-6);
  EXPECT_LT(translation_error_m(r.T_gt_est, T_off.inverse()), 1e-9);
  EXPECT_LT(rotation_error_deg(r.T_gt_est, T_off.inverse()), 1e-7);
}

TEST(Ate, WithoutAlignmentEqualsTranslationOffset) {
  const Trajectory gt = walk();
  const Eigen::Vector3d off(0.3, -0.4, 0.0);  // 0.5 m
  const Trajectory est = map_poses(gt, [&](size_t, const StampedPose& p) {
    Eigen::Isometry3d T = p.T;
    T.translation() += off;
    return T;
  });
  const AteResult r = compute_ate(est, gt, false);
  EXPECT_NEAR(r.rmse_m, 0.5, 1e-12);
  EXPECT_NEAR(r.mean_m, 0.5, 1e-12);
  EXPECT_NEAR(r.median_m, 0.5, 1e-12);
  EXPECT_NEAR(r.max_m, 0.5, 1e-12);
  EXPECT_NEAR(r.rot_rmse_deg, 0.0, 1e-6);
  EXPECT_TRUE(r.T_gt_est.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(Ate, MatchesBruteForceOnNoisyEstimateAtOtherTimestamps) {
  const Trajectory gt = walk();
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.05), a(0.0, 0.01);
  // Estimate at 7 Hz, starting before and ending after gt: those poses must be skipped.
  Trajectory est;
  for (double t = -1.0; t < 62.0; t += 1.0 / 7.0) {
    Eigen::Isometry3d T = gt.at(t, true);
    T.translation() += Eigen::Vector3d(n(rng), n(rng), n(rng));
    T.linear() = T.linear() * so3_exp({a(rng), a(rng), a(rng)});
    est.push_back(t, T);
  }
  const AteResult r = compute_ate(est, gt, false);
  std::vector<double> e, re;
  for (const auto& p : est.poses())
    if (p.t >= gt.start_time() && p.t <= gt.end_time()) {
      e.push_back((gt.at(p.t).translation() - p.T.translation()).norm());
      re.push_back(rotation_error_deg(gt.at(p.t), p.T));
    }
  ASSERT_EQ(r.pairs, e.size());
  double s2 = 0, s = 0, r2 = 0, mx = 0;
  for (size_t i = 0; i < e.size(); ++i) s2 += e[i] * e[i], s += e[i], r2 += re[i] * re[i], mx = std::max(mx, e[i]);
  std::sort(e.begin(), e.end());
  const double med = e.size() % 2 ? e[e.size() / 2] : 0.5 * (e[e.size() / 2 - 1] + e[e.size() / 2]);
  EXPECT_NEAR(r.rmse_m, std::sqrt(s2 / e.size()), 1e-12);
  EXPECT_NEAR(r.mean_m, s / e.size(), 1e-12);
  EXPECT_NEAR(r.median_m, med, 1e-12);
  EXPECT_NEAR(r.max_m, mx, 1e-12);
  EXPECT_NEAR(r.rot_rmse_deg, std::sqrt(r2 / e.size()), 1e-9);
  // Alignment can only lower the RMSE (it minimizes it).
  EXPECT_LE(compute_ate(est, gt, true).rmse_m, r.rmse_m + 1e-12);
}

TEST(Ate, NoOverlapIsAnError) {
  const Trajectory gt = walk(10.0);
  Trajectory est;
  est.push_back(100.0, Eigen::Isometry3d::Identity());
  est.push_back(101.0, Eigen::Isometry3d::Identity());
  EXPECT_THROW(compute_ate(est, gt, false), Error);
}

TEST(Rpe, OnePercentScaleDriftGivesOnePercent) {
  // Straight line at 1 m/s, 10 Hz, with yaw sway (rotation does not affect a pure scale drift).
  Trajectory gt;
  for (int i = 0; i <= 600; ++i)
    gt.push_back(i * 0.1, pose_from_xyz_rpy({i * 0.1, 0.0, 0.0}, {0.0, 0.0, 0.2 * std::sin(i * 0.05)}));
  const Trajectory est = map_poses(gt, [](size_t, const StampedPose& p) {
    Eigen::Isometry3d T = p.T;
    T.translation() *= 1.01;
    return T;
  });
  const auto rpe = compute_rpe(est, gt, {1.0, 5.0, 10.0});
  ASSERT_EQ(rpe.size(), 3u);
  for (const auto& r : rpe) {
    ASSERT_GT(r.pairs, 400u);
    // The matched pose is the first >= delta away: the pair distance is delta or delta + 0.1 m
    // (accumulated float path lengths), so the % error is exactly 1 % of (pair distance / delta).
    EXPECT_NEAR(r.trans_percent, 1.0, 0.1 / r.delta_m + 1e-9) << "delta " << r.delta_m;
    EXPECT_NEAR(r.trans_rmse_m, 0.01 * r.delta_m, 0.001 + 1e-9);
    EXPECT_NEAR(r.rot_rmse_deg, 0.0, 1e-9);
  }
}

TEST(Rpe, HeadingDriftGivesDegreesPerMetre) {
  // Planar walk, body-frame yaw drift of 0.5 deg per metre travelled (walk() moves ~1.03 m/s).
  const Trajectory gt = [] {
    Trajectory t;
    for (int i = 0; i <= 400; ++i) t.push_back(i * 0.1, pose_from_xyz_rpy({i * 0.1, 0.0, 0.0}, {0.0, 0.0, 0.01 * i}));
    return t;
  }();
  const double rate = 0.5 * M_PI / 180.0;
  const Trajectory est = map_poses(gt, [&](size_t i, const StampedPose& p) {
    Eigen::Isometry3d T = p.T;
    T.linear() = T.linear() * so3_exp({0.0, 0.0, rate * 0.1 * i});
    return T;
  });
  for (const auto& r : compute_rpe(est, gt, {2.0, 10.0})) {
    ASSERT_GT(r.pairs, 200u);
    EXPECT_NEAR(r.rot_deg_per_m, 0.5, 0.5 * 0.1 / r.delta_m + 1e-9) << "delta " << r.delta_m;
    EXPECT_GT(r.trans_percent, 0.0);  // a turned body walks off sideways in the relative frame
  }
}

TEST(Rpe, PerfectEstimateAndTooLongDelta) {
  const Trajectory gt = walk(20.0);
  const auto rpe = compute_rpe(gt, gt, {1.0, 1000.0});
  EXPECT_GT(rpe[0].pairs, 0u);
  EXPECT_LT(rpe[0].trans_rmse_m, 1e-12);
  EXPECT_LT(rpe[0].rot_rmse_deg, 1e-5);
  EXPECT_EQ(rpe[1].pairs, 0u);  // the walk is ~20 m long
  EXPECT_THROW(compute_rpe(gt, gt, {0.0}), Error);
}
