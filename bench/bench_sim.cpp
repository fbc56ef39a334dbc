// Simulator speed: one VLP-16 sweep (29k rays, per-point poses), and the BVH against testing
// every box (the baseline, measured in the same run).
#include <benchmark/benchmark.h>

#include <random>

#include "wearmap/sim/raycast.hpp"
#include "wearmap/sim/simulator.hpp"

using namespace wearmap::sim;

namespace {
const Site& site() {
  static const Site s = builtin_site("university-floor");
  return s;
}
struct Rays {
  std::vector<Eigen::Vector3d> o, d;
};
const Rays& rays() {
  static const Rays r = [] {
    Rays r;
    std::mt19937_64 rng(1);
    auto u = [&](double a, double b) { return a + (b - a) * static_cast<double>(rng() >> 11) * 0x1.0p-53; };
    for (int i = 0; i < 4096; ++i) {
      r.o.emplace_back(u(0.5, 21.5), u(-5.5, 9.0), u(0.5, 2.5));
      r.d.push_back(Eigen::Vector3d(u(-1, 1), u(-1, 1), u(-0.3, 0.3)).normalized());
    }
    return r;
  }();
  return r;
}
}  // namespace

static void BM_RayCastBvh(benchmark::State& state) {
  const RayCaster caster(site().boxes);
  const Rays& r = rays();
  size_t i = 0;
  RayHit h;
  for (auto _ : state) {
    benchmark::DoNotOptimize(caster.cast(r.o[i], r.d[i], 0.0, 100.0, h));
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RayCastBvh);

static void BM_RayCastBruteForce(benchmark::State& state) {  // baseline
  const RayCaster caster(site().boxes);
  const Rays& r = rays();
  size_t i = 0;
  RayHit h;
  for (auto _ : state) {
    benchmark::DoNotOptimize(caster.cast_brute_force(r.o[i], r.d[i], 0.0, 100.0, h));
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RayCastBruteForce);

static void BM_Vlp16Sweep(benchmark::State& state) {
  const RayCaster caster(site().boxes);
  const Walk walk(site().route, site().floor_z, WalkConfig{});
  LidarSimConfig cfg;
  BodyModel body;
  uint64_t k = 0;
  for (auto _ : state) {
    const auto c = simulate_sweep(caster, site().boxes, walk, SimConfig::default_T_body_lidar2(), cfg, body, k, 1, 2);
    benchmark::DoNotOptimize(c.xyz.data());
    k = (k + 1) % 600;
  }
  state.SetItemsProcessed(state.iterations() * 16 * 1809);
}
BENCHMARK(BM_Vlp16Sweep)->Unit(benchmark::kMillisecond);

static void BM_WalkPose(benchmark::State& state) {
  const Walk walk(site().route, site().floor_z, WalkConfig{});
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(walk.T_world_body(t));
    t += 0.001;
  }
}
BENCHMARK(BM_WalkPose);

BENCHMARK_MAIN();
