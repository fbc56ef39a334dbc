#pragma once
// Trajectory accuracy like evo / the KITTI metric: ATE (optionally after a least-squares SE(3)
// alignment, Umeyama without scale) and RPE over fixed travelled distances.
#include <Eigen/Geometry>
#include <vector>

#include "wearmap/core/trajectory.hpp"

namespace wearmap {

struct AteResult {
  size_t pairs = 0;  // estimated poses matched with an interpolated ground-truth pose
  double rmse_m = 0, mean_m = 0, median_m = 0, max_m = 0;
  double rot_rmse_deg = 0;
  Eigen::Isometry3d T_gt_est = Eigen::Isometry3d::Identity();  // the alignment used
};
// Ground truth is interpolated at each estimated timestamp (poses outside its span are skipped).
AteResult compute_ate(const Trajectory& estimate, const Trajectory& groundtruth, bool align_se3);

struct RpeResult {
  double delta_m = 0;       // travelled distance between the pose pairs
  size_t pairs = 0;
  double trans_rmse_m = 0;  // of the relative translation error
  double trans_percent = 0; // mean translation error / delta, in % (KITTI)
  double rot_rmse_deg = 0;
  double rot_deg_per_m = 0;
};
std::vector<RpeResult> compute_rpe(const Trajectory& estimate, const Trajectory& groundtruth,
                                   const std::vector<double>& deltas_m);

}  // namespace wearmap
