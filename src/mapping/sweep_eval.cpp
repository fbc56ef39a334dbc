#include "sweep_eval.hpp"

#include "wearmap/eval/cloud_metrics.hpp"
#include "wearmap/preprocess/filters.hpp"
#include "wearmap/preprocess/kdtree.hpp"

namespace wearmap {

SweepEvaluator::SweepEvaluator(const RunConfig& c)
    : config_(c), to_map_(c.mode == "scan-to-map"), map_(c.eval_voxel_m) {}

void SweepEvaluator::evaluate(const OdometryFrame& f, FrameRecord& rec) {
  std::vector<Eigen::Vector3d> aligned(f.points_body.size());
  for (size_t i = 0; i < aligned.size(); ++i) aligned[i] = f.T_world_body * f.points_body[i];
  const double dmax = config_.eval_max_correspondence_m;
  if (!f.first && !prev_world_.empty()) {
    const KdTree prev(prev_world_);
    const CloudDistanceStats sp = nn_distance_stats(aligned, prev, dmax, config_.num_threads);
    rec.rmse_prev_m = sp.rmse_m;
    CloudDistanceStats s = sp;
    if (to_map_) {
      const std::vector<Eigen::Vector3d> near = map_.near(f.T_world_body.translation(), config_.eval_radius_m);
      if (!near.empty()) s = nn_distance_stats(aligned, KdTree(near), dmax, config_.num_threads);
    }
    rec.rmse_m = s.rmse_m;
    rec.inlier_rmse_m = s.inlier_rmse_m;
    rec.fitness = s.fitness;
  }
  if (!f.added_to_map) return;  // a rejected sweep is no fixed cloud for the next ones
  PointCloud raw_world = transformed(f.deskewed_body, f.T_world_body);
  prev_world_ = voxel_downsample(raw_world, config_.eval_voxel_m, config_.num_threads).xyz;
  if (to_map_) map_.add(prev_world_);
}

}  // namespace wearmap
