// Registration speed on the hdl32 pair (downsampled to 0.1 m, ~16k source points, resolution
// 1.0 m): NDT align for 1/7/27 neighbours at 1 and 2 threads (with and without the thinned
// warm-up), NDT target build, and point-to-plane ICP as the baseline of the same run. Run with --benchmark_repetitions=5 and read the medians.
#include <benchmark/benchmark.h>

#include "wearmap/io/cloud_io.hpp"
#include "wearmap/preprocess/filters.hpp"
#include "wearmap/registration/registration.hpp"

namespace {
using namespace wearmap;

struct Data {
  std::vector<Eigen::Vector3d> target, source;
};
const Data& data() {
  static const Data d = [] {
    const std::string dir = std::string(WEARMAP_SHARED_DATA) + "/hdl32-pair/";
    return Data{voxel_downsample(read_cloud(dir + "251370668.pcd"), 0.1).xyz,
                voxel_downsample(read_cloud(dir + "251371071.pcd"), 0.1).xyz};
  }();
  return d;
}

void BM_NdtTargetBuild(benchmark::State& st) {
  for (auto _ : st) {
    NdtMap map({1.0, 5, 1e-2});
    map.add(data().target, int(st.range(0)));
    benchmark::DoNotOptimize(map.num_gaussians());
  }
}
BENCHMARK(BM_NdtTargetBuild)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_NdtAlign(benchmark::State& st) {
  NdtMap map({1.0, 5, 1e-2});
  map.add(data().target);
  RegistrationSettings s;
  s.neighbors = int(st.range(0));
  s.num_threads = int(st.range(1));
  if (st.range(2) == 0) s.warmup_points = 0;  // baseline in the same run: the single-stage solve
  int iterations = 0;
  for (auto _ : st) {
    const RegistrationResult r = align_ndt(map, data().source, Eigen::Isometry3d::Identity(), s);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.T_target_source);
  }
  st.counters["iterations"] = iterations;
}
// Args: neighbours, threads, warm-up (1: the default thinned warm-up for 7/27 neighbours, 0: off).
BENCHMARK(BM_NdtAlign)->Args({1, 1, 1})->Args({1, 2, 1})->Args({7, 1, 1})->Args({7, 2, 1})->Args({7, 1, 0})
    ->Args({27, 1, 1})->Args({27, 1, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PointToPlaneAlign(benchmark::State& st) {
  const IcpTarget target(data().target, true, 10, 1);
  RegistrationSettings s;
  s.method = RegistrationMethod::PointToPlane;
  s.num_threads = int(st.range(0));
  int iterations = 0;
  for (auto _ : st) {
    const RegistrationResult r = align_icp(target, data().source, Eigen::Isometry3d::Identity(), s);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.T_target_source);
  }
  st.counters["iterations"] = iterations;
}
BENCHMARK(BM_PointToPlaneAlign)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
