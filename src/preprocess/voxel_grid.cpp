// Voxel-grid downsampling, positions only (voxel_downsample_xyz): the block path. The sorted path
// with the attributes (voxel_downsample) and the shared helpers are in voxel_sort.cpp.
#include <algorithm>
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

// The positions-only path, in blocks of 8 x 8 x 8 voxels: (1) each point's block is found through
// a small open-addressing hash of the occupied blocks (a sweep at 5 cm has ~10x fewer blocks than
// points, and the same laser's next points mostly stay in the block: a direct-mapped cache of
// recent blocks answers most lookups); (2) a stable counting sort puts the point indices in block
// order (each block's points keep their index order); (3) each block's points are summed into a
// dense 512-voxel accumulator (16 KB: L1-resident) in index order, so every sum is the one the
// sorted runs give, bit for bit; (4) only the occupied voxels are radix-sorted by key. Before, a
// hash of every voxel sized by the points (1 MB at 5 cm) missed the L2 cache on most points.
struct XyzScratch {
  struct Slot {
    uint64_t key1;  // the block's key + 1 (0: empty)
    uint32_t id;    // the block's number, in order of first appearance
  };
  struct Acc {
    Eigen::Vector3d sum;
    uint32_t n;
  };
  std::vector<Slot> table;        // load <= 1/2; kept across calls (cleared through block_slot)
  std::vector<uint32_t> block_slot;  // per block: its table slot
  std::vector<uint64_t> block_key;   // per block: the key of its corner voxel
  std::vector<uint32_t> begin;       // per block: counts, then the end of its range in order
  std::vector<uint32_t> code;        // per point: block << 9 | voxel in block (kSkip: non-finite)
  std::vector<uint32_t> order;       // point indices in block order
  std::vector<uint16_t> local;       // their voxel in the block
  std::vector<Acc> acc = std::vector<Acc>(512, Acc{Eigen::Vector3d::Zero(), 0});
  std::vector<Eigen::Vector3d> centroid;  // per occupied voxel, in block order
  std::vector<Entry> voxels, tmp;
  Scratch fallback;
};

constexpr uint32_t kSkip = 0xFFFFFFFFu;

// floor_i64 for |x| <= 1e18 (the truncation is exact there): without its test for huge values.
inline int64_t floor_small(double x) {
  const int64_t i = static_cast<int64_t>(x);
  return i - (static_cast<double>(i) > x);
}
constexpr size_t kMaxBlockPoints = size_t{1} << 22;  // block numbers fit 23 bits beside 9 (kSkip apart)

void sorted_path(const std::vector<Eigen::Vector3d>& xyz, double voxel_m, Scratch& f, std::vector<Eigen::Vector3d>& out) {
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
}

}  // namespace

