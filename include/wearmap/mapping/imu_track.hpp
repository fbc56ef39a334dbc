#pragma once
// The IMU orientation track: R_ground_body(t) by slerp between IMU samples, through the extrinsic
// (R_ground_body = R_ground_imu * R_imu_body). The paper pre-aligns each sweep with this rotation.
#include <Eigen/Geometry>
#include <vector>

#include "wearmap/io/dataset.hpp"

namespace wearmap {

class ImuTrack {
 public:
  ImuTrack() = default;
  ImuTrack(std::vector<ImuSample> samples, const Eigen::Isometry3d& T_body_imu);

  bool empty() const { return samples_.empty(); }
  size_t size() const { return samples_.size(); }
  bool covers(double t) const;
  // Orientation of the body in the ground frame (z up); clamped outside the covered span.
  Eigen::Quaterniond q_ground_body(double t) const;
  // Rotation of the body between t0 and t1: R_body(t0)_body(t1).
  Eigen::Matrix3d delta(double t0, double t1) const;

 private:
  std::vector<ImuSample> samples_;
  Eigen::Quaterniond q_imu_body_ = Eigen::Quaterniond::Identity();
};

}  // namespace wearmap
