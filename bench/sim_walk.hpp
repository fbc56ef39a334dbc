#pragma once
// The benchmarks' input: a walk of `seconds` on the default site (seed 1), simulated once into
// $TMPDIR/wearmap_bench_walk_<seconds> and reused by later runs.
#include <filesystem>
#include <string>

#include "wearmap/sim/simulator.hpp"
#include "wearmap/sim/site.hpp"

namespace wearmap::bench {

inline std::filesystem::path simulated_walk(int seconds) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("wearmap_bench_walk_" + std::to_string(seconds));
  if (!std::filesystem::exists(dir / "rig.yaml")) {
    sim::SimConfig c;
    c.duration_s = seconds;
    c.seed = 1;
    sim::simulate_dataset(sim::builtin_site("university-floor"), c, dir, true);
  }
  return dir;
}

}  // namespace wearmap::bench
