// Preprocessing speed: voxel grid (1 vs 2 threads vs a std::map baseline in the same run), kd-tree
// build and 1-NN query throughput, and the nanoflann leaf size behind KdTree's choice.
// Run: bench_preprocess --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <nanoflann.hpp>
#include <random>
#include <tuple>

#include "wearmap/preprocess/filters.hpp"
#include "wearmap/preprocess/kdtree.hpp"

using namespace wearmap;

namespace {

// A map-like cloud: 1M points on a 40 x 40 m floor and four 3 m walls, 1 cm noise (about five
// points per 0.1 m voxel, like an accumulated wearable-LiDAR map).
const PointCloud& map_cloud() {
  static const PointCloud cloud = [] {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(0.0, 40.0), h(0.0, 3.0), pick(0.0, 1.0);
    std::normal_distribution<double> noise(0.0, 0.01);
    PointCloud c;
    const size_t n = 1000000;
    c.xyz.reserve(n);
    for (size_t i = 0; i < n; ++i) {
      const double s = pick(rng);
      Eigen::Vector3d p;
      if (s < 0.77) p = {u(rng), u(rng), noise(rng)};  // floor (area share 1600 / 2080)
      else if (s < 0.83) p = {noise(rng), u(rng), h(rng)};
      else if (s < 0.89) p = {40.0 + noise(rng), u(rng), h(rng)};
      else if (s < 0.95) p = {u(rng), noise(rng), h(rng)};
      else p = {u(rng), 40.0 + noise(rng), h(rng)};
      c.xyz.push_back(p);
      c.intensity.push_back(static_cast<float>(i % 256));
    }
    return c;
  }();
  return cloud;
}

// Queries like an aligned sweep against a map: map points moved by 5 cm of noise per axis.
std::vector<Eigen::Vector3d> queries(size_t n) {
  std::mt19937 rng(7);
  const auto& pts = map_cloud().xyz;
  std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<Eigen::Vector3d> q(n);
  for (auto& p : q) p = pts[pick(rng)] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  return q;
}

// Baseline: the obvious single-threaded std::map<voxel, sums> implementation.
PointCloud voxel_map_baseline(const PointCloud& c, double voxel_m) {
  struct Acc { Eigen::Vector3d s = Eigen::Vector3d::Zero(); double i = 0; size_t n = 0; };
  std::map<std::tuple<int64_t, int64_t, int64_t>, Acc> grid;
  for (size_t k = 0; k < c.size(); ++k) {
    const auto& p = c.xyz[k];
    Acc& a = grid[{static_cast<int64_t>(std::floor(p.x() / voxel_m)), static_cast<int64_t>(std::floor(p.y() / voxel_m)),
                   static_cast<int64_t>(std::floor(p.z() / voxel_m))}];
    a.s += p;
    a.i += c.intensity[k];
    ++a.n;
  }
  PointCloud out;
  for (const auto& [key, a] : grid) {
    out.xyz.push_back(a.s / static_cast<double>(a.n));
    out.intensity.push_back(static_cast<float>(a.i / static_cast<double>(a.n)));
  }
  return out;
}

void BM_VoxelMapBaseline(benchmark::State& st) {
  const PointCloud& c = map_cloud();
  size_t m = 0;
  for (auto _ : st) m = voxel_map_baseline(c, 0.1).size();
  st.counters["voxels"] = static_cast<double>(m);
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations() * c.size()));
}
BENCHMARK(BM_VoxelMapBaseline)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_VoxelDownsample(benchmark::State& st) {
  const PointCloud& c = map_cloud();
  const int threads = static_cast<int>(st.range(0));
  size_t m = 0;
  for (auto _ : st) m = voxel_downsample(c, 0.1, threads).size();
  st.counters["voxels"] = static_cast<double>(m);
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations() * c.size()));
}
BENCHMARK(BM_VoxelDownsample)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_KdTreeBuild(benchmark::State& st) {
  const PointCloud& c = map_cloud();
  for (auto _ : st) {
    KdTree tree(c.xyz);
    benchmark::DoNotOptimize(tree.size());
  }
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations() * c.size()));
}
BENCHMARK(BM_KdTreeBuild)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_KdTreeNearest(benchmark::State& st) {
  static const KdTree tree(map_cloud().xyz);
  const auto q = queries(100000);
  double sum = 0.0;
  for (auto _ : st) {
    for (const auto& p : q) {
      size_t i;
      double d2;
      tree.nearest(p, &i, &d2);
      sum += d2;
    }
  }
  benchmark::DoNotOptimize(sum);
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations() * q.size()));
}
BENCHMARK(BM_KdTreeNearest)->Unit(benchmark::kMillisecond)->UseRealTime();

// Leaf-size sweep with nanoflann directly (same adaptor layout as KdTree): build + 100k 1-NN.
struct Adaptor {
  const std::vector<Eigen::Vector3d>& pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(size_t i, size_t d) const { return pts[i][static_cast<Eigen::Index>(d)]; }
  template <class B> bool kdtree_get_bbox(B&) const { return false; }
};
using Nano = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor>, Adaptor, 3, size_t>;

void BM_LeafSizeQuery(benchmark::State& st) {
  const Adaptor a{map_cloud().xyz};
  const Nano index(3, a, nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<size_t>(st.range(0))));
  const auto q = queries(100000);
  double sum = 0.0;
  for (auto _ : st) {
    for (const auto& p : q) {
      size_t i;
      double d2;
      index.knnSearch(p.data(), 1, &i, &d2);
      sum += d2;
    }
  }
  benchmark::DoNotOptimize(sum);
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations() * q.size()));
}
BENCHMARK(BM_LeafSizeQuery)->Arg(4)->Arg(8)->Arg(12)->Arg(16)->Arg(24)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_LeafSizeBuild(benchmark::State& st) {
  const Adaptor a{map_cloud().xyz};
  for (auto _ : st) {
    const Nano index(3, a, nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<size_t>(st.range(0))));
    benchmark::DoNotOptimize(&index);
  }
}
BENCHMARK(BM_LeafSizeBuild)->Arg(4)->Arg(12)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
