#include "sweep_eval.hpp"

#include <algorithm>

#include "wearmap/eval/cloud_metrics.hpp"
#include "wearmap/preprocess/filters.hpp"

namespace wearmap {
namespace {
// 0.25 m cells: at the 5 cm eval voxel a cell holds up to ~25 surface points, and a query with a
// neighbour a few cm away usually opens one to four cells.
constexpr double kCellM = 0.25;
}  // namespace

SweepEvaluator::SweepEvaluator(const RunConfig& c, int num_threads)
    : config_(c), threads_(num_threads), to_map_(c.mode == "scan-to-map"), map_(kCellM, c.eval_voxel_m),
      prev_(kCellM) {}

void SweepEvaluator::evaluate(const OdometryFrame& f, FrameRecord& rec) {
  std::vector<Eigen::Vector3d>& aligned = aligned_;
  aligned.resize(f.points_body.size());
  for (size_t i = 0; i < aligned.size(); ++i) aligned[i] = f.T_world_body * f.points_body[i];
  const double dmax = config_.eval_max_correspondence_m;
  const double cap2 = config_.eval_radius_m * config_.eval_radius_m;
  if (!f.first && !prev_.empty()) {
    const CloudDistanceStats sp = nn_distance_stats(
        aligned, [&](const Eigen::Vector3d& p) { return std::min(prev_.nearest_sq(p), cap2); }, dmax, threads_);
    rec.rmse_prev_m = sp.rmse_m;
    CloudDistanceStats s = sp;
    if (to_map_ && !map_.empty())
      s = nn_distance_stats(
          aligned, [&](const Eigen::Vector3d& p) { return std::min(map_.nearest_sq(p), cap2); }, dmax, threads_);
    rec.rmse_m = s.rmse_m;
    rec.inlier_rmse_m = s.inlier_rmse_m;
    rec.fitness = s.fitness;
  }
  if (!f.added_to_map) return;  // a rejected sweep is no fixed cloud for the next ones
  // Only the positions: the fixed clouds keep no attributes (no copy and no averaging of them);
  // the buffers and the previous sweep's grid cells are reused sweep after sweep.
  raw_world_.xyz.assign(f.deskewed_body.xyz.begin(), f.deskewed_body.xyz.end());
  transform_in_place(raw_world_, f.T_world_body);
  voxel_downsample_xyz(raw_world_.xyz, config_.eval_voxel_m, world_);
  prev_.clear();
  prev_.add(world_);
  if (to_map_) map_.add(world_);
}

}  // namespace wearmap
