#include "wearmap/mapping/imu_track.hpp"

#include <algorithm>

namespace wearmap {

ImuTrack::ImuTrack(std::vector<ImuSample> samples, const Eigen::Isometry3d& T_body_imu)
    : samples_(std::move(samples)), q_imu_body_(Eigen::Quaterniond(T_body_imu.linear()).conjugate()) {
  for (auto& s : samples_) s.q_ground_imu.normalize();
}

bool ImuTrack::covers(double t) const {
  return !samples_.empty() && t >= samples_.front().t && t <= samples_.back().t;
}

Eigen::Quaterniond ImuTrack::q_ground_body(double t) const {
  if (samples_.empty()) return Eigen::Quaterniond::Identity();
  auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                             [](double v, const ImuSample& s) { return v < s.t; });
  Eigen::Quaterniond q_ground_imu;
  if (it == samples_.begin()) {
    q_ground_imu = samples_.front().q_ground_imu;
  } else if (it == samples_.end()) {
    q_ground_imu = samples_.back().q_ground_imu;
  } else {
    const ImuSample& a = *(it - 1);
    const ImuSample& b = *it;
    const double s = (t - a.t) / (b.t - a.t);
    q_ground_imu = a.q_ground_imu.slerp(s, b.q_ground_imu);
  }
  return (q_ground_imu * q_imu_body_).normalized();
}

Eigen::Matrix3d ImuTrack::delta(double t0, double t1) const {
  return (q_ground_body(t0).conjugate() * q_ground_body(t1)).toRotationMatrix();
}

}  // namespace wearmap
