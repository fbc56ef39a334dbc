#include "wearmap/sim/walk.hpp"

#include <algorithm>
#include <cmath>

#include "wearmap/core/error.hpp"
#include "wearmap/core/pose.hpp"

namespace wearmap::sim {
namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kGridStep_s = 0.01;  // polyline samples fed into the Gaussian
constexpr double kKernelSigmas = 7.0;  // terms entering the window weigh < 1e-10: no steps in p(t)
}  // namespace

Walk::Walk(std::vector<Eigen::Vector2d> route, double floor_z, const WalkConfig& config)
    : route_(std::move(route)), floor_z_(floor_z), config_(config) {
  if (route_.size() < 3) throw usage_error("route", "a walk needs at least 3 waypoints");
  if (!(config_.speed_mps > 0.05 && config_.speed_mps < 10.0))
    throw usage_error("--speed", "walking speed must be in (0.05, 10) m/s");
  if (!(config_.turn_smoothing_s > 0.02)) throw usage_error("turn_smoothing_s", "must be > 0.02 s");
  cumulative_.push_back(0.0);
  for (size_t i = 0; i < route_.size(); ++i) {
    const double seg = (route_[(i + 1) % route_.size()] - route_[i]).norm();
    if (seg < 1e-6) throw usage_error("route", "waypoint " + std::to_string(i) + " repeats the next one");
    cumulative_.push_back(cumulative_.back() + seg);
  }
  length_ = cumulative_.back();
}

void Walk::smoothed_xy(double t, Eigen::Vector2d& p, Eigen::Vector2d& v) const {
  // p(t) = sum_k w_k b_k / sum_k w_k with w_k = exp(-(t - t_k)^2 / 2 sigma^2) over polyline
  // samples b_k at t_k = k * step; differentiated in closed form (quotient rule). The weights
  // follow the recurrence w_{k+1} = w_k r_k, r_{k+1} = r_k q (one exp per evaluation).
  const double sigma = config_.turn_smoothing_s;
  const double inv_var = 1.0 / (sigma * sigma);
  const long k0 = static_cast<long>(std::floor((t - kKernelSigmas * sigma) / kGridStep_s));
  const long k1 = static_cast<long>(std::ceil((t + kKernelSigmas * sigma) / kGridStep_s));
  const double h = kGridStep_s;
  double u = t - static_cast<double>(k0) * h;  // t - t_k
  double w = std::exp(-0.5 * u * u * inv_var);
  double r = std::exp((u * h - 0.5 * h * h) * inv_var);
  const double q = std::exp(-h * h * inv_var);
  // Polyline position advanced incrementally along the arc length.
  double s = std::fmod(config_.speed_mps * static_cast<double>(k0) * h, length_);
  if (s < 0.0) s += length_;
  size_t seg = static_cast<size_t>(std::upper_bound(cumulative_.begin(), cumulative_.end(), s) - cumulative_.begin());
  seg = std::clamp<size_t>(seg, 1, route_.size()) - 1;
  const double ds = config_.speed_mps * h;
  Eigen::Vector2d num = Eigen::Vector2d::Zero(), dnum = Eigen::Vector2d::Zero();
  double den = 0.0, dden = 0.0;
  for (long k = k0; k <= k1; ++k) {
    const Eigen::Vector2d& a = route_[seg];
    const Eigen::Vector2d& b = route_[(seg + 1) % route_.size()];
    const Eigen::Vector2d bk = a + (s - cumulative_[seg]) / (cumulative_[seg + 1] - cumulative_[seg]) * (b - a);
    const double dw = -u * inv_var * w;
    num += w * bk;
    dnum += dw * bk;
    den += w;
    dden += dw;
    w *= r;
    r *= q;
    u -= h;
    s += ds;
    while (s >= cumulative_[seg + 1]) {
      if (++seg == route_.size()) {
        seg = 0;
        s -= length_;
      }
    }
  }
  p = num / den;
  v = (dnum * den - num * dden) / (den * den);
}

double Walk::heading(double t) const {
  Eigen::Vector2d p, v;
  smoothed_xy(t, p, v);
  return std::atan2(v.y(), v.x());
}

Eigen::Isometry3d Walk::T_world_body(double t) const {
  Eigen::Vector2d p, v;
  smoothed_xy(t, p, v);
  const WalkConfig& c = config_;
  const double step = 2.0 * M_PI * c.step_frequency_hz * t + c.gait_phase_rad;  // one cycle per step
  const double stride = 0.5 * step;                                             // one per stride
  const double z = floor_z_ + c.body_height_m + c.bob_amplitude_m * std::cos(step);
  const double roll = c.sway_roll_deg * kDeg * std::sin(stride);
  const double pitch = c.sway_pitch_deg * kDeg * std::sin(step + 0.5);
  const double yaw = std::atan2(v.y(), v.x()) + c.sway_yaw_deg * kDeg * std::sin(stride + 1.0);
  return pose_from_xyz_rpy(Eigen::Vector3d(p.x(), p.y(), z), Eigen::Vector3d(roll, pitch, yaw));
}

}  // namespace wearmap::sim
