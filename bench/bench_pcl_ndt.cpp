// PCL 1.13's NDT against wearmap's NDT on the SAME input (issue #3), built only with
// -DWEARMAP_BENCH_PCL=ON (never in CI): hdl32 pair, both clouds voxel-downsampled to 0.1 m by
// wearmap's voxel_downsample (PCL gets a copy of exactly these points), resolution 1.0 m, identity
// initial guess, 1 thread. PCL: step size 0.1, min 5 points per voxel (= wearmap's), eigenvalue
// clamp 0.01 (both defaults), outlier ratio 0.55 (both defaults).
//
// PCL 1.13 stops when the SQUARED translation of a step is <= transformation_epsilon (default 0.1,
// i.e. 0.32 m) and its More-Thuente step is capped at step_size (0.1 m): with the default epsilon it
// stops after one step and reports hasConverged() (PCL issue #5827). hasConverged() is also true
// when max_iterations is hit, so "converged" below means: stopped before the cap.
//
// Counters: iterations, stopped_before_cap (1/0), err_cm / err_deg against relative.txt
// (T_target_source, itself ~2 cm uncertain). After the run a summary prints the PCL / wearmap CPU
// ratios of the medians (or of the single runs without repetitions).
// `bench_pcl_ndt --sweep` instead prints PCL's result for a grid of epsilons, iteration caps and
// min points per voxel (one run each), to find where the result stops changing.
// PCL's ndt.hpp is a template instantiated here, i.e. compiled with this build's flags too.
#include <benchmark/benchmark.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/ndt.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "wearmap/core/pose.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/preprocess/filters.hpp"
#include "wearmap/registration/registration.hpp"

namespace {
using namespace wearmap;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using PclNdt = pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ>;

Cloud::Ptr to_pcl(const std::vector<Eigen::Vector3d>& pts) {
  Cloud::Ptr c(new Cloud);
  c->reserve(pts.size());
  for (const auto& p : pts) c->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
  return c;
}

struct Data {
  std::vector<Eigen::Vector3d> target, source;
  Cloud::Ptr pcl_target, pcl_source;
  Eigen::Isometry3d T_ref;  // relative.txt: T_target_source
};
const Data& data() {
  static const Data d = [] {
    const std::string dir = std::string(WEARMAP_SHARED_DATA) + "/hdl32-pair/";
    Data d;
    d.target = voxel_downsample(read_cloud(dir + "251370668.pcd"), 0.1).xyz;
    d.source = voxel_downsample(read_cloud(dir + "251371071.pcd"), 0.1).xyz;
    d.pcl_target = to_pcl(d.target);
    d.pcl_source = to_pcl(d.source);
    std::ifstream f(dir + "relative.txt");
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; ++i) f >> M(i / 4, i % 4);
    if (!f) throw std::runtime_error(dir + "relative.txt: unreadable");
    d.T_ref = orthonormalized(M);
    return d;
  }();
  return d;
}

void set_errors(benchmark::State& st, const Eigen::Isometry3d& T) {
  st.counters["err_cm"] = 100.0 * translation_error_m(T, data().T_ref);
  st.counters["err_deg"] = rotation_error_deg(T, data().T_ref);
}

// PCL settings. eps_exp: transformation epsilon = 10^-eps_exp; 0 = PCL's default (0.1) untouched.
void configure(PclNdt& ndt, int eps_exp, int max_iter, int min_points = 5) {
  ndt.setMinPointPerVoxel(min_points);  // before setResolution / setInputTarget (ndt.h)
  ndt.setResolution(1.0f);
  ndt.setStepSize(0.1);
  if (eps_exp > 0) ndt.setTransformationEpsilon(std::pow(10.0, -eps_exp));
  ndt.setMaximumIterations(max_iter);
}

struct PclResult {
  Eigen::Isometry3d T;
  int iterations;
  bool converged;
};
PclResult pcl_align(PclNdt& ndt, const Eigen::Matrix4f& guess = Eigen::Matrix4f::Identity()) {
  Cloud out;
  ndt.align(out, guess);
  return {orthonormalized(ndt.getFinalTransformation().cast<double>()), ndt.getFinalNumIteration(),
          ndt.hasConverged()};
}

void BM_WearmapNdtTargetBuild(benchmark::State& st) {
  for (auto _ : st) {
    NdtMap map({1.0, 5, 1e-2});
    map.add(data().target, 1);
    benchmark::DoNotOptimize(map.num_gaussians());
  }
}
BENCHMARK(BM_WearmapNdtTargetBuild)->Unit(benchmark::kMillisecond);

// setInputTarget builds PCL's voxel Gaussians and the kd-tree of their centroids.
void BM_PclNdtTargetBuild(benchmark::State& st) {
  for (auto _ : st) {
    PclNdt ndt;
    configure(ndt, 0, 35);
    ndt.setInputTarget(data().pcl_target);
    benchmark::DoNotOptimize(ndt.getResolution());
  }
}
BENCHMARK(BM_PclNdtTargetBuild)->Unit(benchmark::kMillisecond);

