// Speed of `wearmap run` and of its two heaviest per-sweep parts, each against the approach it
// replaced (measured in the same run):
//  - BM_MapBuild_*: merging every sweep of both LiDARs into the 2 cm output map: the open-addressing
//    CentroidVoxelMap vs the std::unordered_map map it replaced (kept here only, as the baseline);
//  - BM_Eval_*: the per-sweep relative accuracy: nearest neighbours of the sweep downsampled for registration in
//    the 5 cm map of earlier sweeps, with the incremental NnGrid vs a kd-tree rebuilt every sweep
//    from the map points near the wearer (the evaluation before);
//  - BM_VoxelDownsample_*: one sweep's centroids at the registration (reg_voxel_m) and evaluation (5 cm)
//    voxels, as the odometry and the evaluation compute them several times per sweep: the radix
//    sort of compact keys vs the comparison sort of (key, index) it replaced (kept here only);
//  - BM_Prepare_*: the odometry's deskew + registration centroids of a sweep, positions only into reused
//    buffers vs the whole-cloud deskew() + voxel_downsample() it replaced;
//  - BM_Pipeline: `run_pipeline` end to end (reading, preparing, deskewing, NDT scan-to-map with
//    IMU, evaluation, both LiDARs into the 2 cm map; outputs are not written) with 1 and 2 threads,
//    and with the horizontal LiDAR alone (one VLP-16 stream).
// Sweeps are those of a simulated walk placed at their ground-truth pose (the mapping input of a
// perfect registration). Datasets are simulated once into $TMPDIR/wearmap_bench_walk_<seconds>.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <optional>
#include <unordered_map>

#include "sim_walk.hpp"
#include "../src/mapping/nn_grid.hpp"
#include "wearmap/eval/cloud_metrics.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/mapping/pipeline.hpp"
#include "wearmap/mapping/sweep_prep.hpp"
#include "wearmap/mapping/voxel_map.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/preprocess/deskew.hpp"
#include "wearmap/preprocess/filters.hpp"
#include "wearmap/preprocess/kdtree.hpp"

namespace fs = std::filesystem;
using namespace wearmap;

namespace {

const double kRegVoxel = RunConfig{}.reg_voxel_m;  // the registration downsampling of `wearmap run`

fs::path dataset(int seconds) { return bench::simulated_walk(seconds); }

struct WorldSweep {
  std::vector<Eigen::Vector3d> xyz;
  std::vector<float> intensity;
  std::vector<double> time;
  Eigen::Vector3d position;
};

// The first `n` sweeps of each LiDAR of the 10 s walk, prepared and placed at the true pose of
// each point's time (interpolated ground truth).
const std::vector<WorldSweep>& world_sweeps(size_t n) {
  static std::vector<WorldSweep> sweeps;
  if (!sweeps.empty()) return sweeps;
  Recording rec = open_recording(dataset(10));
  const SweepPrepSettings prep;
  for (size_t l = 0; l < rec.lidars.size(); ++l) {
    Sweep s;
    for (size_t k = 0; k < n && rec.lidars[l]->next(s); ++k) {
      const PointCloud body = prepare_sweep(s.cloud, rec.rig.lidars[l].T_body_sensor, prep);
      WorldSweep w;
      for (size_t i = 0; i < body.size(); ++i) {
        const double t = s.t + (body.has_time() ? body.time[i] : 0.0);
        w.xyz.push_back(rec.groundtruth->at(t, true) * body.xyz[i]);
        w.intensity.push_back(body.has_intensity() ? body.intensity[i] : 0.0f);
        w.time.push_back(t);
      }
      w.position = rec.groundtruth->at(s.t, true).translation();
      sweeps.push_back(std::move(w));
    }
  }
  return sweeps;
}

// The output map before: std::unordered_map key -> slot, 64-byte double accumulators.
class UnorderedCentroidMap {
 public:
  explicit UnorderedCentroidMap(double voxel_m) : inv_(1.0 / voxel_m) {}
  void add(const std::vector<Eigen::Vector3d>& pts, const std::vector<float>& intensity,
           const std::vector<double>& time, uint32_t sweep) {
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!origin_) origin_ = pts[i];
      const Eigen::Vector3d q = (pts[i] - *origin_) * inv_;
      const uint64_t k = (uint64_t(int64_t(std::floor(q.x())) + (1 << 20)) & 0x1FFFFF) |
                         ((uint64_t(int64_t(std::floor(q.y())) + (1 << 20)) & 0x1FFFFF) << 21) |
                         ((uint64_t(int64_t(std::floor(q.z())) + (1 << 20)) & 0x1FFFFF) << 42);
      auto [it, inserted] = index_.try_emplace(k, static_cast<uint32_t>(accs_.size()));
      if (inserted) accs_.push_back({Eigen::Vector3d::Zero(), 0.0, 0.0f, 0, sweep});
      Acc& a = accs_[it->second];
      a.sum += pts[i];
      a.time_sum += time[i];
      a.intensity_sum += intensity[i];
      ++a.count;
    }
  }
  size_t size() const { return accs_.size(); }

 private:
  struct Mix {
    size_t operator()(uint64_t k) const { return static_cast<size_t>(detail::mix64(k)); }
  };
  struct Acc {
    Eigen::Vector3d sum;
    double time_sum;
    float intensity_sum;
    uint32_t count, sweep;
  };
  double inv_;
  std::optional<Eigen::Vector3d> origin_;
  std::unordered_map<uint64_t, uint32_t, Mix> index_;
  std::vector<Acc> accs_;
};

