#pragma once
// `wearmap run`: a recording in, one georeferenced map of the whole walk, the trajectory and the
// per-sweep health/accuracy out. Streaming: raw sweeps are never all kept; the output map is a
// voxel hash of centroids filled as the walk goes.
#include <atomic>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "wearmap/core/chunked_cloud.hpp"
#include "wearmap/core/point_cloud.hpp"
#include "wearmap/core/trajectory.hpp"
#include "wearmap/eval/reference_check.hpp"
#include "wearmap/eval/trajectory_metrics.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/mapping/config.hpp"

namespace wearmap {

struct FrameRecord {
  size_t index = 0;
  double t = 0.0;         // pose timestamp (s)
  bool has_pose = false;  // false for skipped sweeps
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double rmse_m = kNaN;         // NN distance to the fixed cloud of the mode (prev sweep / map)
  double rmse_prev_m = kNaN;    // NN distance to the previous sweep (both modes: fair comparison)
  double inlier_rmse_m = kNaN;  // over distances <= eval_max_correspondence_m
  double fitness = kNaN;        // fraction of such points
  int iterations = 0;
  bool converged = false;
  double score = 0.0;           // registration score per point
  double min_eigenvalue = 0.0, condition_number = 0.0;
  double ms = 0.0;              // registration wall time (deskew, downsample, align, map update)
  double read_ms = 0.0, eval_ms = 0.0, map_ms = 0.0;
  size_t points = 0;            // registered (downsampled) points
  std::string flags;
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
};

struct RunStats {
  size_t sweeps = 0, registered = 0, skipped = 0, flagged = 0, recovered = 0, fallback = 0;
  size_t secondary_sweeps = 0, secondary_skipped = 0;
  double recording_s = 0.0;      // time span of the walk
  // Stage times are sums of the per-sweep times; with num_threads >= 2 the stages overlap (reading,
  // evaluation and map merging run beside the registration), so they add up to more than wall_s.
  double wall_s = 0.0, registration_s = 0.0, eval_s = 0.0, read_s = 0.0, map_s = 0.0;
  // CPU time of the registration thread in the registration (registration_s is its wall time):
  // registration_s well above it means the odometry, the critical path, waited for a core.
  double registration_cpu_s = 0.0;
  double realtime_factor = 0.0;  // recording_s / wall_s
  // The whole process until the outputs are written (set by write_run_outputs_evaluating; in
  // `compare`, since the process started, i.e. the cases before included): end to end.
  double process_wall_s = std::numeric_limits<double>::quiet_NaN();
  double process_cpu_s = std::numeric_limits<double>::quiet_NaN();
  double peak_rss_mb = 0.0;
  size_t map_points = 0, ndt_voxels = 0;
  double ndt_memory_mb = 0.0, output_map_memory_mb = 0.0;  // the output map's: its peak in memory
  size_t map_spills = 0;         // times the output map reached map_memory_mb and went to disk
  double map_spilled_mb = 0.0;   // written to disk then (0: the map stayed in memory)
  double eval_memory_mb = 0.0;   // the evaluation's fixed clouds (map + previous sweep) at the end
  double avg_rmse_m = 0, min_rmse_m = 0, avg_rmse_prev_m = 0, min_rmse_prev_m = 0;
  double avg_inlier_rmse_m = 0, avg_fitness = 0;
};

struct RunEvaluation {
  bool has_groundtruth = false;
  AteResult ate_aligned, ate_raw;
  std::vector<RpeResult> rpe;
  bool has_reference = false;
  bool reference_via_groundtruth = false;  // map moved into the truth's frame (no rig.initial_pose)
  ReferenceSummary reference;
};

struct RunResult {
  RunConfig config;  // as used (auto choices resolved to on/off)
  std::string input, input_kind;
  std::vector<FrameRecord> frames;
  Trajectory trajectory;  // T_world_body
  ChunkedCloud map;       // world frame, every LiDAR, voxel-filtered at map_voxel_m (on disk past map_memory_mb)
  RunStats stats;
  RunEvaluation evaluation;
  bool interrupted = false;
  std::vector<std::string> warnings;
};

struct RunOptions {
  const std::atomic<bool>* stop = nullptr;                         // set by SIGINT: stop after this sweep
  std::function<void(size_t done, size_t total)> progress;         // total 0 = unknown
  // false: result.evaluation is left empty, for the caller to run evaluate_run beside the writers
  // (write_run_outputs_evaluating).
  bool evaluate = true;
  // Where a spilled output map goes when config.map_spill_dir is "" (`wearmap run`: --out); empty:
  // the system's temp folder.
  std::filesystem::path spill_dir;
};

RunResult run_pipeline(Recording& recording, const RunConfig& config, const RunOptions& options = {});

// The process's peak resident memory so far (MiB).
double process_peak_rss_mb();

// The process's wall time since it started (s, from the kernel's start time in 10 ms ticks: the
// dynamic loader included) and its CPU time so far (user + system, all threads); NaN if unknown.
struct ProcessTimes {
  double wall_s = std::numeric_limits<double>::quiet_NaN();
  double cpu_s = std::numeric_limits<double>::quiet_NaN();
};
ProcessTimes process_times();

// Fills result.evaluation from the recording's ground truth / reference (done by run_pipeline unless
// options.evaluate is false).
void evaluate_run(RunResult& result, const Recording& recording);

}  // namespace wearmap
