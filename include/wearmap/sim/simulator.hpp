#pragma once
// `wearmap simulate`: a whole backpack dataset (DATASET.md layout) with exact ground truth.
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "wearmap/io/dataset.hpp"
#include "wearmap/sim/imu_sim.hpp"
#include "wearmap/sim/site.hpp"
#include "wearmap/sim/vlp16.hpp"
#include "wearmap/sim/walk.hpp"

namespace wearmap::sim {

struct SimConfig {
  double duration_s = 0.0;  // 0 = one round of the route at the walking speed
  uint64_t seed = 1;
  bool vertical = true;     // the inclined second VLP-16 (lidar2/)
  double noise_scale = 1.0; // scales every noise sigma (range, IMU); 0 = noise free
  WalkConfig walk;
  LidarSimConfig lidar;     // rate_hz, range noise, dropout (shared by both lidars)
  BodyModel body;
  ImuSimConfig imu;
  // The paper's rig: LiDAR 1 horizontal above the head, LiDAR 2 on the back, pitched 60 deg
  // forward so its scan plane sweeps the walls and the floor steeply; the IMU in the backpack.
  // Body frame: x forward, y left, z up, origin on the wearer's vertical axis.
  Eigen::Isometry3d T_body_lidar1 = default_T_body_lidar1();
  Eigen::Isometry3d T_body_lidar2 = default_T_body_lidar2();
  Eigen::Isometry3d T_body_imu = default_T_body_imu();
  int num_threads = 2;
  int azimuth_stride = 1;   // > 1 simulates every n-th firing cycle only (fast tests)

  static Eigen::Isometry3d default_T_body_lidar1();
  static Eigen::Isometry3d default_T_body_lidar2();
  static Eigen::Isometry3d default_T_body_imu();
};

struct SimSummary {
  size_t sweeps = 0;        // per lidar
  size_t points = 0;        // all lidars
  double duration_s = 0.0;
  double route_length_m = 0.0;
};

// The rig.yaml the simulator writes (initial_pose = true T_world_body at the first sweep; IMU
// sigmas scaled by noise_scale).
Rig make_rig(const SimConfig& config, const Walk& walk);
size_t sweep_count(const SimConfig& config, const Walk& walk);
// The walk the simulator uses for a site and config (for tests that need the true trajectory).
Walk make_walk(const Site& site, const SimConfig& config);

// Writes the dataset to out_dir through a temporary folder beside it that is renamed at the end:
// an error leaves nothing behind. out_dir must not exist or be empty unless `force`
// (then it is replaced). progress(done, total) is called after each finished sweep (any thread).
SimSummary simulate_dataset(const Site& site, const SimConfig& config, const std::filesystem::path& out_dir,
                            bool force = false, const std::function<void(size_t, size_t)>& progress = {});

}  // namespace wearmap::sim
