#pragma once
// Per-sweep relative accuracy (the paper's Table 4 measure), internal to the pipeline: k = 1
// nearest-neighbour distances from the aligned, downsampled sweep to
//  - the previous sweep (rmse_prev_m, both modes: the fair comparison), and
//  - the fixed cloud of the mode (rmse_m): the previous sweep in scan-to-scan, in scan-to-map a
//    voxel map (eval_voxel_m, first point per voxel) of the raw registered points of all earlier
//    sweeps.
// Both fixed clouds are hashed grids (nn_grid.hpp) updated with each sweep: exact nearest
// neighbours without rebuilding a kd-tree of the map every sweep. A distance is capped at
// eval_radius_m (40 m by default: in practice never reached).
#include <memory>
#include <vector>

#include "nn_grid.hpp"
#include "wearmap/mapping/config.hpp"
#include "wearmap/mapping/odometry.hpp"
#include "wearmap/mapping/pipeline.hpp"

namespace wearmap {

class SweepEvaluator {
 public:
  // num_threads: for the distance queries (the pipeline passes 1 when evaluation runs beside the
  // registration on its own thread).
  SweepEvaluator(const RunConfig& config, int num_threads);
  // Fills rmse_m, rmse_prev_m, inlier_rmse_m, fitness, then stores this sweep as a fixed cloud.
  void evaluate(const OdometryFrame& frame, FrameRecord& record);
  size_t memory_bytes() const { return map_.memory_bytes() + prev_.memory_bytes(); }
  // The world positions of frame's deskewed_body (T_world_body * p) when the last evaluate() was of
  // this frame and computed them (a sweep added to the map), else null.
  const std::vector<Eigen::Vector3d>* world_points(const OdometryFrame& frame) const {
    return world_of_ == &frame.deskewed_body ? &raw_world_ : nullptr;
  }

 private:
  RunConfig config_;
  int threads_;
  bool to_map_;
  detail::NnGrid map_;   // scan-to-map fixed cloud
  detail::NnGrid prev_;  // the previous accepted sweep
  // Working buffers, reused sweep after sweep (no page faults on fresh memory per sweep).
  std::vector<Eigen::Vector3d> aligned_, raw_world_, world_;
  std::vector<double> d2_;
  const PointCloud* world_of_ = nullptr;  // the cloud raw_world_ holds
};

}  // namespace wearmap
