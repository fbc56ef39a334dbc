#pragma once
// A time-stamped trajectory T_world_frame(t), with interpolation. Used for ground truth, the
// estimated body trajectory, the IMU orientation track and per-point deskewing.
#include <Eigen/Geometry>
#include <vector>

namespace wearmap {

struct StampedPose {
  double t = 0.0;  // seconds
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
};

class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(std::vector<StampedPose> poses);  // throws if times are not increasing

  void push_back(double t, const Eigen::Isometry3d& T);  // throws if t <= last time
  size_t size() const { return poses_.size(); }
  bool empty() const { return poses_.empty(); }
  const StampedPose& operator[](size_t i) const { return poses_[i]; }
  const std::vector<StampedPose>& poses() const { return poses_; }
  double start_time() const;
  double end_time() const;

  // Pose at time t: slerp/lerp between the neighbouring samples. Outside the covered span the
  // nearest end is extrapolated with the velocity of the first/last segment when extrapolate is
  // true, else clamped.
  Eigen::Isometry3d at(double t, bool extrapolate = false) const;
  // The samples at() interpolates t between: poses i - 1 and i, i in [1, size() - 1] (the first or
  // last pair outside the covered span). Requires size() >= 2.
  size_t segment(double t) const;
  bool covers(double t) const;

 private:
  std::vector<StampedPose> poses_;
};

}  // namespace wearmap
