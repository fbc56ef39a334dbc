#include "wearmap/core/trajectory.hpp"

#include <algorithm>
#include <string>

#include "wearmap/core/error.hpp"
#include "wearmap/core/pose.hpp"

namespace wearmap {

Trajectory::Trajectory(std::vector<StampedPose> poses) : poses_(std::move(poses)) {
  for (size_t i = 1; i < poses_.size(); ++i)
    if (!(poses_[i].t > poses_[i - 1].t))
      throw Error("", "trajectory timestamps not increasing at sample " + std::to_string(i));
}

void Trajectory::push_back(double t, const Eigen::Isometry3d& T) {
  if (!poses_.empty() && !(t > poses_.back().t))
    throw Error("", "trajectory timestamp " + std::to_string(t) + " not after the previous one");
  poses_.push_back({t, T});
}

double Trajectory::start_time() const { return poses_.empty() ? 0.0 : poses_.front().t; }
double Trajectory::end_time() const { return poses_.empty() ? 0.0 : poses_.back().t; }

bool Trajectory::covers(double t) const {
  return !poses_.empty() && t >= poses_.front().t && t <= poses_.back().t;
}

size_t Trajectory::segment(double t) const {
  const auto it = std::upper_bound(poses_.begin(), poses_.end(), t,
                                   [](double v, const StampedPose& p) { return v < p.t; });
  return std::clamp<size_t>(static_cast<size_t>(it - poses_.begin()), 1, poses_.size() - 1);
}

Eigen::Isometry3d Trajectory::at(double t, bool extrapolate) const {
  if (poses_.empty()) throw Error("", "pose requested from an empty trajectory");
  if (poses_.size() == 1) return poses_.front().T;
  if (!extrapolate && t < poses_.front().t) return poses_.front().T;
  if (!extrapolate && t > poses_.back().t) return poses_.back().T;
  const size_t i1 = segment(t);
  const StampedPose& a = poses_[i1 - 1];
  const StampedPose& b = poses_[i1];
  const double s = (t - a.t) / (b.t - a.t);
  if (s >= 0.0 && s <= 1.0) return interpolate(a.T, b.T, s);
  // Constant-velocity extrapolation in the body frame of a.
  const Eigen::Matrix<double, 6, 1> xi = se3_log(a.T.inverse() * b.T);
  return a.T * se3_exp(xi * s);
}

}  // namespace wearmap
