// `wearmap simulate`: a backpack dataset (two VLP-16 + IMU walked through a floor) with ground truth.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <mutex>

#include "command.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/sim/simulator.hpp"

namespace {

struct Options {
  std::string out, site = "university-floor";
  double duration = 0.0, rate = 10.0, noise_scale = 1.0, speed = 1.2, imu_rate = 200.0, drift = 0.0;
  double range_sigma = 0.015, dropout = 0.02, orientation_sigma = 0.2;
  uint64_t seed = 1;
  int threads = 2;
  bool no_vertical = false, no_body = false, force = false;
};

wearmap::cli::Runner setup(CLI::App& sub) {
  auto o = std::make_shared<Options>();
  sub.footer(
      "Writes DIR/rig.yaml, lidar/0.pcd.. + times.txt, lidar2/ (inclined VLP-16), imu.csv, groundtruth.tum\n"
      "(T_world_body at each sweep start) and reference.yaml (exact distances of the site). Points are\n"
      "raw, skewed sweeps in the sensor frame (fields x y z intensity ring time); returns from the wearer\n"
      "(a 0.25 m cylinder around the body axis) are kept unless --no-body. Same --seed, same bytes.");
  sub.add_option("--out", o->out, "Output dataset folder (must not exist or be empty)")->required();
  sub.add_option("--site", o->site, "Built-in site (university-floor, lab-corridor) or a site .yaml file")
      ->capture_default_str();
  sub.add_option("--duration", o->duration, "Seconds to walk; 0 = one round of the route (~65 s default site); "
                                             "longer walks loop the route")
      ->capture_default_str();
  sub.add_option("--seed", o->seed, "Random seed of all noise")->capture_default_str();
  sub.add_option("--rate-hz", o->rate, "VLP-16 rotation rate: 5, 10 or 20 Hz")->capture_default_str();
  sub.add_flag("--no-vertical", o->no_vertical, "Leave out the inclined second lidar (lidar2/)");
  sub.add_flag("--no-body", o->no_body, "Do not return hits on the wearer's body");
  sub.add_option("--noise-scale", o->noise_scale, "Multiplies every noise sigma (0 = noise free)")
      ->capture_default_str();
  sub.add_option("--range-sigma", o->range_sigma, "Lidar range noise sigma (m)")->capture_default_str();
  sub.add_option("--dropout", o->dropout, "Probability a lidar return is lost")->capture_default_str();
  sub.add_option("--speed", o->speed, "Walking speed (m/s)")->capture_default_str();
  sub.add_option("--imu-rate-hz", o->imu_rate, "IMU sample rate (Hz)")->capture_default_str();
  sub.add_option("--imu-sigma-deg", o->orientation_sigma, "IMU roll/pitch/heading noise sigma (deg)")
      ->capture_default_str();
  sub.add_option("--heading-drift-deg-per-min", o->drift, "Linear IMU heading drift (deg/min)")
      ->capture_default_str();
  sub.add_option("--threads", o->threads, "Worker threads")->capture_default_str();
  sub.add_flag("--force", o->force, "Replace a non-empty --out folder");
  return [o] {
    using namespace wearmap;
    const sim::Site site = sim::site_from_arg(o->site);
    sim::SimConfig cfg;
    cfg.duration_s = o->duration;
    cfg.seed = o->seed;
    cfg.vertical = !o->no_vertical;
    cfg.noise_scale = o->noise_scale;
    cfg.walk.speed_mps = o->speed;
    cfg.lidar.rate_hz = o->rate;
    cfg.lidar.range_sigma_m = o->range_sigma;
    cfg.lidar.dropout = o->dropout;
    cfg.body.enabled = !o->no_body;
    cfg.imu.rate_hz = o->imu_rate;
    cfg.imu.orientation_sigma_deg = o->orientation_sigma;
    cfg.imu.heading_drift_deg_per_min = o->drift;
    cfg.num_threads = o->threads;
    if (!(o->range_sigma >= 0.0)) throw usage_error("--range-sigma", "must be >= 0");
    if (!(o->orientation_sigma >= 0.0)) throw usage_error("--imu-sigma-deg", "must be >= 0");
    const bool tty = cli::stderr_is_tty();
    std::mutex mu;
    auto progress = [&](size_t done, size_t total) {
      if (!tty || (done % 20 != 0 && done != total)) return;
      std::lock_guard<std::mutex> lock(mu);
      std::fprintf(stderr, "\rsimulate: %zu/%zu sweeps", done, total);
      if (done == total) std::fprintf(stderr, "\n");
    };
    const auto t0 = std::chrono::steady_clock::now();
    const sim::SimSummary s = sim::simulate_dataset(site, cfg, o->out, o->force, progress);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("simulated %s: %.1f s walk (%.1f m route), %zu sweeps x %d lidars, %zu points, seed %llu -> %s (%.1f s)\n",
                site.name.c_str(), s.duration_s, s.route_length_m, s.sweeps, cfg.vertical ? 2 : 1, s.points,
                static_cast<unsigned long long>(cfg.seed), o->out.c_str(), secs);
    return 0;
  };
}

const bool registered = wearmap::cli::register_command(
    {"simulate", "Simulate a backpack dataset (2x VLP-16 + IMU walking a site) with ground truth", setup});

}  // namespace
