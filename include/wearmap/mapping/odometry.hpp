#pragma once
// The registration loop of one LiDAR (the paper, Section 3.2): each prepared sweep (body frame) is
// deskewed, downsampled and registered either to the previous sweep (scan-to-scan, poses chained)
// or to the incrementally updated map of all earlier sweeps (scan-to-map), from a constant-velocity
// guess whose rotation comes from the IMU. Suspicious registrations (health.hpp) are retried from
// several starts at the coarse resolution (the guess, no motion, the guess turned +-25 / +-50 deg)
// and refined, and fall back to the guess (not added to the map) when still bad.
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "wearmap/core/point_cloud.hpp"
#include "wearmap/mapping/config.hpp"
#include "wearmap/mapping/imu_track.hpp"
#include "wearmap/registration/settings.hpp"

namespace wearmap {

struct OdometrySetup {
  RunConfig config;
  bool use_imu = false;
  bool use_deskew = false;
  const ImuTrack* imu = nullptr;                              // required when use_imu
  Eigen::Isometry3d T_world_body0 = Eigen::Isometry3d::Identity();  // pose at the first sweep
  double imu_roll_pitch_stddev_rad = 0.0035;
  double imu_heading_stddev_rad = 0.0035;
  // Threads for the starts of a retry (the same results for any count): the pipeline's
  // num_threads, also when config.num_threads is 1 because the stages run on their own threads.
  int retry_threads = 1;
};

struct OdometryFrame {
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();  // at the sweep's reference time
  Eigen::Isometry3d T_guess = Eigen::Isometry3d::Identity();
  RegistrationResult reg;              // of the accepted attempt (empty for the first sweep)
  std::vector<std::string> flags;      // health flags, see health.hpp
  bool added_to_map = true;
  bool first = false;
  std::vector<Eigen::Vector3d> points_body;  // the registered (deskewed, downsampled) sweep
  PointCloud deskewed_body;                  // full resolution, deskewed (when enabled), body frame
  double ms = 0.0;                           // deskew + downsample + registration + map update
};

class Odometry {
 public:
  explicit Odometry(const OdometrySetup& setup);
  ~Odometry();
  // t_ref_s: the sweep's reference time (its middle when points carry times); t_sweep_s: its first
  // point; body: prepared sweep, per-point times relative to t_sweep_s. The pose is at t_ref_s.
  // The body cloud is taken (moved in by the pipeline): it becomes the frame's deskewed_body.
  OdometryFrame process(double t_ref_s, double t_sweep_s, PointCloud body);
  size_t map_voxels() const;      // NDT voxels (scan-to-map) or ICP map points
  size_t map_memory_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wearmap
