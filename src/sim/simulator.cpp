#include "wearmap/sim/simulator.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <atomic>
#include <cmath>

#include "wearmap/core/error.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/core/trajectory.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/tum.hpp"
#include "wearmap/sim/raycast.hpp"

namespace wearmap::sim {
namespace fs = std::filesystem;

Eigen::Isometry3d SimConfig::default_T_body_lidar1() {
  return pose_from_xyz_rpy_deg({0.0, 0.0, 0.45}, {0.0, 0.0, 0.0});
}
Eigen::Isometry3d SimConfig::default_T_body_lidar2() {
  return pose_from_xyz_rpy_deg({-0.35, 0.0, 0.2}, {0.0, 60.0, 0.0});
}
Eigen::Isometry3d SimConfig::default_T_body_imu() {
  return pose_from_xyz_rpy_deg({-0.15, 0.0, 0.1}, {0.0, 0.0, 0.0});
}

Walk make_walk(const Site& site, const SimConfig& config) { return Walk(site.route, site.floor_z, config.walk); }

size_t sweep_count(const SimConfig& config, const Walk& walk) {
  const double d = config.duration_s > 0.0 ? config.duration_s : walk.loop_duration_s();
  return static_cast<size_t>(std::floor(d * config.lidar.rate_hz + 1e-9));
}

Rig make_rig(const SimConfig& config, const Walk& walk) {
  Rig rig;
  rig.body_frame = "backpack";
  LidarConfig l1;
  l1.name = "horizontal";
  l1.dir = "lidar";
  l1.rate_hz = config.lidar.rate_hz;
  l1.T_body_sensor = config.T_body_lidar1;
  rig.lidars.push_back(l1);
  if (config.vertical) {
    LidarConfig l2 = l1;
    l2.name = "vertical";
    l2.dir = "lidar2";
    l2.T_body_sensor = config.T_body_lidar2;
    rig.lidars.push_back(l2);
  }
  ImuConfig imu;
  imu.T_body_sensor = config.T_body_imu;
  imu.roll_pitch_stddev_deg = config.imu.orientation_sigma_deg * config.noise_scale;
  imu.heading_stddev_deg = config.imu.orientation_sigma_deg * config.noise_scale;
  rig.imu = imu;
  rig.initial_pose = walk.T_world_body(sweep_start_time(0, config.lidar.rate_hz));
  return rig;
}

namespace {

void check_config(const SimConfig& c) {
  if (!(c.duration_s >= 0.0 && c.duration_s <= 3600.0)) throw usage_error("--duration", "must be in [0, 3600] s");
  const double r = c.lidar.rate_hz;
  if (!(r == 5.0 || r == 10.0 || r == 20.0)) throw usage_error("--rate-hz", "VLP-16 rotates at 5, 10 or 20 Hz");
  if (!(c.noise_scale >= 0.0 && c.noise_scale <= 100.0)) throw usage_error("--noise-scale", "must be in [0, 100]");
  if (c.num_threads < 1) throw usage_error("--threads", "must be >= 1");
  if (!(c.lidar.dropout >= 0.0 && c.lidar.dropout < 1.0)) throw usage_error("dropout", "must be in [0, 1)");
}

// Removes the temporary folder unless released.
struct TempDir {
  fs::path path;
  bool keep = false;
  ~TempDir() {
    std::error_code ec;
    if (!keep) fs::remove_all(path, ec);
  }
};

}  // namespace

SimSummary simulate_dataset(const Site& site, const SimConfig& cfg_in, const fs::path& out_dir, bool force,
                            const std::function<void(size_t, size_t)>& progress) {
  check_config(cfg_in);
  validate_site(site, site.name);
  SimConfig cfg = cfg_in;
  cfg.lidar.range_sigma_m *= cfg.noise_scale;
  cfg.imu.orientation_sigma_deg *= cfg.noise_scale;
  cfg.imu.gyro_sigma_rad_s *= cfg.noise_scale;
  cfg.imu.accel_sigma_m_s2 *= cfg.noise_scale;
  cfg.body.floor_z = site.floor_z;

  std::error_code ec;
  if (fs::exists(out_dir, ec) && !force) {
    if (!fs::is_directory(out_dir)) throw Error(out_dir.string(), "exists and is not a directory");
    if (!fs::is_empty(out_dir)) throw Error(out_dir.string(), "output folder exists and is not empty (use --force)");
  }
  const fs::path target = fs::absolute(out_dir);
  TempDir tmp{target.parent_path() / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()))};
  fs::remove_all(tmp.path, ec);
  if (!fs::create_directories(tmp.path / "lidar", ec) || ec)
    throw Error(tmp.path.string(), "cannot create the output folder: " + ec.message());
  if (cfg.vertical) fs::create_directories(tmp.path / "lidar2");

  const Walk walk = make_walk(site, cfg);
  const RayCaster caster(site.boxes);
  const size_t n = sweep_count(cfg, walk);
  if (n < 2) throw usage_error("--duration", "too short: needs at least two sweeps");
  const int n_lidars = cfg.vertical ? 2 : 1;
  const Eigen::Isometry3d T_bl[2] = {cfg.T_body_lidar1, cfg.T_body_lidar2};
  std::vector<size_t> counts(n * n_lidars, 0);
  std::atomic<size_t> done{0};

  tbb::task_arena arena(cfg.num_threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n * n_lidars, 1), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t job = r.begin(); job != r.end(); ++job) {
        const size_t k = job / n_lidars;
        const int l = static_cast<int>(job % n_lidars);
        const PointCloud sweep = simulate_sweep(caster, site.boxes, walk, T_bl[l], cfg.lidar, cfg.body, k, cfg.seed,
                                                static_cast<uint64_t>(l + 1), cfg.azimuth_stride);
        counts[job] = sweep.size();
        write_cloud(tmp.path / (l == 0 ? "lidar" : "lidar2") / (std::to_string(k) + ".pcd"), sweep);
        const size_t d = ++done;
        if (progress) progress(d, n * n_lidars);
      }
    });
  });

  std::vector<double> times(n);
  for (size_t k = 0; k < n; ++k) times[k] = sweep_start_time(k, cfg.lidar.rate_hz);
  write_times(tmp.path / "lidar" / "times.txt", times);
  if (cfg.vertical) write_times(tmp.path / "lidar2" / "times.txt", times);
  const double t_end = sweep_start_time(n, cfg.lidar.rate_hz);
  // The ground truth at 100 Hz, a motion-capture rate, over [first sweep start, last sweep end]: the
  // evaluation interpolates it at the estimate's times (mid-sweep). Once per sweep start it was
  // interpolated halfway between samples, which misses the walk's sway and bob within 0.1 s (up to
  // ~0.25 deg, test ImuAidedPose): that, not the estimate, was most of the ATE rotation column.
  constexpr double kTruthRateHz = 100.0;
  Trajectory truth;
  const auto n_truth = static_cast<size_t>(std::floor((t_end - times.front()) * kTruthRateHz + 1e-9));
  for (size_t j = 0; j <= n_truth; ++j) {
    const double t = times.front() + static_cast<double>(j) / kTruthRateHz;
    truth.push_back(t, walk.T_world_body(t));
  }
  write_tum(tmp.path / "groundtruth.tum", truth);
  write_imu_csv(tmp.path / "imu.csv", simulate_imu(walk, cfg.T_body_imu, cfg.imu, times.front(), t_end, cfg.seed));
  write_rig(tmp.path / "rig.yaml", make_rig(cfg_in, walk));
  if (!site.references.empty()) write_reference(tmp.path / "reference.yaml", site.references);

  if (fs::exists(target, ec)) fs::remove_all(target, ec);
  if (ec) throw Error(target.string(), "cannot replace the output folder: " + ec.message());
  fs::rename(tmp.path, target, ec);
  if (ec) throw Error(target.string(), "cannot move the finished dataset into place: " + ec.message());
  tmp.keep = true;

  SimSummary s;
  s.sweeps = n;
  for (size_t c : counts) s.points += c;
  s.duration_s = t_end - times.front();
  s.route_length_m = walk.route_length_m();
  return s;
}

}  // namespace wearmap::sim
