// The NDT factor's Hessian and score against a brute-force per-point evaluation of Magnusson's
// formulas (the factor itself folds per-Gaussian moments and uses neighbour lists and a fast exp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "../../src/registration/ndt_map_impl.hpp"
#include "scenes.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/registration/registration.hpp"

namespace wearmap {
namespace {

struct Brute {
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  double cost = 0.0;
};

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// Per point and Gaussian, with J = [-[y]x | I] (optimizer.hpp): cost d1 e, gradient b = w C x and
// Hessian J^T (w C - w d2 C x x^T C) J plus the second-order part (y b^T + b y^T)/2 - (b.y) I.
Brute brute_force(const NdtMap& map, const std::vector<Eigen::Vector3d>& source, const Eigen::Isometry3d& T,
                  int neighbors, bool full, double outlier_ratio) {
  const auto& m = map.impl();
  const double res = m.settings.resolution_m;
  const double c1 = 10.0 * (1.0 - outlier_ratio), c2 = outlier_ratio / (res * res * res);
  const double d3 = -std::log(c2), d1 = -std::log(c1 + c2) - d3;
  const double d2 = -2.0 * std::log((-std::log(c1 * std::exp(-0.5) + c2) - d3) / d1);
  Brute out;
  for (const auto& p : source) {
    const Eigen::Vector3d y = T.linear() * p, q = y + T.translation();
    const Eigen::Vector3i cell = (q / res).array().floor().cast<int>();
    Eigen::Matrix<double, 3, 6> J;
    J << -skew(y), Eigen::Matrix3d::Identity();
    for (int o = 0; o < neighbors; ++o) {
      const int gi = m.find_gaussian(cell + NdtMap::Impl::kNeighborOffsets[o]);
      if (gi < 0) continue;
      const NdtGaussian& G = m.gaussians[gi];
      const double* u = G.icov;
      Eigen::Matrix3d C;
      C << u[0], u[1], u[2], u[1], u[3], u[4], u[2], u[4], u[5];
      const Eigen::Vector3d x = q - G.mean, cx = C * x;
      const double a = 0.5 * d2 * x.dot(cx);
      if (a > 30.0) continue;
      const double e = std::exp(-a), w = -d1 * d2 * e;
      out.cost += d1 * e;
      Eigen::Matrix3d M = w * C;
      if (full) M -= w * d2 * cx * cx.transpose();
      out.H += J.transpose() * M * J;
      if (full) {
        const Eigen::Vector3d b = w * cx;
        out.H.topLeftCorner<3, 3>() +=
            0.5 * (y * b.transpose() + b * y.transpose()) - b.dot(y) * Eigen::Matrix3d::Identity();
      }
    }
  }
  return out;
}

TEST(NdtFactor, HessianAndScoreMatchBruteForce) {
  const test::Scene scene = test::room_scene();
  const auto target = test::sample_scene(scene, 30.0, 0.003, 21);
  const Eigen::Isometry3d T_true = pose_from_xyz_rpy_deg({0.2, -0.1, 0.05}, {1, -2, 6});
  const auto source = test::transform(T_true.inverse(), test::sample_scene(scene, 30.0, 0.003, 22));
  NdtMap map({0.7, 5, 1e-2});
  map.add(target);
  for (int neighbors : {1, 7, 27})
    for (bool full : {true, false}) {
      RegistrationSettings s;
      s.neighbors = neighbors;
      s.ndt_full_hessian = full;
      s.max_iterations = 2;  // H and score are reported at the final estimate, away from T_true
      const RegistrationResult r = align_ndt(map, source, Eigen::Isometry3d::Identity(), s);
      const Brute b = brute_force(map, source, r.T_target_source, neighbors, full, s.outlier_ratio);
      const std::string what = "neighbors " + std::to_string(neighbors) + (full ? " full" : " gauss-newton");
      EXPECT_LT((r.H - b.H).norm(), 1e-9 * b.H.norm()) << what;
      EXPECT_NEAR(r.score, b.cost, 1e-9 * std::abs(b.cost)) << what;
      EXPECT_GT(b.H.norm(), 0.0) << what;
    }
}

// Points that cannot hit a Gaussian (NaN, infinite, beyond the key range, or in empty space) add
// exactly nothing: H, score and result equal those of the clean cloud up to summation order, for
// every neighbour mode (the 1-neighbour batch gives such points a zero-weight stand-in Gaussian).
TEST(NdtFactor, NonFiniteAndFarPointsContributeNothing) {
  const test::Scene scene = test::room_scene();
  const auto target = test::sample_scene(scene, 30.0, 0.003, 25);
  const Eigen::Isometry3d T_true = pose_from_xyz_rpy_deg({0.2, 0.1, 0.0}, {1, 1, -5});
  const auto clean = test::transform(T_true.inverse(), test::sample_scene(scene, 30.0, 0.003, 26));
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d junk[] = {{nan, 0, 0}, {0, inf, 0}, {0, 0, -inf}, {1e7, 0, 0}, {0, -1e7, 3}, {1e5, 2e5, 0}};
  std::vector<Eigen::Vector3d> dirty;
  for (size_t i = 0; i < clean.size(); ++i) {
    dirty.push_back(clean[i]);
    if (i % 7 == 0) dirty.push_back(junk[(i / 7) % 6]);
  }
  NdtMap map({0.7, 5, 1e-2});
  map.add(target);
  for (int neighbors : {1, 7, 27}) {
    RegistrationSettings s;
    s.neighbors = neighbors;
    s.max_iterations = 3;
    const RegistrationResult a = align_ndt(map, clean, Eigen::Isometry3d::Identity(), s);
    const RegistrationResult b = align_ndt(map, dirty, Eigen::Isometry3d::Identity(), s);
    const std::string what = "neighbors " + std::to_string(neighbors);
    ASSERT_TRUE(b.H.allFinite()) << what;
    EXPECT_LT((a.H - b.H).norm(), 1e-9 * a.H.norm()) << what;
    EXPECT_NEAR(a.score, b.score, 1e-9 * std::abs(a.score)) << what;
    EXPECT_EQ(a.num_correspondences, b.num_correspondences) << what;
    EXPECT_LT((a.T_target_source.matrix() - b.T_target_source.matrix()).norm(), 1e-9) << what;
  }
}

// The returned rotation is orthonormal to rounding (steps are re-orthonormalized, not just chained).
TEST(NdtFactor, ReturnedRotationIsOrthonormal) {
  const test::Scene scene = test::room_scene();
  const auto target = test::sample_scene(scene, 30.0, 0.003, 23);
  const Eigen::Isometry3d T_true = pose_from_xyz_rpy_deg({0.3, 0.2, 0.0}, {2, 1, 8});
  const auto source = test::transform(T_true.inverse(), test::sample_scene(scene, 30.0, 0.003, 24));
  NdtMap map({0.7, 5, 1e-2});
  map.add(target);
  const RegistrationResult r = align_ndt(map, source, Eigen::Isometry3d::Identity(), RegistrationSettings{});
  const Eigen::Matrix3d R = r.T_target_source.linear();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-14);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  EXPECT_GT(r.iterations, 2);
}

}  // namespace
}  // namespace wearmap
