#pragma once
// Internal to the preprocess part: the pieces both voxel-grid paths share. voxel_sort.cpp: the
// sorted path (voxel_downsample: (key, index) pairs radix-sorted, one run per voxel) and these
// helpers; voxel_grid.cpp: the positions-only hash path (voxel_downsample_xyz).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "wearmap/core/rounding.hpp"

namespace wearmap::voxel_internal {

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

[[gnu::always_inline]] inline Voxel voxel_of(const Eigen::Vector3d& p, double inv_voxel) {
  return {floor_i64(p.x() * inv_voxel), floor_i64(p.y() * inv_voxel), floor_i64(p.z() * inv_voxel)};
}

// Stable LSD radix sort of the entries by key, 11-bit digits: equal keys keep their (index)
// order, so the result is the (key, index) order a comparison sort would give. Digits above
// key_bits are all zero and skipped; so is a digit that every key shares.
void radix_sort(std::vector<Entry>& a, std::vector<Entry>& tmp, int key_bits);

int bit_width(int64_t range);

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
// Throws usage_error naming the first finite point too far from the origin for the voxel size.
Extent scan_extent(const std::vector<Eigen::Vector3d>& xyz, double voxel_m);

// s.entries sorted by (voxel, index) for the finite points.
void sorted_entries(const std::vector<Eigen::Vector3d>& xyz, double voxel_m, int num_threads, Scratch& s);
// The start of each voxel's run in s.entries, plus the end.
void find_runs(Scratch& s);
// usage_error unless voxel_m > 0 and finite.
void check_voxel(double voxel_m);

}  // namespace wearmap::voxel_internal
