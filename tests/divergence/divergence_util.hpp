#pragma once
// Helpers of the divergence-injection tests (issue 7): short simulated walks, one sweep replaced by
// something bad, the pipeline run in-process, and the map judged against the simulator's truth.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/mapping/outputs.hpp"
#include "wearmap/mapping/pipeline.hpp"
#include "wearmap/sim/simulator.hpp"

namespace divtest {

namespace fs = std::filesystem;

inline fs::path temp_root() {
  static const fs::path root = [] {
    fs::path p = fs::temp_directory_path() / ("wearmap_divergence_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return root;
}

// A simulated walk (horizontal LiDAR only unless `vertical`: registration uses only that one).
inline fs::path simulate(const std::string& name, const wearmap::sim::Site& site, double duration_s,
                         bool vertical = false, double turn_smoothing_s = 0.25, uint64_t seed = 3) {
  wearmap::sim::SimConfig c;
  c.duration_s = duration_s;
  c.seed = seed;
  c.vertical = vertical;
  c.walk.turn_smoothing_s = turn_smoothing_s;
  const fs::path out = temp_root() / name;
  wearmap::sim::simulate_dataset(site, c, out, true);
  return out;
}

// A copy of a dataset whose lidar/ sweep `index` is replaced by `cloud`.
inline fs::path with_sweep(const fs::path& dataset, const std::string& name, size_t index,
                           const wearmap::PointCloud& cloud) {
  const fs::path out = temp_root() / name;
  fs::remove_all(out);
  fs::copy(dataset, out, fs::copy_options::recursive);
  write_cloud(out / "lidar" / (std::to_string(index) + ".pcd"), cloud);
  return out;
}

inline wearmap::PointCloud read_sweep(const fs::path& dataset, size_t index) {
  return wearmap::read_cloud(dataset / "lidar" / (std::to_string(index) + ".pcd"));
}

inline wearmap::RunResult run(const fs::path& dataset, wearmap::RunConfig config = {}) {
  config.evaluate = false;  // per-sweep RMSE is not judged here; ATE and references are
  wearmap::Recording rec = wearmap::open_recording(dataset);
  return wearmap::run_pipeline(rec, config);
}

inline bool has_flag(const wearmap::FrameRecord& f, const std::string& flag) {
  size_t p = 0;
  const std::string& s = f.flags;
  while (p <= s.size()) {
    const size_t q = std::min(s.find('|', p), s.size());
    if (s.compare(p, q - p, flag) == 0) return true;
    p = q + 1;
  }
  return false;
}

inline std::vector<size_t> frames_with(const wearmap::RunResult& r, const std::string& flag) {
  std::vector<size_t> out;
  for (const auto& f : r.frames)
    if (has_flag(f, flag)) out.push_back(f.index);
  return out;
}

inline std::string flag_summary(const wearmap::RunResult& r) {
  std::string s;
  for (const auto& f : r.frames)
    if (!f.flags.empty()) s += std::to_string(f.index) + ":" + f.flags + " ";
  return s;
}

// The frames.csv row of sweep `index` (its last column is the flags).
inline std::string csv_row(const wearmap::RunResult& r, size_t index) {
  const std::string csv = wearmap::frames_csv(r);
  const std::string key = "\n" + std::to_string(index) + ",";
  const size_t p = csv.find(key);
  if (p == std::string::npos) return {};
  return csv.substr(p + 1, csv.find('\n', p + 1) - p - 1);
}

// Map points outside the site's bounding box grown by `margin_m`: the walls are closed, so only a
// misplaced sweep can put points there.
inline size_t points_outside(const wearmap::PointCloud& map, const wearmap::sim::Site& site, double margin_m) {
  Eigen::AlignedBox3d bb;
  for (const auto& b : site.boxes) bb.extend(b.min), bb.extend(b.max);
  size_t n = 0;
  for (const auto& x : map.xyz)
    n += ((x.array() < bb.min().array() - margin_m).any() || (x.array() > bb.max().array() + margin_m).any()) ? 1 : 0;
  return n;
}

// A sweep of `n` points uniformly in a box around the sensor (no structure at all).
inline wearmap::PointCloud garbage_sweep(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> xy(-20.0, 20.0), z(-3.0, 3.0), t(0.0, 0.0999);
  wearmap::PointCloud c;
  for (size_t i = 0; i < n; ++i) {
    c.xyz.emplace_back(xy(rng), xy(rng), z(rng));
    c.time.push_back(t(rng));
  }
  std::sort(c.time.begin(), c.time.end());
  return c;
}

}  // namespace divtest
