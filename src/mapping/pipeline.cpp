// The loop of `wearmap run`: read -> prepare -> odometry -> evaluate -> merge into the output map.
#include "wearmap/mapping/pipeline.hpp"

#include <pthread.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <optional>
#include <sstream>
#include <thread>

#include "pipeline_queue.hpp"
#include "run_stages.hpp"
#include "wearmap/core/atomic_file.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/mapping/health.hpp"
#include "wearmap/mapping/imu_track.hpp"
#include "wearmap/mapping/odometry.hpp"
#include "wearmap/mapping/sweep_prep.hpp"
#include "wearmap/core/pose.hpp"

namespace wearmap {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Names the calling thread (shown by top -H, perf, gdb): "wearmap-read" etc.
void name_thread(const char* name) { pthread_setname_np(pthread_self(), name); }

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

// The trajectory and the frames' poses; the map is moved as it is made (take_map).
void apply_anchor(RunResult& r, const Eigen::Isometry3d& C) {
  std::vector<StampedPose> poses = r.trajectory.poses();
  for (auto& p : poses) p.T = C * p.T;
  r.trajectory = Trajectory(std::move(poses));
  for (auto& f : r.frames)
    if (f.has_pose) f.T_world_body = C * f.T_world_body;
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

// The folder a spilled output map goes to: map_spill_dir, else the caller's (--out), else the
// system's temp folder. Tried at the start: a walk must not fail at its end for want of it.
std::filesystem::path spill_dir(const RunConfig& c, const RunOptions& o) {
  const std::filesystem::path d = !c.map_spill_dir.empty() ? std::filesystem::path(c.map_spill_dir)
                                  : !o.spill_dir.empty()   ? o.spill_dir
                                                           : std::filesystem::temp_directory_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(d, ec)) throw usage_error("map_spill_dir", "'" + d.string() + "' is not a folder");
  ::close(open_unnamed_file(d));
  return d;
}

}  // namespace

double process_peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux: kilobytes
}

