// The loop of `wearmap run`: read -> prepare -> odometry -> evaluate -> merge into the output map.
#include "wearmap/mapping/pipeline.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "map_builder.hpp"
#include "sweep_eval.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/mapping/health.hpp"
#include "wearmap/mapping/imu_track.hpp"
#include "wearmap/mapping/odometry.hpp"
#include "wearmap/mapping/sweep_prep.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/preprocess/filters.hpp"

namespace wearmap {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux: kilobytes
}

SweepPrepSettings prep_settings(const RunConfig& c) {
  SweepPrepSettings s;
  s.min_range_m = c.min_range_m;
  s.max_range_m = c.max_range_m;
  s.body_box = Eigen::AlignedBox3d(Eigen::Vector3d(c.body_box_min_m[0], c.body_box_min_m[1], c.body_box_min_m[2]),
                                   Eigen::Vector3d(c.body_box_max_m[0], c.body_box_max_m[1], c.body_box_max_m[2]));
  return s;
}

double sweep_duration(const PointCloud& c, double rate_hz) {
  if (c.has_time() && !c.empty()) {
    const double d = *std::max_element(c.time.begin(), c.time.end());
    if (d > 0.0) return d;
  }
  return rate_hz > 0.0 ? 1.0 / rate_hz : 0.1;
}

// rig.initial_pose is T_world_body at the first sweep's START, but poses are stamped mid-sweep and
// the first sweep (not deskewed: no motion known yet) anchors the map as if taken at its middle.
// The frame the run was estimated in is therefore off by the body's motion over the first half
// sweep (~7 cm at walking speed). Once the second pose is known that motion is estimated
// (constant velocity over the first segment; rotation from the IMU when used) and the whole run is
// moved by C = T0 * D * T0^-1, so the first mid-sweep pose becomes T0 * D.
Eigen::Isometry3d anchor_correction(const Trajectory& traj, const Eigen::Isometry3d& T0, double t_sweep0,
                                    const ImuTrack* imu) {
  if (traj.size() < 2) return Eigen::Isometry3d::Identity();
  const double half = traj[0].t - t_sweep0, dt = traj[1].t - traj[0].t;
  if (half <= 0.0 || dt <= 0.0) return Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d V = traj[0].T.inverse() * traj[1].T;
  Eigen::Isometry3d D = se3_exp(se3_log(V) * (half / dt));  // T_start_mid of the first sweep
  if (imu && !imu->empty()) D.linear() = imu->delta(t_sweep0, traj[0].t);
  return T0 * D * T0.inverse();
}

void apply_anchor(RunResult& r, const Eigen::Isometry3d& C) {
  std::vector<StampedPose> poses = r.trajectory.poses();
  for (auto& p : poses) p.T = C * p.T;
  r.trajectory = Trajectory(std::move(poses));
  for (auto& f : r.frames)
    if (f.has_pose) f.T_world_body = C * f.T_world_body;
  r.map = transformed(r.map, C);
}

void summarize(RunResult& r) {
  RunStats& s = r.stats;
  double sum = 0, sum_prev = 0, sum_in = 0, sum_fit = 0;
  size_t n = 0, n_prev = 0;
  s.min_rmse_m = s.min_rmse_prev_m = 0.0;
  for (const auto& f : r.frames) {
    if (!std::isnan(f.rmse_m)) {
      s.min_rmse_m = n == 0 ? f.rmse_m : std::min(s.min_rmse_m, f.rmse_m);
      sum += f.rmse_m;
      sum_in += f.inlier_rmse_m;
      sum_fit += f.fitness;
      ++n;
    }
    if (!std::isnan(f.rmse_prev_m)) {
      s.min_rmse_prev_m = n_prev == 0 ? f.rmse_prev_m : std::min(s.min_rmse_prev_m, f.rmse_prev_m);
      sum_prev += f.rmse_prev_m;
      ++n_prev;
    }
  }
  if (n) s.avg_rmse_m = sum / n, s.avg_inlier_rmse_m = sum_in / n, s.avg_fitness = sum_fit / n;
  if (n_prev) s.avg_rmse_prev_m = sum_prev / n_prev;
}

}  // namespace

