// Voxel-grid downsampling, positions only (voxel_downsample_xyz): the hash path. The sorted path
// with the attributes (voxel_downsample) and the shared helpers are in voxel_sort.cpp.
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "voxel_sort.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/preprocess/filters.hpp"

namespace wearmap {
using namespace voxel_internal;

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
  struct Slot {
    uint64_t key1;  // key + 1 (0: empty) ...
    uint64_t acc;   // ... and the voxel's accumulator: one cache line for both
  };
  std::vector<Slot> table;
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
  if (s.table.size() < cap) s.table.assign(cap, XyzScratch::Slot{0, 0});
  else cap = s.table.size();  // a larger table from an earlier call: empty again, as left
  const size_t mask = cap - 1;
  const int shift = 64 - __builtin_ctzll(cap);
  std::vector<XyzScratch::Acc>& acc = s.acc;
  acc.clear();
  XyzScratch::Slot* table = s.table.data();
  // A small direct-mapped cache (L1-resident) of recently used voxels in front of the table: the
  // points come in firing order (the 16 lasers interleaved), so the same laser's next points, a
  // few entries later, often fall in a voxel just used: ~half the points of a sweep at 5 cm hit it
  // and skip the probe into the table (hundreds of KB, out of L1/L2).
  constexpr int kRecentBits = 7;
  XyzScratch::Slot recent[size_t{1} << kRecentBits] = {};
  for (size_t i = 0; i < xyz.size(); ++i) {
    const Eigen::Vector3d& p = xyz[i];
    if (!p.allFinite()) continue;
    const Voxel v = voxel_of(p, inv);
    const uint64_t key = (uint64_t(v[0] - lo[0]) << (by + bz)) | (uint64_t(v[1] - lo[1]) << bz) | uint64_t(v[2] - lo[2]);
    const uint64_t mixed = (key + 1) * 0x9E3779B97F4A7C15ULL;  // Fibonacci hashing
    XyzScratch::Slot& r = recent[mixed >> (64 - kRecentBits)];
    if (r.key1 != key + 1) {
      size_t h = static_cast<size_t>(mixed >> shift);
      while (table[h].key1 != 0 && table[h].key1 != key + 1) h = (h + 1) & mask;
      if (table[h].key1 == 0) {
        table[h] = {key + 1, acc.size()};
        acc.push_back({Eigen::Vector3d::Zero(), 0, static_cast<uint32_t>(h)});
      }
      r = table[h];
    }
    XyzScratch::Acc& a = acc[r.acc];
    a.sum += p;
    ++a.n;
  }
  const size_t m = s.acc.size();
  s.voxels.resize(m);
  for (size_t r = 0; r < m; ++r) {
    s.voxels[r] = {s.table[s.acc[r].pos].key1 - 1, r};
    s.table[s.acc[r].pos].key1 = 0;  // the table is empty again for the next call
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