ProcessTimes process_times() {
  ProcessTimes p;
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) == 0)
    p.cpu_s = double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  // /proc/self/stat: field 22 is the start time in clock ticks after boot. The fields are counted
  // from after the command name (field 2), which is in parentheses and may hold spaces.
  std::string stat;
  try {
    stat = read_file("/proc/self/stat");
  } catch (const Error&) {
    return p;  // no /proc: wall time unknown
  }
  const size_t close = stat.rfind(')');
  timespec now{};
  const long tick = sysconf(_SC_CLK_TCK);
  if (close == std::string::npos || tick <= 0 || clock_gettime(CLOCK_BOOTTIME, &now) != 0) return p;
  std::istringstream in(stat.substr(close + 1));
  std::string field;
  for (int k = 3; k < 22; ++k) in >> field;
  unsigned long long start = 0;
  if (in >> start) p.wall_s = double(now.tv_sec) + 1e-9 * double(now.tv_nsec) - double(start) / double(tick);
  return p;
}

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
  std::optional<ImuTrack> imu_track;  // built once the reader has started (before the stages' joiner: outlives them)
  const double rate0 = !rec.rig.lidars.empty() && rec.rig.lidars[0].rate_hz > 0 ? rec.rig.lidars[0].rate_hz : 10.0;

  // Stages (run_stages.hpp): reading + preparing ahead -> odometry (this thread) -> evaluation +
  // placing the sweeps in the world -> merging them into the output map. With num_threads >= 2 all
  // but the odometry run on their own threads, linked by bounded queues; every stage handles the
  // sweeps in order, so the results are the serial ones.
  const bool threaded = c.num_threads >= 2;
  SweepReader reader(rec, c);
  std::optional<Odometry> odometry;
  std::optional<RunBackend> backend;
  detail::BoundedQueue<PreparedSweep> read_queue(2);
  // The odometry's items go to the evaluation thread, which also places the sweeps (RunBackend);
  // its map batches go to the map thread (2 a sweep with two LiDARs).
  detail::BoundedQueue<BackendItem> eval_queue(3);
  detail::BoundedQueue<MapBatch> map_queue(6);
  std::exception_ptr reader_error, eval_error, map_error;
  std::thread reader_thread, eval_thread, map_thread;
  struct Joiner {  // on every exit path: unblock and join the stage threads
    detail::BoundedQueue<PreparedSweep>& rq;
    detail::BoundedQueue<BackendItem>& eq;
    detail::BoundedQueue<MapBatch>& mq;
    std::thread &rt, &et, &mt;
    void join() {
      eq.close();  // the evaluation thread drains its queue, then closes the map queue
      if (et.joinable()) et.join();
      mq.close();
      if (mt.joinable()) mt.join();
      rq.close();  // an interrupted run leaves the reader blocked on a full queue
      if (rt.joinable()) rt.join();
    }
    ~Joiner() { join(); }
  } joiner{read_queue, eval_queue, map_queue, reader_thread, eval_thread, map_thread};
  if (threaded)
    reader_thread = std::thread([&] {
      name_thread("wearmap-read");
      try {
        PreparedSweep s;
        while (reader.next(s))
          if (!read_queue.push(std::move(s))) break;
      } catch (...) {
        reader_error = std::current_exception();
      }
      read_queue.close();
    });
  // The IMU track (its orientation filter runs over every sample) is built while the first sweeps
  // are read.
  const ImuTrack& imu =
      imu_track.emplace(use_imu ? rec.imu : std::vector<ImuSample>{}, T_body_imu, c.imu_fusion_time_constant_s);
  auto next_sweep = [&](PreparedSweep& s) {
    if (!threaded) return reader.next(s);
    std::optional<PreparedSweep> o = read_queue.pop();
    if (!o) {
      if (reader_error) std::rethrow_exception(reader_error);
      return false;
    }
    s = std::move(*o);
    return true;
  };
  auto rethrow_stage_errors = [&] {  // the map's first: its end stops the evaluation thread too
    if (map_error) std::rethrow_exception(map_error);
    if (eval_error) std::rethrow_exception(eval_error);
  };
  auto to_backend = [&](BackendItem item) {
    if (!threaded) return backend->process(item);
    if (eval_queue.push(std::move(item))) return;
    rethrow_stage_errors();
    throw Error(rec.source.string(), "the evaluation / map stage stopped");
  };
  // The stage threads take their items in order. On an error a thread closes its input queue, so
  // the push into it fails (the odometry's, or the evaluation thread's into the map queue) and
  // the error is rethrown in the odometry's thread.
  auto start_stages = [&](RunBackend* b) {
    eval_thread = std::thread([&, b] {
      name_thread("wearmap-eval");
      try {
        std::vector<MapBatch> batches;
        while (std::optional<BackendItem> item = eval_queue.pop()) {
          b->evaluate(*item);
          b->place(*item, batches);
          for (MapBatch& m : batches)
            if (!map_queue.push(std::move(m))) throw Error(rec.source.string(), "the map stage stopped");
          batches.clear();
        }
      } catch (...) {
        eval_error = std::current_exception();
      }
      eval_queue.close();
      map_queue.close();  // the map thread merges what is queued, then ends
    });
    map_thread = std::thread([&, b] {
      name_thread("wearmap-map");
      try {
        while (std::optional<MapBatch> m = map_queue.pop()) b->insert(*m);
      } catch (...) {
        map_error = std::current_exception();
      }
      map_queue.close();
    });
  };

  bool use_deskew = false;
  const auto wall0 = Clock::now();
  const size_t total = rec.lidars[0]->size_hint();
  double t_first = 0.0, t_last = 0.0, t_sweep0 = 0.0;
  PreparedSweep sweep;
  for (size_t k = 0;; ++k) {
    if (options.stop && options.stop->load()) {
      r.interrupted = true;
      break;
    }
    if (!next_sweep(sweep)) break;
    FrameRecord fr;
    fr.index = k;
    fr.read_ms = sweep.read_ms;
    if (k == 0) t_first = sweep.t_sweep;
    t_last = sweep.t_sweep;
    ++r.stats.sweeps;
    r.stats.secondary_sweeps += sweep.secondaries.size();
    if (!odometry) {  // first sweep: resolve deskew = auto, set up the parts
      if (c.deskew == "on" && !sweep.has_time)
        throw usage_error("deskew", "'on' but the sweeps carry no per-point time (" + sweep.source + ")");
      use_deskew = c.deskew == "on" || (c.deskew == "auto" && sweep.has_time);
      c.deskew = use_deskew ? "on" : "off";
      OdometrySetup setup;
      setup.config = c;
      // Threaded, the stages already keep the cores busy: the registration runs serially (same
      // results: its reductions are chunked the same way for any thread count). A TBB arena of 2
      // beside them spent ~3.5% of the run's CPU spinning in libtbb and sched_yield (perf, 65 s walk).
      if (threaded) setup.config.num_threads = 1;
      setup.retry_threads = c.num_threads;
      setup.use_imu = use_imu;
      setup.use_deskew = use_deskew;
      setup.imu = &imu;
      setup.T_world_body0 = rec.rig.initial_pose.value_or(Eigen::Isometry3d::Identity());
      if (rec.rig.imu) {
        setup.imu_roll_pitch_stddev_rad = rec.rig.imu->roll_pitch_stddev_deg * M_PI / 180.0;
        setup.imu_heading_stddev_rad = rec.rig.imu->heading_stddev_deg * M_PI / 180.0;
      }
      odometry.emplace(setup);
      t_sweep0 = sweep.t_sweep;
      // Beside the registration the back end is one thread; alone it may use them all.
      backend.emplace(c, use_deskew, threaded ? 1 : c.num_threads, use_imu ? &imu : nullptr);
      if (c.map_memory_mb > 0) backend->set_map_spill(spill_dir(c, options), static_cast<size_t>(c.map_memory_mb * 1048576.0));
      if (threaded) start_stages(&*backend);
    }
    const double t_ref = sweep.t_ref;
    fr.t = t_ref;
    BackendItem item;
    item.frame = r.frames.size();
    item.index = static_cast<uint32_t>(k);
    item.t_sweep = sweep.t_sweep;
    item.duration = sweep.duration;
    item.t_ref = t_ref;
    item.secondaries = std::move(sweep.secondaries);
    const PointCloud& body = sweep.body;
    if (body.size() < static_cast<size_t>(c.min_points) || (!r.trajectory.empty() && t_ref <= r.trajectory.end_time())) {
      fr.flags = "skipped";
      ++r.stats.skipped;
      r.warnings.push_back("sweep " + std::to_string(k) + " (" + sweep.source + "): " + std::to_string(body.size()) +
                           " points after filtering, skipped");
      r.frames.push_back(fr);
      to_backend(std::move(item));
      continue;
    }
    const double cpu0 = thread_cpu_s();
    OdometryFrame f = odometry->process(t_ref, sweep.t_sweep, std::move(sweep.body));  // body: not used below
    r.stats.registration_cpu_s += thread_cpu_s() - cpu0;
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
    if (!f.added_to_map) ++r.stats.fallback;
    r.trajectory.push_back(t_ref, f.T_world_body);
    r.frames.push_back(fr);
    item.registered = true;
    item.odometry = std::move(f);
    to_backend(std::move(item));
    if (options.progress) options.progress(k + 1, total);
  }
  if (!backend) throw Error(rec.source.string(), "no sweep could be read");
  joiner.join();
  rethrow_stage_errors();
  backend->fill(r.frames);
  // Secondary sweeps up to the end of the last primary sweep (the last pose is extrapolated 0.1 s).
  const auto tm = Clock::now();
  std::vector<PreparedSecondary> last;
  if (!r.interrupted && !r.trajectory.empty()) last = reader.remaining(r.trajectory.end_time());
  r.stats.secondary_sweeps += last.size();
  backend->finish(std::move(last));
  r.stats.secondary_skipped = backend->secondary_dropped();
  r.stats.output_map_memory_mb = backend->map_memory_bytes() / 1048576.0;
  r.stats.map_spills = backend->map_spills();
  r.stats.map_spilled_mb = backend->map_spilled_bytes() / 1048576.0;
  r.stats.eval_memory_mb = backend->evaluation_memory_bytes() / 1048576.0;
  // The voxel map is freed as the cloud is made (they are not both kept), already moved by the
  // anchor correction (the map is the run's largest object: no second pass over it).
  std::optional<Eigen::Isometry3d> anchor;
  if (rec.rig.initial_pose) anchor = anchor_correction(r.trajectory, *rec.rig.initial_pose, t_sweep0, use_imu ? &imu : nullptr);
  r.map = backend->take_map(c.num_threads, anchor ? &*anchor : nullptr);
  if (anchor) apply_anchor(r, *anchor);
  r.stats.map_s = ms_since(tm) / 1000.0;
  r.stats.wall_s = ms_since(wall0) / 1000.0;
  for (const auto& f : r.frames) {
    r.stats.registration_s += f.ms / 1000.0;
    r.stats.eval_s += f.eval_ms / 1000.0;
    r.stats.read_s += f.read_ms / 1000.0;
    r.stats.map_s += f.map_ms / 1000.0;
  }
  r.stats.recording_s = r.stats.sweeps ? (t_last - t_first) + 1.0 / rate0 : 0.0;
  r.stats.realtime_factor = r.stats.wall_s > 0 ? r.stats.recording_s / r.stats.wall_s : 0.0;
  r.stats.map_points = r.map.size();
  r.stats.ndt_voxels = odometry->map_voxels();
  r.stats.ndt_memory_mb = odometry->map_memory_bytes() / 1048576.0;
  if (r.stats.skipped) r.warnings.push_back(std::to_string(r.stats.skipped) + " sweeps skipped (too few points)");
  if (r.stats.fallback)
    r.warnings.push_back(std::to_string(r.stats.fallback) + " sweeps used the IMU + motion-model pose (not mapped)");
  summarize(r);
  if (options.evaluate) evaluate_run(r, rec);
  r.stats.peak_rss_mb = process_peak_rss_mb();
  return r;
}

}  // namespace wearmap