constexpr size_t kSweeps = 60;  // per LiDAR

template <class Map>
void map_build(benchmark::State& state) {
  const auto& sweeps = world_sweeps(kSweeps);
  size_t voxels = 0;
  for (auto _ : state) {
    Map map(0.02);
    for (size_t k = 0; k < sweeps.size(); ++k)
      map.add(sweeps[k].xyz, sweeps[k].intensity, sweeps[k].time, static_cast<uint32_t>(k));
    voxels = map.size();
    benchmark::DoNotOptimize(voxels);
  }
  state.counters["voxels"] = static_cast<double>(voxels);
  state.counters["s_per_sweep"] = benchmark::Counter(static_cast<double>(sweeps.size()),
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

// voxel_downsample before (commit 5c8584c): (key, index) pairs sorted by comparison, then each
// voxel's run reduced in index order; xyz, intensity and time here (what the sweeps carry).
PointCloud sort_downsample_baseline(const PointCloud& c, double voxel_m) {
  struct Entry {
    uint64_t key;
    size_t index;
    bool operator<(const Entry& o) const { return key != o.key ? key < o.key : index < o.index; }
  };
  const double inv = 1.0 / voxel_m;
  auto voxel = [inv](const Eigen::Vector3d& p) {
    return std::array<int64_t, 3>{int64_t(std::floor(p.x() * inv)), int64_t(std::floor(p.y() * inv)),
                                  int64_t(std::floor(p.z() * inv))};
  };
  std::array<int64_t, 3> lo{INT64_MAX, INT64_MAX, INT64_MAX};
  for (const auto& p : c.xyz) {
    const auto v = voxel(p);
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], v[a]);
  }
  std::vector<Entry> e(c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    const auto v = voxel(c.xyz[i]);
    e[i] = {(uint64_t(v[0] - lo[0]) << 42) | (uint64_t(v[1] - lo[1]) << 21) | uint64_t(v[2] - lo[2]), i};
  }
  std::sort(e.begin(), e.end());
  PointCloud out;
  for (size_t b = 0; b < e.size();) {
    size_t end = b;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double si = 0.0, st = 0.0;
    for (; end < e.size() && e[end].key == e[b].key; ++end) {
      sum += c.xyz[e[end].index];
      si += c.intensity[e[end].index];
      st += c.time[e[end].index];
    }
    const double n = static_cast<double>(end - b);
    out.xyz.push_back(sum / n);
    out.intensity.push_back(static_cast<float>(si / n));
    out.time.push_back(st / n);
    b = end;
  }
  return out;
}

