// End-to-end speed of `wearmap run` (reading, preparing, deskewing, NDT scan-to-map with IMU,
// merging both LiDARs into the 2 cm output map; per-sweep evaluation off, as it is excluded from
// the registration timing) on simulated walks of two lengths: the per-sweep cost of the longer
// walk relative to the shorter one (same run) shows whether the cost grows with the walk.
// Datasets are simulated once into $TMPDIR/wearmap_bench_walk_<seconds>.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "wearmap/io/recording.hpp"
#include "wearmap/mapping/pipeline.hpp"
#include "wearmap/sim/simulator.hpp"
#include "wearmap/sim/site.hpp"

namespace fs = std::filesystem;

static fs::path dataset(int seconds) {
  const fs::path dir = fs::temp_directory_path() / ("wearmap_bench_walk_" + std::to_string(seconds));
  if (!fs::exists(dir / "rig.yaml")) {
    wearmap::sim::SimConfig c;
    c.duration_s = seconds;
    c.seed = 1;
    wearmap::sim::simulate_dataset(wearmap::sim::builtin_site("university-floor"), c, dir, true);
  }
  return dir;
}

static void BM_Pipeline(benchmark::State& state) {
  const fs::path dir = dataset(static_cast<int>(state.range(0)));
  wearmap::RunConfig config;
  config.evaluate = false;
  config.mode = state.range(1) ? "scan-to-map" : "scan-to-scan";
  double ms_per_sweep = 0, rt = 0, rss = 0, reg_ms = 0;
  for (auto _ : state) {
    wearmap::Recording rec = wearmap::open_recording(dir);
    const wearmap::RunResult r = wearmap::run_pipeline(rec, config);
    ms_per_sweep = 1000.0 * r.stats.wall_s / r.stats.sweeps;
    reg_ms = 1000.0 * r.stats.registration_s / r.stats.sweeps;
    rt = r.stats.realtime_factor;
    rss = r.stats.peak_rss_mb;
    benchmark::DoNotOptimize(r.map.size());
  }
  state.counters["wall_ms_per_sweep"] = ms_per_sweep;
  state.counters["registration_ms_per_sweep"] = reg_ms;
  state.counters["realtime_factor"] = rt;
  state.counters["peak_rss_mb"] = rss;  // of the whole process so far (monotonic)
}
// {walk seconds, scan-to-map}
BENCHMARK(BM_Pipeline)->Args({10, 1})->Args({40, 1})->Args({10, 0})->Unit(benchmark::kMillisecond)->Iterations(1);

BENCHMARK_MAIN();
