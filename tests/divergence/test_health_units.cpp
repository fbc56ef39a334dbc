// The two health measures added for the divergence tests, on hand-made Hessians and scores.
#include <gtest/gtest.h>

#include <cmath>

#include "wearmap/mapping/health.hpp"

namespace {

using wearmap::HealthInput;
using wearmap::RegistrationResult;

RegistrationResult healthy(const Eigen::Vector3d& translation_eigenvalues) {
  RegistrationResult r;
  r.converged = true;
  r.num_points = 100;
  r.num_correspondences = 100;
  r.H.setIdentity();
  r.H.block<3, 3>(0, 0) *= 50.0;  // rotation block: irrelevant to the measure
  // A rotated diagonal, so the measure cannot just read the diagonal.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  r.H.block<3, 3>(3, 3) = R * translation_eigenvalues.asDiagonal() * R.transpose();
  return r;
}

std::string flags_of(const RegistrationResult& r, double score_reference = 0.0) {
  HealthInput in;
  in.reg = &r;
  in.score_reference = score_reference;
  return wearmap::join_flags(wearmap::judge_registration(in, wearmap::RunConfig{}));
}

TEST(HealthUnits, TranslationConditioningIsTheEigenvalueRatioOfTheTranslationBlock) {
  EXPECT_NEAR(wearmap::translation_conditioning(healthy({2.0, 4.0, 8.0})), 0.25, 1e-12);
  EXPECT_NEAR(wearmap::translation_conditioning(healthy({0.1, 10.0, 10.0})), 0.01, 1e-12);  // one plane-like axis
  EXPECT_EQ(flags_of(healthy({2.0, 4.0, 8.0})), "");
  EXPECT_EQ(flags_of(healthy({0.5, 10.0, 10.0})), "degenerate");  // 0.05 < 0.07: corridor-like
  EXPECT_EQ(flags_of(healthy({0.8, 10.0, 10.0})), "");            // 0.08: room-like enough
  RegistrationResult none;  // no Hessian at all (H = 0): not judged
  none.converged = true;
  none.num_points = none.num_correspondences = 10;
  EXPECT_TRUE(std::isnan(wearmap::translation_conditioning(none)));
  EXPECT_EQ(flags_of(none), "");
}

TEST(HealthUnits, LowScoreIsRelativeToTheRecentMedian) {
  RegistrationResult r = healthy({2.0, 4.0, 8.0});
  r.score_per_point = -1.2;
  EXPECT_EQ(flags_of(r, -2.0), "");           // 0.60 of the median: kept (threshold 0.55)
  r.score_per_point = -1.0;
  EXPECT_EQ(flags_of(r, -2.0), "low_score");  // 0.50 of it
  EXPECT_EQ(flags_of(r, 0.0), "");            // no reference yet: not judged
  EXPECT_TRUE(wearmap::needs_retry({"low_score"}));
}

}  // namespace