// The primary LiDAR's first kSweeps sweeps as clouds (xyz, intensity, time; times relative to
// each sweep's first point when relative_time).
std::vector<PointCloud> primary_clouds(bool relative_time) {
  const auto& sweeps = world_sweeps(kSweeps);
  std::vector<PointCloud> clouds;
  for (size_t k = 0; k < kSweeps; ++k) {
    PointCloud c;
    c.xyz = sweeps[k].xyz;
    c.intensity = sweeps[k].intensity;
    c.time = sweeps[k].time;
    if (relative_time)
      for (double t0 = c.time.front(); double& t : c.time) t -= t0;
    clouds.push_back(std::move(c));
  }
  return clouds;
}

template <bool kRadix>
void downsample(benchmark::State& state) {
  const std::vector<PointCloud> clouds = primary_clouds(false);
  double checksum = 0.0;
  for (auto _ : state) {
    checksum = 0.0;
    for (const PointCloud& c : clouds)
      for (double v : {kRegVoxel, 0.05}) {
        const PointCloud d = kRadix ? voxel_downsample(c, v, 1) : sort_downsample_baseline(c, v);
        checksum += d.xyz.back().x() + static_cast<double>(d.size());
      }
    benchmark::DoNotOptimize(checksum);
  }
  state.counters["checksum"] = checksum;  // must agree between the two (same centroids, same order)
  state.counters["s_per_sweep"] = benchmark::Counter(static_cast<double>(kSweeps),
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

// The odometry's preparation of one sweep (deskew with a constant-velocity motion, 1024 samples,
// then the reg_voxel_m centroids it registers), positions only into reused buffers (deskew_positions +
// voxel_downsample_xyz: what the odometry does since session 4) vs the whole-cloud path it replaced
// (deskew() copying the cloud, voxel_downsample() averaging every attribute). Same centroids.
template <bool kPositions>
void prepare(benchmark::State& state) {
  const std::vector<PointCloud> clouds = primary_clouds(true);
  Eigen::Matrix<double, 6, 1> xi;
  xi << 0.0, 0.0, 0.05, 0.14, 0.01, 0.0;  // 0.14 m and 2.9 deg over the sweep
  const SweepMotion motion = constant_velocity_motion(se3_exp(xi), 0.1);
  std::vector<Eigen::Vector3d> deskewed, points;
  double checksum = 0.0;
  for (auto _ : state) {
    checksum = 0.0;
    for (const PointCloud& c : clouds) {
      if constexpr (kPositions) {
        deskew_positions(c, motion, deskewed);
        voxel_downsample_xyz(deskewed, kRegVoxel, points);
      } else {
        const PointCloud d = deskew(c, motion);
        points = voxel_downsample(d, kRegVoxel, 1).xyz;
      }
      checksum += points.back().x() + static_cast<double>(points.size());
    }
    benchmark::DoNotOptimize(checksum);
  }
  state.counters["checksum"] = checksum;  // must agree between the two
  state.counters["s_per_sweep"] = benchmark::Counter(static_cast<double>(kSweeps),
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

void BM_Prepare_PositionsOnly(benchmark::State& state) { prepare<true>(state); }
void BM_Prepare_WholeCloudBaseline(benchmark::State& state) { prepare<false>(state); }

void BM_VoxelDownsample_Radix(benchmark::State& state) { downsample<true>(state); }
void BM_VoxelDownsample_SortBaseline(benchmark::State& state) { downsample<false>(state); }

void BM_MapBuild_OpenAddressing(benchmark::State& state) { map_build<CentroidVoxelMap>(state); }
void BM_MapBuild_UnorderedMapBaseline(benchmark::State& state) { map_build<UnorderedCentroidMap>(state); }

// Per sweep: RMSE of the sweep downsampled for registration against the 5 cm map of the earlier sweeps, then the
// sweep's 5 cm centroids join the map (as SweepEvaluator does, scan-to-map, 1 thread).
template <bool kGrid>
void eval(benchmark::State& state) {
  const auto& sweeps = world_sweeps(kSweeps);
  std::vector<std::vector<Eigen::Vector3d>> queries, fixed;
  for (size_t k = 0; k < kSweeps; ++k) {  // the primary LiDAR
    PointCloud c;
    c.xyz = sweeps[k].xyz;
    queries.push_back(voxel_downsample(c, kRegVoxel).xyz);
    fixed.push_back(voxel_downsample(c, 0.05).xyz);
  }
  double sum_rmse = 0.0;
  for (auto _ : state) {
    sum_rmse = 0.0;
    detail::NnGrid grid(0.25, 0.05);
    NearPointMap near_map(0.05);
    for (size_t k = 0; k < kSweeps; ++k) {
      if (k > 0) {
        if constexpr (kGrid) {
          sum_rmse += nn_distance_stats(queries[k], [&](const Eigen::Vector3d& p) { return grid.nearest_sq(p); }, 0.1, 1).rmse_m;
        } else {
          const KdTree tree(near_map.near(sweeps[k].position, 40.0));
          sum_rmse += nn_distance_stats(queries[k], tree, 0.1, 1).rmse_m;
        }
      }
      if constexpr (kGrid) grid.add(fixed[k]);
      else near_map.add(fixed[k]);
    }
    benchmark::DoNotOptimize(sum_rmse);
  }
  state.counters["avg_rmse_m"] = sum_rmse / (kSweeps - 1);  // must agree between the two
  state.counters["s_per_sweep"] = benchmark::Counter(static_cast<double>(kSweeps),
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

void BM_Eval_NnGrid(benchmark::State& state) { eval<true>(state); }
void BM_Eval_KdTreeBaseline(benchmark::State& state) { eval<false>(state); }

void BM_Pipeline(benchmark::State& state) {
  const fs::path dir = dataset(static_cast<int>(state.range(0)));
  RunConfig config;
  config.num_threads = static_cast<int>(state.range(1));
  double ms_per_sweep = 0, rt = 0, rss = 0, reg_ms = 0, reg_cpu_ms = 0, eval_ms = 0, read_ms = 0, map_ms = 0;
  for (auto _ : state) {
    Recording rec = open_recording(dir);
    if (state.range(2) == 1) rec.lidars.resize(1), rec.rig.lidars.resize(1);  // the horizontal VLP-16 alone
    const RunResult r = run_pipeline(rec, config);
    ms_per_sweep = 1000.0 * r.stats.wall_s / r.stats.sweeps;
    reg_ms = 1000.0 * r.stats.registration_s / r.stats.sweeps;
    reg_cpu_ms = 1000.0 * r.stats.registration_cpu_s / r.stats.sweeps;
    eval_ms = 1000.0 * r.stats.eval_s / r.stats.sweeps;
    read_ms = 1000.0 * r.stats.read_s / r.stats.sweeps;
    map_ms = 1000.0 * r.stats.map_s / r.stats.sweeps;
    rt = r.stats.realtime_factor;
    rss = r.stats.peak_rss_mb;
    benchmark::DoNotOptimize(r.map.size());
  }
  state.counters["wall_ms_per_sweep"] = ms_per_sweep;
  state.counters["registration_ms_per_sweep"] = reg_ms;
  state.counters["registration_cpu_ms_per_sweep"] = reg_cpu_ms;  // the odometry thread's CPU in it
  state.counters["eval_ms_per_sweep"] = eval_ms;
  state.counters["read_ms_per_sweep"] = read_ms;
  state.counters["map_ms_per_sweep"] = map_ms;
  state.counters["realtime_factor"] = rt;
  state.counters["peak_rss_mb"] = rss;  // of the whole process so far (monotonic)
}

}  // namespace

BENCHMARK(BM_MapBuild_OpenAddressing)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MapBuild_UnorderedMapBaseline)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Prepare_PositionsOnly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Prepare_WholeCloudBaseline)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelDownsample_Radix)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelDownsample_SortBaseline)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Eval_NnGrid)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Eval_KdTreeBaseline)->Unit(benchmark::kMillisecond);
// {walk seconds, threads, LiDARs}: the backpack's two VLP-16s (the baseline), and the horizontal
// one alone (one 10 Hz VLP-16 stream, the speed target's unit).
BENCHMARK(BM_Pipeline)
    ->ArgNames({"walk_s", "threads", "lidars"})
    ->Args({10, 1, 2})
    ->Args({10, 2, 2})
    ->Args({10, 2, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

BENCHMARK_MAIN();
