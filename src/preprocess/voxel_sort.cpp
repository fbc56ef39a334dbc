// Voxel-grid downsampling: one centroid per occupied voxel.
//
// Deterministic: (1) integer voxel coordinates are packed into a 64-bit key, (2) the (key, point
// index) pairs are radix-sorted (stable), so each voxel becomes one run ordered by point index,
// (3) every run is reduced independently in index order (in parallel for large clouds). The output
// order (by key) and every sum are therefore independent of num_threads.
#include "voxel_sort.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <limits>
#include <utility>

#include "wearmap/core/error.hpp"
#include "wearmap/preprocess/filters.hpp"

namespace wearmap {
namespace voxel_internal {
namespace {

template <typename F>
void run_in_arena(int num_threads, F&& f) {
  const int n = num_threads > 0 ? num_threads : tbb::info::default_concurrency();
  tbb::task_arena arena(n);
  arena.execute(f);
}

}  // namespace

void radix_sort(std::vector<Entry>& a, std::vector<Entry>& tmp, int key_bits) {
  constexpr int kDigit = 11;
  constexpr size_t kBuckets = size_t{1} << kDigit;
  const int passes = (key_bits + kDigit - 1) / kDigit;
  if (passes == 0 || a.size() < 2) return;
  std::vector<uint32_t> count(size_t(passes) * kBuckets, 0);
  for (const Entry& e : a)
    for (int p = 0; p < passes; ++p) ++count[size_t(p) * kBuckets + ((e.key >> (p * kDigit)) & (kBuckets - 1))];
  tmp.resize(a.size());
  for (int p = 0; p < passes; ++p) {
    uint32_t* c = count.data() + size_t(p) * kBuckets;
    if (c[(a[0].key >> (p * kDigit)) & (kBuckets - 1)] == a.size()) continue;  // one bucket: no-op
    uint32_t sum = 0;
    for (size_t b = 0; b < kBuckets; ++b) sum += std::exchange(c[b], sum);  // exclusive prefix sums
    for (const Entry& e : a) tmp[c[(e.key >> (p * kDigit)) & (kBuckets - 1)]++] = e;
    a.swap(tmp);
  }
}

int bit_width(int64_t range) { return range <= 0 ? 0 : 64 - __builtin_clzll(static_cast<uint64_t>(range)); }

Extent scan_extent(const std::vector<Eigen::Vector3d>& xyz, double voxel_m) {
  const double inv = 1.0 / voxel_m;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Extent e{Eigen::Vector3d(kInf, kInf, kInf), Eigen::Vector3d(-kInf, -kInf, -kInf)};
  for (size_t i = 0; i < xyz.size(); ++i) {
    const Eigen::Vector3d& p = xyz[i];
    if (!p.allFinite()) continue;
    ++e.n_finite;
    e.lo = e.lo.cwiseMin(p);
    e.hi = e.hi.cwiseMax(p);
  }
  // The range check on the extent (the largest |coordinate| is at lo or hi); the offending point
  // is looked for only when there is one.
  if (e.n_finite > 0 && (e.lo.cwiseAbs().cwiseMax(e.hi.cwiseAbs()) * inv).maxCoeff() > 1e18)
    for (size_t i = 0; i < xyz.size(); ++i)
      if (xyz[i].allFinite() && (xyz[i].cwiseAbs() * inv).maxCoeff() > 1e18)
        throw usage_error("voxel_downsample", "point " + std::to_string(i) +
                                                  " is too far from the origin for voxel size " +
                                                  std::to_string(voxel_m) + " m");
  return e;
}

// s.entries sorted by (voxel, index) for the finite points.
void sorted_entries(const std::vector<Eigen::Vector3d>& xyz, double voxel_m, int num_threads, Scratch& s) {
  const double inv = 1.0 / voxel_m;
  // Pass 1: finiteness, the range check and the extent.
  const Extent ext = scan_extent(xyz, voxel_m);
  const size_t n_finite = ext.n_finite;
  const Eigen::Vector3d &lo_p = ext.lo, &hi_p = ext.hi;
  std::vector<size_t>& finite = s.finite;
  const bool all_finite = n_finite == xyz.size();
  if (!all_finite) {
    finite.reserve(n_finite);
    for (size_t i = 0; i < xyz.size(); ++i)
      if (xyz[i].allFinite()) finite.push_back(i);
  }
  const auto index = [&](size_t j) { return all_finite ? j : finite[j]; };
  std::vector<Entry>& entries = s.entries;
  entries.resize(n_finite);
  if (n_finite == 0) return;
  const Voxel lo = voxel_of(lo_p, inv), hi = voxel_of(hi_p, inv);
  bool fits = true;
  for (int a = 0; a < 3; ++a) fits = fits && hi[a] - lo[a] < kAxisRange;
  if (fits) {
    // Packed with just the bits each axis needs (x, then y, then z: the lexicographic order of
    // the voxel triples), then radix-sorted: O(n), no comparisons (a comparison sort of the
    // 16-byte entries was ~10% of a whole `wearmap run`).
    const int bz = bit_width(hi[2] - lo[2]), by = bit_width(hi[1] - lo[1]), bx = bit_width(hi[0] - lo[0]);
    for (size_t j = 0; j < n_finite; ++j) {
      const size_t i = index(j);
      const Voxel v = voxel_of(xyz[i], inv);
      const uint64_t key = (uint64_t(v[0] - lo[0]) << (by + bz)) | (uint64_t(v[1] - lo[1]) << bz) | uint64_t(v[2] - lo[2]);
      entries[j] = {key, i};
    }
    radix_sort(entries, s.tmp, bx + by + bz);
    return;
  }
  // Fallback for extents beyond 2^21 voxels per axis: sort by the full voxel coordinates, which
  // gives the same (lexicographic) order as the packed keys would.
  std::vector<std::pair<Voxel, size_t>> full(n_finite);
  for (size_t j = 0; j < n_finite; ++j) full[j] = {voxel_of(xyz[index(j)], inv), index(j)};
  run_in_arena(num_threads, [&] { tbb::parallel_sort(full.begin(), full.end()); });
  uint64_t rank = 0;
  for (size_t j = 0; j < full.size(); ++j) {
    if (j > 0 && full[j].first != full[j - 1].first) ++rank;
    entries[j] = {rank, full[j].second};
  }
}

// The start of each voxel's run in s.entries, plus the end.
void find_runs(Scratch& s) {
  const std::vector<Entry>& entries = s.entries;
  for (size_t j = 0; j < entries.size(); ++j)
    if (j == 0 || entries[j].key != entries[j - 1].key) s.run_begin.push_back(j);
  s.run_begin.push_back(entries.size());
}

void check_voxel(double voxel_m) {
  if (!(voxel_m > 0.0) || !std::isfinite(voxel_m))
    throw usage_error("voxel_downsample", "voxel size must be > 0 m, got " + std::to_string(voxel_m));
}
}  // namespace voxel_internal

using namespace voxel_internal;

PointCloud voxel_downsample(const PointCloud& cloud, double voxel_m, int num_threads) {
  check_voxel(voxel_m);
  cloud.check_consistent();
  thread_local Scratch scratch_tls;
  Scratch& scratch = scratch_tls;  // bound once: each thread_local access is a __tls_get_addr call
  scratch.clear();
  sorted_entries(cloud.xyz, voxel_m, num_threads, scratch);
  find_runs(scratch);
  const std::vector<Entry>& entries = scratch.entries;
  const std::vector<size_t>& run_begin = scratch.run_begin;
  const size_t m = run_begin.size() - 1;

  PointCloud out;
  out.xyz.resize(m);
  if (cloud.has_intensity()) out.intensity.resize(m);
  if (cloud.has_ring()) out.ring.resize(m);
  if (cloud.has_time()) out.time.resize(m);
  if (cloud.has_sweep()) out.sweep.resize(m);
  for (const auto& e : cloud.extra) out.extra.push_back({e.name, std::vector<double>(m)});

  const auto reduce = [&](size_t r) {
    const size_t b = run_begin[r], e = run_begin[r + 1];
    const double n = static_cast<double>(e - b);
    const size_t first = entries[b].index;  // lowest point index of the voxel
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double si = 0.0, st = 0.0;
    for (size_t j = b; j < e; ++j) {
      const size_t i = entries[j].index;
      sum += cloud.xyz[i];
      if (cloud.has_intensity()) si += cloud.intensity[i];
      if (cloud.has_time()) st += cloud.time[i];
    }
    out.xyz[r] = sum / n;
    if (cloud.has_intensity()) out.intensity[r] = static_cast<float>(si / n);
    if (cloud.has_time()) out.time[r] = st / n;
    if (cloud.has_ring()) out.ring[r] = cloud.ring[first];
    if (cloud.has_sweep()) out.sweep[r] = cloud.sweep[first];
    for (size_t f = 0; f < cloud.extra.size(); ++f) {
      double s = 0.0;
      for (size_t j = b; j < e; ++j) s += cloud.extra[f].values[entries[j].index];
      out.extra[f].values[r] = s / n;
    }
  };
  // A sweep (tens of thousands of points) is reduced in well under a millisecond: starting a
  // thread arena would cost more than it saves.
  constexpr size_t kParallelMin = 200000;
  if (num_threads == 1 || entries.size() < kParallelMin) {
    for (size_t r = 0; r < m; ++r) reduce(r);
  } else {
    run_in_arena(num_threads, [&] { tbb::parallel_for(size_t{0}, m, reduce); });
  }
  scratch.release_if_large();
  return out;
}

}  // namespace wearmap
