#pragma once
// Health of one sweep's registration (issue 7). Flags, as written to frames.csv:
//   not_converged  the optimizer hit its iteration cap
//   low_fitness    too few source points found a Gaussian / neighbour
//   degenerate     smallest Hessian eigenvalue per point below the threshold (featureless corridor)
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
};

// Flags of one attempt (empty = healthy).
std::vector<std::string> judge_registration(const HealthInput& in, const RunConfig& config);
// Whether the flags call for the coarse retry (degenerate alone does not: a retry cannot add geometry).
bool needs_retry(const std::vector<std::string>& flags);
std::string join_flags(const std::vector<std::string>& flags);  // "a|b", "" when none

}  // namespace wearmap
