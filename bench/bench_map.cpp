// The output map's add: every sweep of both LiDARs (in time order) of a simulated walk, placed at
// the ground-truth pose, merged into the 2 cm map. CentroidVoxelMap against earlier versions kept
// here as baselines for reworks of the map, run in the same process: the open-addressing hash of
// 40-byte records of b724798 (the brick map of commit 71fd5c0 was measured with it) and of 4e1102f
// (session 4), and 256881f's map (session 6: MapTable, 40-byte records, per-point probes).
// Each iteration builds a fresh map, so its page faults are in the time (their cost on this VM
// depends on whether the freed pages are still backed by the host: see BENCHMARK.md).
// Counters: voxels, bytes per voxel at the end.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <type_traits>

#include "sim_walk.hpp"
#include "../src/mapping/map_table.hpp"
#include "../src/mapping/voxel_hash.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/mapping/sweep_prep.hpp"
#include "wearmap/mapping/voxel_map.hpp"

namespace fs = std::filesystem;
using namespace wearmap;

namespace {

struct WorldSweep {
  std::vector<Eigen::Vector3d> xyz;
  std::vector<float> intensity;
  std::vector<double> time;
  double t = 0.0;
};

// Both LiDARs' sweeps of the first `seconds` of a 65 s walk (one round of the route), in time order.
const std::vector<WorldSweep>& world_sweeps(double seconds) {
  static std::vector<WorldSweep> sweeps;
  if (!sweeps.empty()) return sweeps;
  Recording rec = open_recording(bench::simulated_walk(65));
  const SweepPrepSettings prep;
  double t0 = 0.0;
  for (size_t l = 0; l < rec.lidars.size(); ++l) {
    Sweep s;
    while (rec.lidars[l]->next(s)) {
      if (sweeps.empty()) t0 = s.t;
      if (s.t > t0 + seconds) break;
      const PointCloud body = prepare_sweep(s.cloud, rec.rig.lidars[l].T_body_sensor, prep);
      WorldSweep w;
      w.t = s.t;
      for (size_t i = 0; i < body.size(); ++i) {
        const double t = s.t + (body.has_time() ? body.time[i] : 0.0);
        w.xyz.push_back(rec.groundtruth->at(t, true) * body.xyz[i]);
        w.intensity.push_back(body.has_intensity() ? body.intensity[i] : 0.0f);
        w.time.push_back(t);
      }
      sweeps.push_back(std::move(w));
    }
  }
  std::stable_sort(sweeps.begin(), sweeps.end(), [](const WorldSweep& a, const WorldSweep& b) { return a.t < b.t; });
  return sweeps;
}

// The output maps before, kept as same-run baselines: open addressing (8-byte entries) over 40-byte
// records, point-by-point batch insert with the table entry of point i + 16 and the record of point
// i + 8 (peeked from its entry) prefetched.
// - SlotTable (low-bit homes), kChunkBytes = 4 << 20, load 50: b724798 (4 MB - 24 B calloc'ed chunks,
//   load <= 1/2); 8 << 20, 75: 4e1102f (session 4: 8 MB mmap'ed chunks, load <= 3/4); both with the
//   inline floor of f7cb3a2; the record's first line prefetched.
// - MapTable (top-bit homes), 8 << 20, 75, both lines of the record prefetched: 256881f's
//   CentroidVoxelMap::add (session 6).
template <class Table, size_t kChunkBytes, unsigned kLoadPercent>
class BaselineMap {
 public:
  explicit BaselineMap(double voxel_m) { packer_.inv = 1.0 / voxel_m; }
  void add(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& intensity,
           const std::vector<double>& time_s, uint32_t sweep) {
    constexpr bool kSession6 = std::is_same_v<Table, detail::MapTable>;
    const size_t n = points.size();
    if (n == 0) return;
    if (!packer_.origin) packer_.origin = points[0];
    const Eigen::Vector3d origin = *packer_.origin;
    const double inv = packer_.inv, voxel = 1.0 / inv;
    const auto key_of = [this](uint32_t slot) { return acc(slot).key; };
    keys_.resize(n);
    hashes_.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d q = (points[i] - origin) * inv;
      keys_[i] = detail::KeyPacker::pack(floor_i64(q.x()), floor_i64(q.y()), floor_i64(q.z()));
      hashes_[i] = detail::mix64(keys_[i]);
    }
    if constexpr (kSession6) index_.reserve(index_.size() + n);
    else index_.reserve(index_.size() + n, key_of);
    constexpr size_t kTable = 16, kRecord = 8;
    for (size_t i = 0; i < std::min(n, kTable); ++i) index_.prefetch(hashes_[i]);
    uint64_t last_key = ~0ULL;
    uint32_t last_slot = 0;
    for (size_t i = 0; i < n; ++i) {
      if (i + kTable < n) index_.prefetch(hashes_[i + kTable]);
      if (i + kRecord < n) {
        const uint32_t s = index_.peek(hashes_[i + kRecord]);
        if (s != Table::kNone && s < count_) {
          const char* p = reinterpret_cast<const char*>(&acc(s));
          __builtin_prefetch(p);
          if constexpr (kSession6) __builtin_prefetch(p + sizeof(Acc) - 1);
        }
      }
      const uint64_t k = keys_[i];
      uint32_t slot = last_slot;
      if (k != last_key) {
        bool inserted = false;
        if constexpr (kSession6) slot = index_.find_or_insert(k, hashes_[i], static_cast<uint32_t>(count_), key_of, &inserted);
        else slot = index_.find_or_insert_hashed(k, hashes_[i], static_cast<uint32_t>(count_), key_of, &inserted);
        if (inserted) {
          if (count_ % kChunk == 0) chunks_.emplace_back(size_t{kChunk} * sizeof(Acc));
          Acc& a = acc(static_cast<uint32_t>(count_++));
          a.key = k;
          a.sweep = sweep;
        }
        last_key = k;
        last_slot = slot;
      }
      Acc& a = acc(slot);
      const Eigen::Vector3d off = (points[i] - origin) - (detail::KeyPacker::unpack(k).array() + 0.5).matrix() * voxel;
      a.offset_sum[0] += static_cast<float>(off.x());
      a.offset_sum[1] += static_cast<float>(off.y());
      a.offset_sum[2] += static_cast<float>(off.z());
      a.time_sum += time_s[i];
      if (!intensity.empty()) a.intensity_sum += intensity[i];
      ++a.count;
    }
  }
  size_t size() const { return count_; }
  size_t memory_bytes() const { return chunks_.size() * size_t{kChunk} * sizeof(Acc) + index_.memory_bytes(); }

