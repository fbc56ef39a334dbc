#include "sweep_eval.hpp"

#include <algorithm>

#include "wearmap/eval/cloud_metrics.hpp"
#include "wearmap/preprocess/filters.hpp"

namespace wearmap {
namespace {
// Cell sizes of the two grids. The size changes no result (the search is exact; frames.csv
// identical at every size tried), only its cost.
// The map (dense: every 5 cm voxel of the surfaces seen, a cell holds up to ~60 points): 0.35 m,
// most queries end in the query's cell or open one to three neighbours; evaluation instructions of
// 30 sweeps (callgrind, session 5) at 0.15 / 0.25 / 0.35 / 0.5 / 0.7 m: 507 / 424 / 398 / 405 / 438 M.
// The previous sweep (sparse: one sweep's rings, ~14 points per 0.35 m cell, nearest distances
// ~15 cm rms): 1 m. With 0.35 m cells a query opened ~3 cells and often went beyond ring 1, and
// the data-dependent branches of that search mispredicted: 10 s walk, callgrind of the whole
// evaluation, 0.35 -> 1 m: mispredicted conditional branches 8.94 M -> 5.81 M, L1 read misses
// 11.7 M -> 10.7 M, instructions 1600 -> 1537 M (session 7).
constexpr double kMapCellM = 0.35;
constexpr double kPrevCellM = 1.0;
}  // namespace

SweepEvaluator::SweepEvaluator(const RunConfig& c, int num_threads)
    : config_(c), threads_(num_threads), to_map_(c.mode == "scan-to-map"), map_(kMapCellM, c.eval_voxel_m),
      prev_(kPrevCellM) {}

void SweepEvaluator::evaluate(const OdometryFrame& f, FrameRecord& rec) {
  world_of_ = nullptr;
  std::vector<Eigen::Vector3d>& aligned = aligned_;
  aligned.resize(f.points_body.size());
  for (size_t i = 0; i < aligned.size(); ++i) aligned[i] = f.T_world_body * f.points_body[i];
  const double dmax = config_.eval_max_correspondence_m;
  const double cap2 = config_.eval_radius_m * config_.eval_radius_m;
  // Squared distances to a fixed cloud, capped; serially without the std::function call per query
  // (the pipeline's evaluation thread passes 1 thread), else in parallel: the same values.
  const auto stats = [&](const detail::NnGrid& g) {
    if (threads_ != 1)
      return nn_distance_stats(
          aligned, [&](const Eigen::Vector3d& p) { return std::min(g.nearest_sq(p), cap2); }, dmax, threads_);
    d2_.resize(aligned.size());
    for (size_t i = 0; i < aligned.size(); ++i) d2_[i] = std::min(g.nearest_sq(aligned[i]), cap2);
    return distance_stats_from_sq(d2_, dmax);
  };
  if (!f.first && !prev_.empty()) {
    const CloudDistanceStats sp = stats(prev_);
    rec.rmse_prev_m = sp.rmse_m;
    const CloudDistanceStats s = to_map_ && !map_.empty() ? stats(map_) : sp;
    rec.rmse_m = s.rmse_m;
    rec.inlier_rmse_m = s.inlier_rmse_m;
    rec.fitness = s.fitness;
  }
  if (!f.added_to_map) return;  // a rejected sweep is no fixed cloud for the next ones
  // Only the positions: the fixed clouds keep no attributes (no copy and no averaging of them);
  // the buffers and the previous sweep's grid cells are reused sweep after sweep.
  // transform_in_place's arithmetic (R * p + t), straight from the frame's cloud (no copy first).
  const Eigen::Matrix3d R = f.T_world_body.linear();
  const Eigen::Vector3d t = f.T_world_body.translation();
  const std::vector<Eigen::Vector3d>& body = f.deskewed_body.xyz;
  raw_world_.resize(body.size());
  for (size_t i = 0; i < body.size(); ++i) raw_world_[i] = R * body[i] + t;
  world_of_ = &f.deskewed_body;
  voxel_downsample_xyz(raw_world_, config_.eval_voxel_m, world_);
  prev_.assign(world_);
  if (to_map_) map_.add(world_);
}

}  // namespace wearmap
