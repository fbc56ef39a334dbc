#include "wearmap/mapping/health.hpp"

#include <cmath>
#include <limits>

#include "wearmap/core/pose.hpp"
#include "wearmap/registration/registration.hpp"

namespace wearmap {

double translation_conditioning(const RegistrationResult& r) {
  if (r.H.block<3, 3>(3, 3).isZero(0.0)) return std::numeric_limits<double>::quiet_NaN();  // no Hessian: nothing to judge
  return translation_conditioning(r.H);
}

std::vector<std::string> judge_registration(const HealthInput& in, const RunConfig& c) {
  std::vector<std::string> flags;
  const RegistrationResult& r = *in.reg;
  if (!r.converged) flags.push_back("not_converged");
  const double fitness = r.num_points ? double(r.num_correspondences) / double(r.num_points) : 0.0;
  if (fitness < c.health_min_fitness) flags.push_back("low_fitness");
  if (in.score_reference < 0.0 && r.score_per_point > kLowScoreRatio * in.score_reference)
    flags.push_back("low_score");
  const bool weak = translation_conditioning(r) < kDegenerateConditioning ||
                    (c.health_min_eigenvalue > 0.0 && r.num_points > 0 &&
                     r.min_eigenvalue / double(r.num_points) < c.health_min_eigenvalue);
  if (weak) flags.push_back("degenerate");
  constexpr double kDeg = 180.0 / M_PI;
  if (translation_error_m(in.T_guess, in.T_result) > c.health_jump_m ||
      rotation_error_deg(in.T_guess, in.T_result) > c.health_jump_deg)
    flags.push_back("jump");
  if (in.R_imu_prev_cur) {
    const Eigen::Matrix3d R_est = (in.T_prev.inverse() * in.T_result).linear();
    if (rotation_angle_rad(in.R_imu_prev_cur->transpose() * R_est) * kDeg > c.health_imu_disagree_deg)
      flags.push_back("imu_disagree");
  }
  return flags;
}

bool needs_retry(const std::vector<std::string>& flags) {
  for (const auto& f : flags)
    if (f != "degenerate") return true;
  return false;
}

std::string join_flags(const std::vector<std::string>& flags) {
  std::string s;
  for (const auto& f : flags) s += (s.empty() ? "" : "|") + f;
  return s;
}

}  // namespace wearmap
