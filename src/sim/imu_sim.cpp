#include "wearmap/sim/imu_sim.hpp"

#include <cmath>

#include "random.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/core/pose.hpp"

namespace wearmap::sim {

std::vector<ImuSample> simulate_imu(const Walk& walk, const Eigen::Isometry3d& T_body_imu,
                                    const ImuSimConfig& config, double t_begin, double t_end, uint64_t seed) {
  if (!(config.rate_hz >= 1.0 && config.rate_hz <= 2000.0))
    throw usage_error("--imu-rate-hz", "IMU rate must be in [1, 2000] Hz");
  constexpr double kDeg = M_PI / 180.0;
  constexpr double h_rot = 1e-4;  // s, central difference for the angular rate
  constexpr double h_acc = 1e-3;  // s, second difference for the acceleration
  auto pose = [&](double t) { return walk.T_world_body(t) * T_body_imu; };
  sim_detail::Rng rng(sim_detail::stream_seed(seed, 0x1305, 0));
  std::vector<ImuSample> out;
  const size_t n = static_cast<size_t>(std::floor((t_end - t_begin) * config.rate_hz + 1e-9)) + 1;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const double t = t_begin + static_cast<double>(i) / config.rate_hz;
    const Eigen::Isometry3d T = pose(t);
    const Eigen::Matrix3d R = T.rotation();
    const Eigen::Isometry3d Tm = pose(t - h_acc), Tp = pose(t + h_acc);
    const Eigen::Vector3d a_world = (Tp.translation() - 2.0 * T.translation() + Tm.translation()) / (h_acc * h_acc);
    // omega_world from R(t+h) R(t-h)^T = exp([omega] 2h).
    const Eigen::Matrix3d Rp = pose(t + h_rot).rotation(), Rm = pose(t - h_rot).rotation();
    const Eigen::Vector3d omega_world = so3_log(Rp * Rm.transpose()) / (2.0 * h_rot);

    ImuSample s;
    s.t = t;
    s.has_rates = true;
    s.gyro = R.transpose() * omega_world;
    s.accel = R.transpose() * (a_world + Eigen::Vector3d(0.0, 0.0, kGravity_m_s2));
    for (int k = 0; k < 3; ++k) s.gyro[k] += config.gyro_sigma_rad_s * rng.normal();
    for (int k = 0; k < 3; ++k) s.accel[k] += config.accel_sigma_m_s2 * rng.normal();
    Eigen::Vector3d rpy = rpy_from_rotation(R);
    const double sigma = config.orientation_sigma_deg * kDeg;
    rpy.x() += sigma * rng.normal();
    rpy.y() += sigma * rng.normal();
    rpy.z() += sigma * rng.normal() + config.heading_drift_deg_per_min * kDeg * (t - t_begin) / 60.0;
    s.q_ground_imu = Eigen::Quaterniond(rotation_from_rpy(rpy.x(), rpy.y(), rpy.z())).normalized();
    out.push_back(s);
  }
  return out;
}

}  // namespace wearmap::sim