// As bench_registration's BM_NdtAlign (default settings, single level, 1 thread).
void BM_WearmapNdtAlign(benchmark::State& st) {
  NdtMap map({1.0, 5, 1e-2});
  map.add(data().target);
  RegistrationSettings s;
  s.neighbors = int(st.range(0));
  s.num_threads = 1;
  RegistrationResult r;
  for (auto _ : st) {
    r = align_ndt(map, data().source, Eigen::Isometry3d::Identity(), s);
    benchmark::DoNotOptimize(r.T_target_source);
  }
  st.counters["iterations"] = r.iterations;
  st.counters["stopped_before_cap"] = r.converged;
  set_errors(st, r.T_target_source);
}
BENCHMARK(BM_WearmapNdtAlign)->ArgName("neighbors")->Arg(1)->Arg(7)->Unit(benchmark::kMillisecond);

// Converging epsilon 10^-kEpsExp, found with --sweep (see BENCHMARK.md).
constexpr int kEpsExp = 6;

void BM_PclNdtAlign(benchmark::State& st) {
  PclNdt ndt;
  configure(ndt, int(st.range(0)), int(st.range(1)));
  ndt.setInputTarget(data().pcl_target);
  ndt.setInputSource(data().pcl_source);
  PclResult r{};
  for (auto _ : st) {
    r = pcl_align(ndt);
    benchmark::DoNotOptimize(r.T);
  }
  st.counters["iterations"] = r.iterations;
  st.counters["stopped_before_cap"] = r.iterations < int(st.range(1));
  st.counters["hasConverged"] = r.converged;
  set_errors(st, r.T);
}
// (a) PCL's defaults (epsilon 0.1, 35 iterations); (b) the converging epsilon found by --sweep;
// (c) 1e-10: the result no longer changes (one more iteration), for the cost of going further.
BENCHMARK(BM_PclNdtAlign)->ArgNames({"eps_exp", "max_iter"})->Args({0, 35})->Args({kEpsExp, 35})
    ->Args({10, 35})->Unit(benchmark::kMillisecond);

double cpu_ms() { return 1e3 * double(std::clock()) / CLOCKS_PER_SEC; }

int sweep() {
  std::printf("PCL NDT sweep (1 run each), %zu source / %zu target points\n", data().source.size(),
              data().target.size());
  std::printf("eps max_iter min_points init iterations hasConverged err_cm err_deg score_per_point cpu_ms\n");
  struct Row { int max_iter, eps_exp, min_points; bool from_ref; };
  std::vector<Row> rows;
  for (int max_iter : {35, 100, 300})
    for (int eps_exp : {0, 2, 3, 4, 5, 6, 8, 10}) rows.push_back({max_iter, eps_exp, 5, false});
  for (int eps_exp : {0, 6, 10}) rows.push_back({35, eps_exp, 6, false});  // PCL's default min points
  for (int min_points : {5, 6}) rows.push_back({35, 6, min_points, true});  // started at relative.txt
  for (const auto& [max_iter, eps_exp, min_points, from_ref] : rows) {
    PclNdt ndt;
    configure(ndt, eps_exp, max_iter, min_points);
    ndt.setInputTarget(data().pcl_target);
    ndt.setInputSource(data().pcl_source);
    const double t0 = cpu_ms();
    const PclResult r = pcl_align(ndt, from_ref ? Eigen::Matrix4f(data().T_ref.matrix().cast<float>())
                                                : Eigen::Matrix4f::Identity());
    const double t1 = cpu_ms();
    std::printf("%-6s %4d %d %-3s %4d %d %8.4f %8.5f %8.5f %8.1f\n",
                eps_exp ? ("1e-" + std::to_string(eps_exp)).c_str() : "0.1", max_iter, min_points,
                from_ref ? "ref" : "id", r.iterations, int(r.converged),
                100.0 * translation_error_m(r.T, data().T_ref), rotation_error_deg(r.T, data().T_ref),
                ndt.getTransformationProbability(), t1 - t0);
  }
  return 0;
}

// Console output as usual, plus the CPU times of the medians (or single runs) for the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  RatioReporter() : ConsoleReporter(OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const bool single = r.run_type == Run::RT_Iteration && r.repetitions <= 1;
      if (single || (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median"))
        cpu_[r.run_name.str()] = r.GetAdjustedCPUTime();
    }
  }
  void print_ratios() const {
    auto get = [&](const std::string& n) { auto it = cpu_.find(n); return it == cpu_.end() ? NAN : it->second; };
    std::printf("\nPCL / wearmap, CPU time (medians):\n");
    std::printf("  target build: %.2f\n", get("BM_PclNdtTargetBuild") / get("BM_WearmapNdtTargetBuild"));
    for (const auto& [name, t] : cpu_) {
      if (name.rfind("BM_PclNdtAlign", 0) != 0) continue;
      std::printf("  %s: %.1f x wearmap DIRECT1, %.1f x wearmap DIRECT7\n", name.c_str(),
                  t / get("BM_WearmapNdtAlign/neighbors:1"), t / get("BM_WearmapNdtAlign/neighbors:7"));
    }
  }

 private:
  std::map<std::string, double> cpu_;
};

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--sweep") == 0) return sweep();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;  // no colour codes: the output is pasted into BENCHMARK.md
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratios();
  benchmark::Shutdown();
  return 0;
}