RunResult run_pipeline(Recording& rec, const RunConfig& config_in, const RunOptions& options) {
  validate(config_in);
  if (rec.lidars.empty()) throw Error(rec.source.string(), "the recording has no LiDAR sweeps");
  RunResult r;
  r.config = config_in;
  RunConfig& c = r.config;
  r.input = rec.source.string();
  r.input_kind = rec.kind;
  if (c.imu == "on" && rec.imu.empty()) throw usage_error("imu", "'on' but the recording has no IMU data");
  const bool use_imu = c.imu == "on" || (c.imu == "auto" && !rec.imu.empty());
  c.imu = use_imu ? "on" : "off";
  const Eigen::Isometry3d T_body_imu = rec.rig.imu ? rec.rig.imu->T_body_sensor : Eigen::Isometry3d::Identity();
  const ImuTrack imu(use_imu ? rec.imu : std::vector<ImuSample>{}, T_body_imu);
  const std::vector<LidarConfig>& lidars = rec.rig.lidars;
  auto lidar_config = [&](size_t i) { return i < lidars.size() ? lidars[i] : LidarConfig{}; };
  const SweepPrepSettings prep = prep_settings(c);

  std::optional<Odometry> odometry;
  std::optional<SweepEvaluator> evaluator;
  std::optional<MapBuilder> builder;
  std::vector<uint32_t> pose_sweep;  // sweep index of each trajectory pose
  bool use_deskew = false;
  // Secondary LiDARs: one sweep read ahead each, queued once the trajectory has reached it.
  std::vector<std::optional<Sweep>> ahead(rec.lidars.size());
  std::vector<bool> ended(rec.lidars.size(), false);

  const auto wall0 = Clock::now();
  const size_t total = rec.lidars[0]->size_hint();
  double t_first = 0.0, t_last = 0.0, t_sweep0 = 0.0;
  Sweep sweep;
  for (size_t k = 0;; ++k) {
    if (options.stop && options.stop->load()) {
      r.interrupted = true;
      break;
    }
    if (c.max_sweeps > 0 && k >= static_cast<size_t>(c.max_sweeps)) break;
    const auto tr = Clock::now();
    if (!rec.lidars[0]->next(sweep)) break;
    FrameRecord fr;
    fr.index = k;
    const PointCloud body = prepare_sweep(sweep.cloud, lidar_config(0).T_body_sensor, prep);
    fr.read_ms = ms_since(tr);
    if (k == 0) t_first = sweep.t;
    t_last = sweep.t;
    ++r.stats.sweeps;
    if (!odometry) {  // first sweep: resolve deskew = auto, set up the parts
      if (c.deskew == "on" && !sweep.cloud.has_time())
        throw usage_error("deskew", "'on' but the sweeps carry no per-point time (" + sweep.source + ")");
      use_deskew = c.deskew == "on" || (c.deskew == "auto" && sweep.cloud.has_time());
      c.deskew = use_deskew ? "on" : "off";
      OdometrySetup setup;
      setup.config = c;
      setup.use_imu = use_imu;
      setup.use_deskew = use_deskew;
      setup.imu = &imu;
      setup.T_world_body0 = rec.rig.initial_pose.value_or(Eigen::Isometry3d::Identity());
      if (rec.rig.imu) {
        setup.imu_roll_pitch_stddev_rad = rec.rig.imu->roll_pitch_stddev_deg * M_PI / 180.0;
        setup.imu_heading_stddev_rad = rec.rig.imu->heading_stddev_deg * M_PI / 180.0;
      }
      odometry.emplace(setup);
      t_sweep0 = sweep.t;
      evaluator.emplace(c);
      builder.emplace(c.map_voxel_m, use_deskew);
    }
    const double duration = sweep_duration(sweep.cloud, lidar_config(0).rate_hz);
    // The pose of a sweep is at its middle (deskewing references the middle; without deskewing the
    // registered pose is the sweep's average one anyway).
    const double t_ref = sweep.t + (sweep.cloud.has_time() ? 0.5 * duration : 0.0);
    fr.t = t_ref;
    if (body.size() < static_cast<size_t>(c.min_points) || (!r.trajectory.empty() && t_ref <= r.trajectory.end_time())) {
      fr.flags = "skipped";
      ++r.stats.skipped;
      r.warnings.push_back("sweep " + std::to_string(k) + " (" + sweep.source + "): " + std::to_string(body.size()) +
                           " points after filtering, skipped");
      r.frames.push_back(fr);
      continue;
    }
    OdometryFrame f = odometry->process(t_ref, sweep.t, body);
    fr.has_pose = true;
    fr.T_world_body = f.T_world_body;
    fr.ms = f.ms;
    fr.iterations = f.reg.iterations;
    fr.converged = f.first || f.reg.converged;
    fr.score = f.reg.score_per_point;
    fr.min_eigenvalue = f.reg.min_eigenvalue;
    fr.condition_number = f.reg.condition_number;
    fr.points = f.points_body.size();
    fr.flags = join_flags(f.flags);
    if (!f.flags.empty()) ++r.stats.flagged;
    if (std::find(f.flags.begin(), f.flags.end(), "recovered") != f.flags.end()) ++r.stats.recovered;
    ++r.stats.registered;
    if (c.evaluate) {
      const auto te = Clock::now();
      evaluator->evaluate(f, fr);
      fr.eval_ms = ms_since(te);
    }
    const auto tm = Clock::now();
    r.trajectory.push_back(t_ref, f.T_world_body);
    pose_sweep.push_back(static_cast<uint32_t>(k));
    if (f.added_to_map) {
      builder->add_registered(f.deskewed_body, f.T_world_body, sweep.t, static_cast<uint32_t>(k));
    } else {
      ++r.stats.fallback;
      builder->reject_interval(sweep.t, sweep.t + duration);
    }
    for (size_t l = 1; l < rec.lidars.size(); ++l) {
      while (!ended[l]) {
        if (!ahead[l]) {
          const auto t2 = Clock::now();
          Sweep s2;
          if (!rec.lidars[l]->next(s2)) { ended[l] = true; break; }
          ahead[l] = std::move(s2);
          fr.read_ms += ms_since(t2);
        }
        if (ahead[l]->t > t_ref) break;
        const auto t2 = Clock::now();
        PointCloud b2 = prepare_sweep(ahead[l]->cloud, lidar_config(l).T_body_sensor, prep);
        fr.read_ms += ms_since(t2);
        builder->queue_secondary(std::move(b2), ahead[l]->t, sweep_duration(ahead[l]->cloud, lidar_config(l).rate_hz));
        ++r.stats.secondary_sweeps;
        ahead[l].reset();
      }
    }
    builder->flush(r.trajectory, pose_sweep, false);
    fr.map_ms = ms_since(tm);
    r.frames.push_back(fr);
    if (options.progress) options.progress(k + 1, total);
  }
  if (!builder) throw Error(rec.source.string(), "no sweep could be read");
  // Secondary sweeps up to the end of the last primary sweep (the last pose is extrapolated 0.1 s).
  const auto tm = Clock::now();
  for (size_t l = 1; l < rec.lidars.size() && !r.interrupted; ++l) {
    while (!ended[l]) {
      if (!ahead[l]) {
        Sweep s2;
        if (!rec.lidars[l]->next(s2)) break;
        ahead[l] = std::move(s2);
      }
      if (r.trajectory.empty() || ahead[l]->t > r.trajectory.end_time()) break;
      builder->queue_secondary(prepare_sweep(ahead[l]->cloud, lidar_config(l).T_body_sensor, prep), ahead[l]->t,
                               sweep_duration(ahead[l]->cloud, lidar_config(l).rate_hz));
      ++r.stats.secondary_sweeps;
      ahead[l].reset();
    }
  }
  builder->flush(r.trajectory, pose_sweep, true);
  r.stats.secondary_skipped = builder->secondary_dropped();
  r.map = builder->map().cloud();
  if (rec.rig.initial_pose)
    apply_anchor(r, anchor_correction(r.trajectory, *rec.rig.initial_pose, t_sweep0, use_imu ? &imu : nullptr));
  r.stats.map_s = ms_since(tm) / 1000.0;
  r.stats.wall_s = ms_since(wall0) / 1000.0;
  for (const auto& f : r.frames) {
    r.stats.registration_s += f.ms / 1000.0;
    r.stats.eval_s += f.eval_ms / 1000.0;
    r.stats.read_s += f.read_ms / 1000.0;
    r.stats.map_s += f.map_ms / 1000.0;
  }
  const double rate = lidar_config(0).rate_hz > 0 ? lidar_config(0).rate_hz : 10.0;
  r.stats.recording_s = r.stats.sweeps ? (t_last - t_first) + 1.0 / rate : 0.0;
  r.stats.realtime_factor = r.stats.wall_s > 0 ? r.stats.recording_s / r.stats.wall_s : 0.0;
  r.stats.map_points = r.map.size();
  r.stats.ndt_voxels = odometry->map_voxels();
  r.stats.ndt_memory_mb = odometry->map_memory_bytes() / 1048576.0;
  r.stats.output_map_memory_mb = builder->map().memory_bytes() / 1048576.0;
  if (r.stats.skipped) r.warnings.push_back(std::to_string(r.stats.skipped) + " sweeps skipped (too few points)");
  if (r.stats.fallback)
    r.warnings.push_back(std::to_string(r.stats.fallback) + " sweeps used the IMU + motion-model pose (not mapped)");
  summarize(r);
  evaluate_run(r, rec);
  r.stats.peak_rss_mb = peak_rss_mb();
  return r;
}

}  // namespace wearmap