 private:
  struct Acc {
    uint64_t key = 0;
    double time_sum = 0.0;
    float offset_sum[3] = {0.0f, 0.0f, 0.0f};
    float intensity_sum = 0.0f;
    uint32_t count = 0, sweep = 0;
  };
  static constexpr uint32_t kChunk = kChunkBytes / sizeof(Acc);
  Acc& acc(uint32_t s) { return static_cast<Acc*>(chunks_[s / kChunk].data())[s % kChunk]; }
  detail::KeyPacker packer_;
  Table index_{kLoadPercent};
  std::vector<detail::ZeroedBuffer> chunks_;
  size_t count_ = 0;
  std::vector<uint64_t> keys_, hashes_;
};

template <class Map>
void map_build(benchmark::State& state) {
  const auto& sweeps = world_sweeps(static_cast<double>(state.range(0)));
  size_t voxels = 0, bytes = 0;
  for (auto _ : state) {
    Map map(0.02);
    for (size_t k = 0; k < sweeps.size(); ++k)
      map.add(sweeps[k].xyz, sweeps[k].intensity, sweeps[k].time, static_cast<uint32_t>(k / 2));
    voxels = map.size();
    bytes = map.memory_bytes();
    benchmark::DoNotOptimize(voxels);
  }
  state.counters["voxels"] = static_cast<double>(voxels);
  state.counters["bytes_per_voxel"] = static_cast<double>(bytes) / static_cast<double>(voxels);
  // per primary sweep (both LiDARs' points): the figure of the <= 2-3 ms budget
  state.counters["s_per_sweep"] = benchmark::Counter(static_cast<double>(sweeps.size()) / 2.0,
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

void BM_MapAdd_Current(benchmark::State& state) { map_build<CentroidVoxelMap>(state); }

// The pipeline's split (session 8): the batches are prepared outside the timing (the evaluation
// thread's part), only add(batch) is timed (the map thread's part).
void BM_MapAdd_MergeOnly(benchmark::State& state) {
  const auto& sweeps = world_sweeps(static_cast<double>(state.range(0)));
  std::vector<CentroidVoxelMap::Batch> batches(sweeps.size());
  CentroidVoxelMap::Batcher batcher(0.02);
  for (size_t k = 0; k < sweeps.size(); ++k) {
    batcher.prepare(sweeps[k].xyz, batches[k]);
    batches[k].intensity = sweeps[k].intensity;
    batches[k].time_s = sweeps[k].time;
    batches[k].sweep = static_cast<uint32_t>(k / 2);
  }
  size_t voxels = 0;
  for (auto _ : state) {
    CentroidVoxelMap map(0.02);
    for (const auto& b : batches) map.add(b);
    voxels = map.size();
    benchmark::DoNotOptimize(voxels);
  }
  state.counters["voxels"] = static_cast<double>(voxels);
  state.counters["s_per_sweep"] = benchmark::Counter(static_cast<double>(sweeps.size()) / 2.0,
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}
void BM_MapAdd_HashBaseline(benchmark::State& state) { map_build<BaselineMap<detail::SlotTable, 4u << 20, 50>>(state); }
void BM_MapAdd_Session4(benchmark::State& state) { map_build<BaselineMap<detail::SlotTable, 8u << 20, 75>>(state); }
void BM_MapAdd_Session6(benchmark::State& state) { map_build<BaselineMap<detail::MapTable, 8u << 20, 75>>(state); }

// Not a timing: how many of a batch's points the per-point merge (consecutive-duplicate shortcut)
// and the grouped merge (one probe per distinct voxel of the batch) look up in the map.
void BM_MapAdd_Lookups(benchmark::State& state) {
  const auto& sweeps = world_sweeps(static_cast<double>(state.range(0)));
  double points = 0, runs = 0, distinct = 0, cached = 0;
  for (auto _ : state) {
    points = runs = distinct = cached = 0;
    for (const auto& s : sweeps) {
      detail::KeyPacker p;
      p.inv = 50.0;
      p.origin = sweeps[0].xyz[0];
      std::vector<uint64_t> keys;
      for (const auto& x : s.xyz) keys.push_back(p.key(x));
      points += keys.size();
      for (size_t i = 0; i < keys.size(); ++i) runs += i == 0 || keys[i] != keys[i - 1];
      std::vector<uint64_t> recent(256, ~0ULL);  // CentroidVoxelMap::add's cache of recent keys
      for (uint64_t k : keys) {
        uint64_t& r = recent[detail::mix64(k) & 255];
        cached += r == k;
        r = k;
      }
      std::sort(keys.begin(), keys.end());
      distinct += std::unique(keys.begin(), keys.end()) - keys.begin();
    }
  }
  state.counters["points_per_batch"] = points / static_cast<double>(sweeps.size());
  state.counters["per_point_lookups_share"] = runs / points;
  state.counters["distinct_voxels_share"] = distinct / points;
  state.counters["recent_cache_hit_share"] = cached / points;
}

}  // namespace

// The map under a memory budget (map_memory_mb): the walk's sweeps added, the map taken and read
// once chunk by chunk (as each writer reads it). Arg: budget in MiB, 0 = none (the map stays in
// memory: the baseline of the same run). 20 s of the walk make ~2.7 M voxels, ~120 MiB: a 32 MiB
// budget spills ~7 times and merges ~4x the records from disk.
void BM_MapBuildTake_Budget(benchmark::State& state) {
  const auto& sweeps = world_sweeps(20.0);
  size_t voxels = 0, spills = 0, spilled = 0;
  for (auto _ : state) {
    CentroidVoxelMap map(0.02);
    if (state.range(0) > 0) map.set_spill(fs::temp_directory_path(), static_cast<size_t>(state.range(0)) << 20);
    for (size_t k = 0; k < sweeps.size(); ++k)
      map.add(sweeps[k].xyz, sweeps[k].intensity, sweeps[k].time, static_cast<uint32_t>(k / 2));
    spills = map.spills();
    spilled = map.spilled_bytes();
    const ChunkedCloud cloud = map.take_chunked(2);
    double sum = 0.0;
    cloud.for_each_chunk([&sum](const PointCloud& c) {
      for (const auto& p : c.xyz) sum += p.z();
    });
    voxels = cloud.size();
    benchmark::DoNotOptimize(sum);
  }
  state.counters["voxels"] = static_cast<double>(voxels);
  state.counters["spills"] = static_cast<double>(spills);
  state.counters["spilled_MiB"] = static_cast<double>(spilled) / 1048576.0;
  state.counters["s_per_sweep"] = benchmark::Counter(static_cast<double>(sweeps.size()) / 2.0,
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

BENCHMARK(BM_MapAdd_Current)->Arg(20)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_MapAdd_MergeOnly)->Arg(20)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_MapAdd_HashBaseline)->Arg(20)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_MapAdd_Session4)->Arg(20)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_MapAdd_Session6)->Arg(20)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_MapBuildTake_Budget)->Arg(0)->Arg(32)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_MapAdd_Lookups)->Arg(20)->Unit(benchmark::kMillisecond)->Iterations(1);

BENCHMARK_MAIN();
