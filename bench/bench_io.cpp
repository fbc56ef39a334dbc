// Point-cloud I/O throughput against baselines measured in the same run: reading a file with one
// fread (the floor for any reader), and writing the same number of bytes with one fwrite.
// Bytes/s are file bytes. Run: bench_io --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "wearmap/io/cloud_io.hpp"

namespace {
namespace fs = std::filesystem;

const fs::path& dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("wearmap-bench-io-" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

// 1M points like a VLP-16 sweep stack: xyz within 100 m, intensity, ring, time.
const wearmap::PointCloud& synthetic() {
  static const wearmap::PointCloud c = [] {
    wearmap::PointCloud p;
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-100.f, 100.f);
    for (size_t i = 0; i < 1000000; ++i) {
      p.xyz.emplace_back(u(rng), u(rng), u(rng) * 0.1f);
      p.intensity.push_back(static_cast<float>(rng() % 256));
      p.ring.push_back(static_cast<uint16_t>(i % 16));
      p.time.push_back(1e-6 * static_cast<double>(i % 100000));
    }
    return p;
  }();
  return c;
}

fs::path file(const std::string& name, const std::string& encoding) {
  const fs::path p = dir() / name;
  if (!fs::exists(p)) {
    wearmap::WriteOptions o;
    o.encoding = encoding;
    wearmap::write_cloud(p, synthetic(), o);
  }
  return p;
}

const fs::path kHdl = fs::path(WEARMAP_SHARED_DATA) / "hdl32-pair" / "251370668.pcd";

void fread_all(benchmark::State& state, const fs::path& p) {
  const size_t size = fs::file_size(p);
  std::vector<char> buf(size);
  for (auto _ : state) {
    std::FILE* f = std::fopen(p.c_str(), "rb");
    const size_t got = std::fread(buf.data(), 1, size, f);
    std::fclose(f);
    benchmark::DoNotOptimize(got);
    benchmark::DoNotOptimize(buf.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * size));
}

void read_all(benchmark::State& state, const fs::path& p) {
  const size_t size = fs::file_size(p);
  for (auto _ : state) {
    wearmap::PointCloud c = wearmap::read_cloud(p);
    benchmark::DoNotOptimize(c.xyz.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * size));
}

void BM_Baseline_Fread_Synthetic1M(benchmark::State& s) { fread_all(s, file("s.pcd", "binary")); }
void BM_ReadPcdBinary_Synthetic1M(benchmark::State& s) { read_all(s, file("s.pcd", "binary")); }
void BM_ReadPcdCompressed_Synthetic1M(benchmark::State& s) { read_all(s, file("sc.pcd", "binary_compressed")); }
void BM_Baseline_Fread_Hdl32(benchmark::State& s) { fread_all(s, kHdl); }
void BM_ReadPcdBinary_Hdl32(benchmark::State& s) { read_all(s, kHdl); }

void BM_Baseline_Fwrite_Las1M(benchmark::State& state) {
  const size_t size = 375 + 30 * synthetic().size();
  const std::string bytes(size, 'x');
  const fs::path p = dir() / "raw.bin";
  for (auto _ : state) {
    std::FILE* f = std::fopen(p.c_str(), "wb");
    std::fwrite(bytes.data(), 1, size, f);
    std::fclose(f);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * size));
}

void BM_WriteLas6_1M(benchmark::State& state) {
  const auto& c = synthetic();
  const fs::path p = dir() / "w.las";
  for (auto _ : state) wearmap::write_cloud(p, c);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * fs::file_size(p)));
}

BENCHMARK(BM_Baseline_Fread_Synthetic1M)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadPcdBinary_Synthetic1M)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadPcdCompressed_Synthetic1M)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Baseline_Fread_Hdl32)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadPcdBinary_Hdl32)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Baseline_Fwrite_Las1M)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteLas6_1M)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(dir(), ec);
  return 0;
}
