// Voxel-grid downsampling: one centroid per occupied voxel.
//
// Deterministic: (1) integer voxel coordinates are packed into a 64-bit key, (2) the (key, point
// index) pairs are radix-sorted (stable), so each voxel becomes one run ordered by point index,
// (3) every run is reduced independently in index order (in parallel for large clouds). The output
// order (by key) and every sum are therefore independent of num_threads.
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "wearmap/core/error.hpp"
#include "wearmap/core/rounding.hpp"
#include "wearmap/preprocess/filters.hpp"

namespace wearmap {
namespace {

using Voxel = std::array<int64_t, 3>;
// 21 bits per axis, voxel coordinates taken relative to the cloud's minimum voxel so georeferenced
// (UTM-sized) clouds still fit: 2^21 voxels = 209 km at 0.1 m.
constexpr int64_t kAxisBits = 21;
constexpr int64_t kAxisRange = int64_t{1} << kAxisBits;

struct Entry {
  uint64_t key;  // packed voxel (fast path) or rank of the voxel (fallback)
  size_t index;
  bool operator<(const Entry& o) const { return key != o.key ? key < o.key : index < o.index; }
};

template <typename F>
void run_in_arena(int num_threads, F&& f) {
  const int n = num_threads > 0 ? num_threads : tbb::info::default_concurrency();
  tbb::task_arena arena(n);
  arena.execute(f);
}

[[gnu::always_inline]] inline Voxel voxel_of(const Eigen::Vector3d& p, double inv_voxel) {
  return {floor_i64(p.x() * inv_voxel), floor_i64(p.y() * inv_voxel), floor_i64(p.z() * inv_voxel)};
}

// Stable LSD radix sort of the entries by key, 11-bit digits: equal keys keep their (index)
// order, so the result is the (key, index) order a comparison sort would give. Digits above
// key_bits are all zero and skipped; so is a digit that every key shares.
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

// Per-thread working memory, reused call after call: the pipeline downsamples several sweeps a
// second, and fresh buffers of this size come from (and go back to) the kernel each time, so
// every call paid its first-touch page faults again (more than the sort itself).
struct Scratch {
  std::vector<size_t> finite;  // the finite points' indices (filled only when some are not)
  std::vector<Entry> entries, tmp;
  std::vector<size_t> run_begin;
  void clear() { finite.clear(), entries.clear(), tmp.clear(), run_begin.clear(); }
  void release_if_large() {  // a one-off huge cloud does not pin its memory for the thread's life
    if (entries.capacity() > (size_t{1} << 21)) *this = Scratch{};
  }
};

// Finiteness, the range check and the extent of the finite points. The voxel of the smallest
// coordinate is the smallest voxel (floor(x * inv) is monotonic in x), so no voxel is computed here.
struct Extent {
  Eigen::Vector3d lo, hi;
  size_t n_finite = 0;
};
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

}  // namespace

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

namespace {

// The positions-only path: each point is accumulated into its voxel through a small open-addressing
// hash (in index order, so every sum is the one the sorted runs give), then only the occupied
// voxels are radix-sorted by key: at 0.2 m a sweep has ~5x fewer voxels than points, and the
// three scatter passes over all points of the sort are gone.
struct XyzScratch {
  struct Acc {
    Eigen::Vector3d sum;
    uint32_t n;
    uint32_t pos;  // its hash table entry (cleared after the call)
  };
  std::vector<uint64_t> table;  // key + 1 (0: empty) ...
  std::vector<uint32_t> slot;   // ... and the voxel's accumulator
  std::vector<Acc> acc;
  std::vector<Entry> voxels, tmp;
  Scratch fallback;
};

}  // namespace

void voxel_downsample_xyz(const std::vector<Eigen::Vector3d>& xyz, double voxel_m, std::vector<Eigen::Vector3d>& out) {
  check_voxel(voxel_m);
  const double inv = 1.0 / voxel_m;
  const Extent ext = scan_extent(xyz, voxel_m);
  const size_t n_finite = ext.n_finite;
  const Eigen::Vector3d &lo_p = ext.lo, &hi_p = ext.hi;
  out.clear();
  if (n_finite == 0) return;
  thread_local XyzScratch s_tls;
  XyzScratch& s = s_tls;  // bound once (see voxel_downsample)
  const Voxel lo = voxel_of(lo_p, inv), hi = voxel_of(hi_p, inv);
  bool fits = true;
  for (int a = 0; a < 3; ++a) fits = fits && hi[a] - lo[a] < kAxisRange;
  if (!fits) {  // huge extents: the sorted path (rare; same result)
    Scratch& f = s.fallback;
    f.clear();
    sorted_entries(xyz, voxel_m, 1, f);
    find_runs(f);
    out.resize(f.run_begin.size() - 1);
    for (size_t r = 0; r + 1 < f.run_begin.size(); ++r) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (size_t j = f.run_begin[r]; j < f.run_begin[r + 1]; ++j) sum += xyz[f.entries[j].index];
      out[r] = sum / static_cast<double>(f.run_begin[r + 1] - f.run_begin[r]);
    }
    f.release_if_large();
    return;
  }
  const int bz = bit_width(hi[2] - lo[2]), by = bit_width(hi[1] - lo[1]), bx = bit_width(hi[0] - lo[0]);
  size_t cap = 1024;
  while (cap < 2 * n_finite) cap *= 2;
  if (s.table.size() < cap) s.table.assign(cap, 0), s.slot.resize(cap);
  else cap = s.table.size();  // a larger table from an earlier call: empty again, as left
  const size_t mask = cap - 1;
  const int shift = 64 - __builtin_ctzll(cap);
  std::vector<XyzScratch::Acc>& acc = s.acc;
  acc.clear();
  uint64_t* table = s.table.data();
  uint32_t* slot = s.slot.data();
  // Consecutive points of a scan line often share a voxel (at 5 cm, two or three of them): that
  // voxel's accumulator is taken without the hash probe.
  uint64_t last_key = ~uint64_t{0};  // no key has all 64 bits set (at most 63 are used)
  XyzScratch::Acc* last = nullptr;
  for (size_t i = 0; i < xyz.size(); ++i) {
    const Eigen::Vector3d& p = xyz[i];
    if (!p.allFinite()) continue;
    const Voxel v = voxel_of(p, inv);
    const uint64_t key = (uint64_t(v[0] - lo[0]) << (by + bz)) | (uint64_t(v[1] - lo[1]) << bz) | uint64_t(v[2] - lo[2]);
    if (key == last_key) {
      last->sum += p;
      ++last->n;
      continue;
    }
    size_t h = static_cast<size_t>(((key + 1) * 0x9E3779B97F4A7C15ULL) >> shift);  // Fibonacci hashing
    while (table[h] != 0 && table[h] != key + 1) h = (h + 1) & mask;
    if (table[h] == 0) {
      table[h] = key + 1;
      slot[h] = static_cast<uint32_t>(acc.size());
      acc.push_back({Eigen::Vector3d::Zero(), 0, static_cast<uint32_t>(h)});
    }
    XyzScratch::Acc& a = acc[slot[h]];
    a.sum += p;
    ++a.n;
    last_key = key, last = &a;
  }
  const size_t m = s.acc.size();
  s.voxels.resize(m);
  for (size_t r = 0; r < m; ++r) {
    s.voxels[r] = {s.table[s.acc[r].pos] - 1, r};
    s.table[s.acc[r].pos] = 0;  // the table is empty again for the next call
  }
  radix_sort(s.voxels, s.tmp, bx + by + bz);  // keys are unique: the order of the sorted runs
  out.resize(m);
  for (size_t r = 0; r < m; ++r) {
    const XyzScratch::Acc& a = s.acc[s.voxels[r].index];
    out[r] = a.sum / static_cast<double>(a.n);
  }
  if (cap > (size_t{1} << 22)) s = XyzScratch{};  // a one-off huge cloud does not pin its memory
}

}  // namespace wearmap
