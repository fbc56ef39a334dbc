// Speed of the evaluation thread's parts (SweepEvaluator, issue #5), each against the code it
// replaced where that is kept here (same run):
//  - BM_Downsample_*: one sweep's centroids at 5 cm (the evaluation's fixed clouds) and 0.2 m (the
//    odometry's registration points): voxel_downsample_xyz (blocks of 8^3 voxels, dense sums) vs
//    the hash of every voxel it replaced (session 5; kept here only). Same centroids, same order;
//  - BM_PrevGrid_*: the previous-sweep grid rebuilt from a sweep's 5 cm centroids, then the next
//    sweep's 0.2 m points queried in it: NnGrid::assign (bulk build) vs clear() + add();
//  - BM_EvalLoop: the evaluation of 60 sweeps as SweepEvaluator does it in scan-to-map (5 cm
//    centroids, queries against the previous sweep and the deduplicated 5 cm map, both updated).
// Sweeps: the primary LiDAR of a simulated 10 s walk at the true pose of each point's time.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "sim_walk.hpp"
#include "../src/mapping/nn_grid.hpp"
#include "../src/preprocess/voxel_sort.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/mapping/sweep_prep.hpp"
#include "wearmap/preprocess/filters.hpp"

namespace fs = std::filesystem;
using namespace wearmap;
using namespace wearmap::voxel_internal;