void voxel_downsample_xyz(const std::vector<Eigen::Vector3d>& xyz, double voxel_m, std::vector<Eigen::Vector3d>& out) {
  check_voxel(voxel_m);
  const double inv = 1.0 / voxel_m;
  out.clear();
  thread_local XyzScratch s_tls;
  XyzScratch& s = s_tls;  // bound once (see voxel_downsample)
  const size_t n = xyz.size();
  if (n >= kMaxBlockPoints) return sorted_path(xyz, voxel_m, s.fallback, out);  // a huge cloud (rare; same result)
  // Voxels are taken relative to the first finite point's, 21 bits per axis with a bias of 2^20
  // (no pass over the points for their extent first). A block's key is its voxels' key with the
  // low 3 bits of each field cleared.
  constexpr int64_t kBias = int64_t{1} << 20;
  constexpr uint64_t low3 = (uint64_t{7} << 42) | (uint64_t{7} << 21) | uint64_t{7};

  // (1) The block and the voxel in it of every point; points per block. The per-block arrays are
  // sized for the worst case (a block per point) so the loop writes through plain pointers.
  if (s.table.empty()) s.table.assign(1024, XyzScratch::Slot{0, 0});
  if (s.code.size() < n) s.code.resize(n), s.begin.resize(n), s.block_key.resize(n), s.block_slot.resize(n);
  uint32_t* code = s.code.data();
  uint32_t* count = s.begin.data();
  uint64_t* block_key = s.block_key.data();
  uint32_t* block_slot = s.block_slot.data();
  uint32_t nb = 0;
  size_t n_finite = 0;
  bool far = false;  // a point too far from the first (or from the origin) for this path
  Voxel anchor{0, 0, 0};
  XyzScratch::Slot* table = s.table.data();
  size_t mask = s.table.size() - 1;
  int shift = 64 - __builtin_ctzll(s.table.size());
  constexpr int kRecentBits = 6;
  XyzScratch::Slot recent[size_t{1} << kRecentBits] = {};
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = xyz[i];
    // voxel_of(p, inv) with the finiteness and range tests folded into one (NaN fails it too).
    const double qx = p.x() * inv, qy = p.y() * inv, qz = p.z() * inv;
    if (!(std::abs(qx) <= 1e18 && std::abs(qy) <= 1e18 && std::abs(qz) <= 1e18)) {
      if (!p.allFinite()) {
        code[i] = kSkip;
        continue;
      }
      far = true;  // the sorted path names it (scan_extent)
      break;
    }
    const Voxel v = {floor_small(qx), floor_small(qy), floor_small(qz)};
    if (n_finite++ == 0) anchor = {v[0] - kBias, v[1] - kBias, v[2] - kBias};
    const uint64_t ux = uint64_t(v[0] - anchor[0]), uy = uint64_t(v[1] - anchor[1]), uz = uint64_t(v[2] - anchor[2]);
    if ((ux | uy | uz) >> 21) {  // 2^20 voxels or more from the first point: a huge extent
      far = true;
      break;
    }
    const uint64_t block = ((ux << 42) | (uy << 21) | uz) & ~low3;
    const uint32_t in_block = static_cast<uint32_t>(((ux & 7) << 6) | ((uy & 7) << 3) | (uz & 7));
    const uint64_t mixed = (block + 1) * 0x9E3779B97F4A7C15ULL;  // Fibonacci hashing
    XyzScratch::Slot& r = recent[mixed >> (64 - kRecentBits)];
    if (r.key1 != block + 1) {
      size_t h = static_cast<size_t>(mixed >> shift);
      while (table[h].key1 != 0 && table[h].key1 != block + 1) h = (h + 1) & mask;
      if (table[h].key1 == 0) {
        if (2 * (nb + 1) > s.table.size()) {  // grow: rehash the blocks so far, then look again
          s.table.assign(2 * s.table.size(), XyzScratch::Slot{0, 0});
          table = s.table.data();
          mask = s.table.size() - 1;
          shift = 64 - __builtin_ctzll(s.table.size());
          for (uint32_t b = 0; b < nb; ++b) {
            size_t g = static_cast<size_t>(((block_key[b] + 1) * 0x9E3779B97F4A7C15ULL) >> shift);
            while (table[g].key1 != 0) g = (g + 1) & mask;
            table[g] = {block_key[b] + 1, b};
            block_slot[b] = static_cast<uint32_t>(g);
          }
          h = static_cast<size_t>(mixed >> shift);
          while (table[h].key1 != 0) h = (h + 1) & mask;
        }
        table[h] = {block + 1, nb};
        block_key[nb] = block, block_slot[nb] = static_cast<uint32_t>(h), count[nb] = 0;
        ++nb;
      }
      r = table[h];
    }
    ++count[r.id];
    code[i] = (r.id << 9) | in_block;
  }
  for (size_t b = 0; b < nb; ++b) table[block_slot[b]].key1 = 0;  // the table is empty again
  if (far) return sorted_path(xyz, voxel_m, s.fallback, out);  // huge extents (rare; same result) or the error
  if (n_finite == 0) return;

  // (2) Stable counting sort of the point indices by block.
  uint32_t* end = count;  // count[b], then the start, then (after the scatter) the end of block b
  uint32_t sum = 0;
  for (size_t b = 0; b < nb; ++b) sum += std::exchange(end[b], sum);
  if (s.order.size() < n_finite) s.order.resize(n_finite), s.local.resize(n_finite);
  uint32_t* order = s.order.data();
  uint16_t* local = s.local.data();
  for (size_t i = 0; i < xyz.size(); ++i) {
    const uint32_t c = code[i];
    if (c == kSkip) continue;
    const uint32_t j = end[c >> 9]++;
    order[j] = static_cast<uint32_t>(i);
    local[j] = static_cast<uint16_t>(c & 511);
  }

  // (3) Per block, the sums of its voxels in index order; the occupied voxels' keys. At most one
  // voxel per point: the outputs are sized for that.
  if (s.centroid.size() < n_finite) s.centroid.resize(n_finite);
  Eigen::Vector3d* centroid = s.centroid.data();
  std::vector<Entry>& voxels = s.voxels;
  voxels.clear();
  size_t m = 0;
  XyzScratch::Acc* acc = s.acc.data();
  uint16_t touched[513];  // the block's 512 voxels + 1: the list below writes one past its end
  for (uint32_t b = 0, j = 0; b < nb; ++b) {
    int nt = 0;
    for (; j < end[b]; ++j) {
      XyzScratch::Acc& a = acc[local[j]];
      // A voxel's first point lists it: without a branch (at 5 cm about every second point is a
      // voxel's first, so that branch mispredicted on a good part of them).
      touched[nt] = local[j];
      nt += a.n == 0;
      a.sum += xyz[order[j]];
      ++a.n;
    }
    for (int t = 0; t < nt; ++t) {
      const uint16_t l = touched[t];
      XyzScratch::Acc& a = acc[l];
      voxels.push_back({block_key[b] | (uint64_t(l >> 6) << 42) | (uint64_t((l >> 3) & 7) << 21) | uint64_t(l & 7), m});
      centroid[m++] = a.sum / static_cast<double>(a.n);
      a = {Eigen::Vector3d::Zero(), 0};
    }
  }

  // (4) The centroids in voxel order (keys are unique: the order of the sorted runs), sorted on
  // keys repacked with just the bits each axis spans (x, then y, then z: the same order).
  uint64_t lo[3] = {~uint64_t{0}, ~uint64_t{0}, ~uint64_t{0}}, hi[3] = {0, 0, 0};
  for (const Entry& e : voxels)
    for (int a = 0; a < 3; ++a) {
      const uint64_t f = (e.key >> (42 - 21 * a)) & 0x1FFFFF;
      lo[a] = std::min(lo[a], f), hi[a] = std::max(hi[a], f);
    }
  const int bx = bit_width(int64_t(hi[0] - lo[0])), by = bit_width(int64_t(hi[1] - lo[1])),
            bz = bit_width(int64_t(hi[2] - lo[2]));
  for (Entry& e : voxels)
    e.key = ((((e.key >> 42) & 0x1FFFFF) - lo[0]) << (by + bz)) | ((((e.key >> 21) & 0x1FFFFF) - lo[1]) << bz) |
            ((e.key & 0x1FFFFF) - lo[2]);
  radix_sort(s.voxels, s.tmp, bx + by + bz);
  out.resize(m);
  for (size_t r = 0; r < m; ++r) out[r] = centroid[s.voxels[r].index];
  if (s.code.size() > (size_t{1} << 21) || s.table.size() > (size_t{1} << 20)) s = XyzScratch{};  // a one-off huge cloud does not pin its memory
}

}  // namespace wearmap
