#pragma once
// Health of one sweep's registration (issue 7). Flags, as written to frames.csv:
//   not_converged  the optimizer hit its iteration cap
//   low_fitness    too few source points found a Gaussian / neighbour
//   low_score      NDT score per point above kLowScoreRatio x the median of the last accepted sweeps
//                  (scores are negative: the sweep matches the map much worse than its predecessors)
//   degenerate     a direction of translation is barely constrained: translation_conditioning() below
//                  kDegenerateConditioning (featureless corridor, one plane), or, when
//                  health_min_eigenvalue > 0, the smallest Hessian eigenvalue per point below it
//   jump           the result is far from the motion-model (+IMU) guess
//   imu_disagree   the sweep-to-sweep rotation differs from the IMU's
//   recovered      the first attempt was suspicious, the coarser retry was accepted
//   fallback       still bad: the guess was used and the sweep was not added to the map
//   skipped        too few points to register (no pose)
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "wearmap/mapping/config.hpp"
#include "wearmap/registration/settings.hpp"

namespace wearmap {

struct HealthInput {
  const RegistrationResult* reg = nullptr;
  Eigen::Isometry3d T_guess = Eigen::Isometry3d::Identity();     // world_body
  Eigen::Isometry3d T_result = Eigen::Isometry3d::Identity();    // world_body
  Eigen::Isometry3d T_prev = Eigen::Isometry3d::Identity();      // world_body of the previous sweep
  std::optional<Eigen::Matrix3d> R_imu_prev_cur;                 // IMU rotation between the sweeps
  double score_reference = 0.0;  // median score per point of recent accepted sweeps (< 0: NDT), 0 = none
};

// Smallest / largest eigenvalue of the translation block of the registration's Hessian: ~0 when a
// direction of motion is unconstrained (along a featureless corridor, in the plane of a single plane),
// ~0.1-1 in a room. Dimensionless, so it does not depend on the point count or the NDT constants.
// NaN (not judged) when the result carries no Hessian (all zero).
double translation_conditioning(const RegistrationResult& reg);
// Calibrated on simulated walks (tests/divergence, BENCHMARK.md reliability): university-floor walks
// stay >= 0.135 on every sweep; a 60 m featureless corridor gives 0.013-0.042 (its far end walls
// still hold the axis), a single-plane sweep 0.010 (the NDT covariance clamp, 1e-2, sets that floor).
inline constexpr double kDegenerateConditioning = 0.07;
// Calibrated likewise (ratio of a sweep's score to the median of the last 10 accepted ones): >= 0.90
// on straight walking, >= 0.77 for the smeared sweeps of a 90 deg turn in 0.3 s; a sweep registered
// 15 deg off in that turn (no IMU) 0.24, another building's sweep 0.16, one plane 0.10, garbage 0.005.
inline constexpr double kLowScoreRatio = 0.55;
// Flags of one attempt (empty = healthy).
std::vector<std::string> judge_registration(const HealthInput& in, const RunConfig& config);
// Whether the flags call for the coarse retry (degenerate alone does not: a retry cannot add geometry).
bool needs_retry(const std::vector<std::string>& flags);
std::string join_flags(const std::vector<std::string>& flags);  // "a|b", "" when none

}  // namespace wearmap