namespace {

constexpr size_t kSweeps = 60;

const std::vector<std::vector<Eigen::Vector3d>>& sweeps() {
  static std::vector<std::vector<Eigen::Vector3d>> out;
  if (!out.empty()) return out;
  Recording rec = open_recording(bench::simulated_walk(10));
  const SweepPrepSettings prep;
  Sweep s;
  for (size_t k = 0; k < kSweeps && rec.lidars[0]->next(s); ++k) {
    const PointCloud body = prepare_sweep(s.cloud, rec.rig.lidars[0].T_body_sensor, prep);
    std::vector<Eigen::Vector3d> w;
    for (size_t i = 0; i < body.size(); ++i)
      w.push_back(rec.groundtruth->at(s.t + (body.has_time() ? body.time[i] : 0.0), true) * body.xyz[i]);
    out.push_back(std::move(w));
  }
  return out;
}

// voxel_downsample_xyz of session 5: every point through an open-addressing hash of all voxels
// (16-byte slots, sized 2x the points), a 128-entry cache of recent voxels in front, then the
// occupied voxels radix-sorted. Without its huge-extent fallback (not reached here).
void hash_downsample_baseline(const std::vector<Eigen::Vector3d>& xyz, double voxel_m, std::vector<Eigen::Vector3d>& out) {
  struct Acc {
    Eigen::Vector3d sum;
    uint32_t n, pos;
  };
  struct Slot {
    uint64_t key1, acc;
  };
  static std::vector<Slot> table;
  static std::vector<Acc> acc;
  static std::vector<Entry> voxels, tmp;
  const double inv = 1.0 / voxel_m;
  const Extent ext = scan_extent(xyz, voxel_m);
  out.clear();
  const Voxel lo = voxel_of(ext.lo, inv), hi = voxel_of(ext.hi, inv);
  const int bz = bit_width(hi[2] - lo[2]), by = bit_width(hi[1] - lo[1]), bx = bit_width(hi[0] - lo[0]);
  size_t cap = 1024;
  while (cap < 2 * ext.n_finite) cap *= 2;
  if (table.size() < cap) table.assign(cap, Slot{0, 0});
  else cap = table.size();
  const size_t mask = cap - 1;
  const int shift = 64 - __builtin_ctzll(cap);
  acc.clear();
  Slot recent[128] = {};
  for (const Eigen::Vector3d& p : xyz) {
    if (!p.allFinite()) continue;
    const Voxel v = voxel_of(p, inv);
    const uint64_t key = (uint64_t(v[0] - lo[0]) << (by + bz)) | (uint64_t(v[1] - lo[1]) << bz) | uint64_t(v[2] - lo[2]);
    const uint64_t mixed = (key + 1) * 0x9E3779B97F4A7C15ULL;
    Slot& r = recent[mixed >> 57];
    if (r.key1 != key + 1) {
      size_t h = static_cast<size_t>(mixed >> shift);
      while (table[h].key1 != 0 && table[h].key1 != key + 1) h = (h + 1) & mask;
      if (table[h].key1 == 0) {
        table[h] = {key + 1, acc.size()};
        acc.push_back({Eigen::Vector3d::Zero(), 0, static_cast<uint32_t>(h)});
      }
      r = table[h];
    }
    acc[r.acc].sum += p;
    ++acc[r.acc].n;
  }
  voxels.resize(acc.size());
  for (size_t r = 0; r < acc.size(); ++r) {
    voxels[r] = {table[acc[r].pos].key1 - 1, r};
    table[acc[r].pos].key1 = 0;
  }
  radix_sort(voxels, tmp, bx + by + bz);
  out.resize(acc.size());
  for (size_t r = 0; r < acc.size(); ++r) out[r] = acc[voxels[r].index].sum / static_cast<double>(acc[voxels[r].index].n);
}

template <bool kBlocks>
void downsample(benchmark::State& state) {
  const double voxel = state.range(0) / 100.0;
  const auto& clouds = sweeps();
  std::vector<Eigen::Vector3d> out;
  double checksum = 0.0;
  for (auto _ : state) {
    checksum = 0.0;
    for (const auto& c : clouds) {
      if constexpr (kBlocks) voxel_downsample_xyz(c, voxel, out);
      else hash_downsample_baseline(c, voxel, out);
      checksum += out.back().x() + out.front().y() + static_cast<double>(out.size());
    }
    benchmark::DoNotOptimize(checksum);
  }
  state.counters["checksum"] = checksum;  // must agree between the two
  state.counters["s_per_sweep"] = benchmark::Counter(static_cast<double>(clouds.size()),
                                                     benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

template <bool kAssign>
void prev_grid(benchmark::State& state) {
  const auto& clouds = sweeps();
  std::vector<std::vector<Eigen::Vector3d>> fixed(clouds.size()), queries(clouds.size());
  for (size_t k = 0; k < clouds.size(); ++k) {
    voxel_downsample_xyz(clouds[k], 0.05, fixed[k]);
    voxel_downsample_xyz(clouds[k], 0.2, queries[k]);
  }
  detail::NnGrid grid(0.35);
  double sum = 0.0;
  for (auto _ : state) {
    sum = 0.0;
    for (size_t k = 0; k + 1 < clouds.size(); ++k) {
      if constexpr (kAssign) {
        grid.assign(fixed[k]);
      } else {
        grid.clear();
        grid.add(fixed[k]);
      }
      for (const Eigen::Vector3d& q : queries[k + 1]) sum += std::min(grid.nearest_sq(q), 1600.0);
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["sum_d2"] = sum;  // must agree between the two
  state.counters["s_per_sweep"] = benchmark::Counter(static_cast<double>(clouds.size() - 1),
                                                     benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_EvalLoop(benchmark::State& state) {
  const auto& clouds = sweeps();
  std::vector<std::vector<Eigen::Vector3d>> queries(clouds.size());
  for (size_t k = 0; k < clouds.size(); ++k) voxel_downsample_xyz(clouds[k], 0.2, queries[k]);
  std::vector<Eigen::Vector3d> world;
  double sum = 0.0;
  for (auto _ : state) {
    sum = 0.0;
    detail::NnGrid map(0.35, 0.05), prev(0.35);
    for (size_t k = 0; k < clouds.size(); ++k) {
      if (k > 0)
        for (const Eigen::Vector3d& q : queries[k]) sum += std::min(prev.nearest_sq(q), 1600.0) + std::min(map.nearest_sq(q), 1600.0);
      voxel_downsample_xyz(clouds[k], 0.05, world);
      prev.assign(world);
      map.add(world);
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["sum_d2"] = sum;
  state.counters["s_per_sweep"] = benchmark::Counter(static_cast<double>(clouds.size()),
                                                     benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Downsample_Blocks(benchmark::State& state) { downsample<true>(state); }
void BM_Downsample_HashBaseline(benchmark::State& state) { downsample<false>(state); }
void BM_PrevGrid_Assign(benchmark::State& state) { prev_grid<true>(state); }
void BM_PrevGrid_ClearAddBaseline(benchmark::State& state) { prev_grid<false>(state); }

}  // namespace

// Argument: the voxel edge in cm.
BENCHMARK(BM_Downsample_Blocks)->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Downsample_HashBaseline)->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PrevGrid_Assign)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PrevGrid_ClearAddBaseline)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EvalLoop)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
