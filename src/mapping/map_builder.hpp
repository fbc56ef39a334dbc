#pragma once
// The output map (internal to the pipeline): registered sweeps of the primary LiDAR are merged at
// their registered pose; sweeps of the other LiDARs wait until the trajectory covers them and are
// placed point by point with T_world_lidar(t) = T_world_body(t) * T_body_lidar (the extrinsic is
// already applied by prepare_sweep, the trajectory interpolated at each point's time). With an IMU
// the rotation between two registered poses follows the IMU (imu_aided_pose).
#include <deque>
#include <utility>
#include <vector>

#include "wearmap/core/trajectory.hpp"
#include "wearmap/mapping/imu_track.hpp"
#include "wearmap/mapping/voxel_map.hpp"

namespace wearmap {

// T_world_body(t) from the registered poses and the IMU: the translation as Trajectory::at gives it
// (linear between the poses), the rotation R_a * dR_imu(t_a, t) * slerp(I, C, s) between the poses a
// and b around t, s = (t - t_a) / (t_b - t_a) clamped to [0, 1]: the IMU's own rotation since a,
// with the mismatch C = (R_a dR_imu(t_a, t_b))^-1 R_b at b spread over the interval (so the pose
// is a's at t_a and b's at t_b). A 10 Hz slerp misses the wearer's sway within 0.1 s; the IMU does not.
// Falls back to Trajectory::at when the IMU does not cover t or there are fewer than two poses.
Eigen::Isometry3d imu_aided_pose(const Trajectory& trajectory, const ImuTrack& imu, double t);

// imu_aided_pose at many times (a sweep's deskew samples): each interval's ends are looked up once.
class ImuAidedPoses {
 public:
  ImuAidedPoses(const Trajectory& trajectory, const ImuTrack& imu);  // both must outlive this
  Eigen::Isometry3d operator()(double t);

 private:
  const Trajectory& traj_;
  const ImuTrack& imu_;
  size_t interval_ = 0;  // index of the pose after the cached interval (0: none)
  bool covered_ = false;
  Eigen::Quaterniond qa_, imu_a_inv_, mismatch_;
};

// Places the sweeps in the world frame and hands them on as batches for the output map
// (CentroidVoxelMap::add(batch), which may run on another thread: the pipeline's map thread).
class MapBuilder {
 public:
  using Batch = CentroidVoxelMap::Batch;
  // imu: when not null (and not empty), places the other LiDARs' points with imu_aided_pose.
  MapBuilder(double voxel_m, bool per_point_time, const ImuTrack* imu = nullptr)
      : batcher_(voxel_m), per_point_time_(per_point_time), imu_(imu && !imu->empty() ? imu : nullptr) {}

  // body: deskewed sweep in the body frame at t_ref; point times relative to t_sweep.
  void add_registered(const PointCloud& body, const Eigen::Isometry3d& T_world_body, double t_sweep,
                      uint32_t sweep_index);
  // The same with the body's points already moved: world[i] = T_world_body * body.xyz[i].
  void add_registered(const PointCloud& body, const std::vector<Eigen::Vector3d>& world, double t_sweep,
                      uint32_t sweep_index);
  // A prepared (body-frame) sweep of another LiDAR starting at t_sweep, lasting duration_s.
  void queue_secondary(PointCloud body, double t_sweep, double duration_s);
  // Merges the queued sweeps the trajectory covers (all of them when final, extrapolating at most
  // max_extrapolation_s). Sweeps overlapping a rejected (fallback) interval are dropped.
  void flush(const Trajectory& trajectory, const std::vector<uint32_t>& pose_sweep_index, bool final);
  void reject_interval(double t0, double t1) { rejected_.emplace_back(t0, t1); }

  size_t secondary_dropped() const { return dropped_; }
  // The batches made so far and not yet taken, in order (the caller moves them out).
  std::vector<Batch>& batches() { return out_; }
  // A merged batch whose buffers the next batches reuse (resized, not allocated and zeroed anew:
  // ~0.8 MB a sweep and LiDAR); at most kSpares are kept.
  void give_spare(Batch b) {
    if (spares_.size() < kSpares) spares_.push_back(std::move(b));
  }
  static constexpr size_t kSpares = 8;

 private:
  struct Pending {
    PointCloud body;
    double t = 0.0, duration = 0.0;
  };
  Batch& new_batch();  // appended to out_, a spare's buffers when there is one
  void emit(Batch& b, const std::vector<Eigen::Vector3d>& world, const std::vector<float>& intensity,
            uint32_t sweep_index);

  CentroidVoxelMap::Batcher batcher_;
  std::vector<Batch> out_;
  std::vector<Batch> spares_;
  bool per_point_time_;
  const ImuTrack* imu_;
  std::deque<Pending> queue_;
  std::vector<std::pair<double, double>> rejected_;
  size_t dropped_ = 0;
  std::vector<Eigen::Vector3d> buf_;
};

}  // namespace wearmap
