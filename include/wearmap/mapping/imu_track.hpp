#pragma once
// The IMU orientation track: R_ground_body(t) through the extrinsic (R_ground_body = R_ground_imu *
// R_imu_body). The paper pre-aligns each sweep with this rotation; it also deskews each sweep.
// When the samples carry angular rates, the track is the gyro integral pulled toward the reported
// orientation with time constant fusion_time_constant_s (a complementary filter, run forward and
// backward and averaged, so a gyro bias does not lag it): the reported orientation of a low-cost
// AHRS carries sample-to-sample noise (the simulator's: 0.2 deg white), which, used as is, jitters
// the deskewing of the points within a sweep by the same amount (5 cm at 15 m). Without rates the
// reported orientations are slerped as they are.
#include <Eigen/Geometry>
#include <vector>

#include "wearmap/io/dataset.hpp"

namespace wearmap {

class ImuTrack {
 public:
  ImuTrack() = default;
  // fusion_time_constant_s <= 0: the reported orientations as they are, even with rates.
  ImuTrack(std::vector<ImuSample> samples, const Eigen::Isometry3d& T_body_imu,
           double fusion_time_constant_s = 1.0);

  bool empty() const { return samples_.empty(); }
  size_t size() const { return samples_.size(); }
  bool covers(double t) const;
  bool fused() const { return fused_; }  // the gyro was integrated
  // Orientation of the body in the ground frame (z up); clamped outside the covered span.
  Eigen::Quaterniond q_ground_body(double t) const;
  // Rotation of the body between t0 and t1: R_body(t0)_body(t1).
  Eigen::Matrix3d delta(double t0, double t1) const;

 private:
  std::vector<ImuSample> samples_;  // q_ground_imu: the fused orientation when fused_
  Eigen::Quaterniond q_imu_body_ = Eigen::Quaterniond::Identity();
  bool fused_ = false;
};

}  // namespace wearmap
