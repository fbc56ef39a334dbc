#pragma once
// Per-sweep relative accuracy (the paper's Table 4 measure), internal to the pipeline: k = 1
// nearest-neighbour distances from the aligned, downsampled sweep to
//  - the previous sweep (rmse_prev_m, both modes: the fair comparison), and
//  - the fixed cloud of the mode (rmse_m): the previous sweep in scan-to-scan, in scan-to-map a
//    voxel map (eval_voxel_m) of the raw registered points of all earlier sweeps near the wearer.
#include <memory>
#include <vector>

#include "wearmap/mapping/config.hpp"
#include "wearmap/mapping/odometry.hpp"
#include "wearmap/mapping/pipeline.hpp"
#include "wearmap/mapping/voxel_map.hpp"

namespace wearmap {

class SweepEvaluator {
 public:
  explicit SweepEvaluator(const RunConfig& config);
  // Fills rmse_m, rmse_prev_m, inlier_rmse_m, fitness, then stores this sweep as a fixed cloud.
  void evaluate(const OdometryFrame& frame, FrameRecord& record);

 private:
  RunConfig config_;
  bool to_map_;
  NearPointMap map_;
  std::vector<Eigen::Vector3d> prev_world_;
};

}  // namespace wearmap
