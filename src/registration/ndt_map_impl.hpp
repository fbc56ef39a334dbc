#pragma once
// NdtMap internals, shared with the NDT factor (private to src/registration).
//
// Layout for the hot loop: an open-addressing hash table of slots {packed voxel key, gaussian index}
// (16 bytes, linear probing, load <= 1/2) and a contiguous array of Gaussians {mean, upper triangle
// of the inverse covariance}. A lookup touches one or two slots and then one 72-byte Gaussian.
// The sufficient statistics (count, sum, sum of outer products; relative to the voxel centre so
// that large map coordinates do not cancel) live in a separate array the hot loop never reads.
// Each voxel also keeps the Gaussian indices of its 27 neighbours (kNeighborOffsets order, -1 for
// none), maintained incrementally, so that a 7- or 27-neighbour search costs one hash lookup.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "wearmap/core/rounding.hpp"
#include "wearmap/registration/ndt_map.hpp"

namespace wearmap {

struct NdtGaussian {
  Eigen::Vector3d mean;
  double icov[6];  // inverse covariance, upper triangle: xx xy xz yy yz zz
};

struct NdtVoxelStats {
  Eigen::Vector3i coord;
  int count = 0;
  int gaussian = -1;  // index into gaussians, -1 when count < min_points or degenerate
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();          // of (p - voxel centre)
  Eigen::Matrix3d sum_outer = Eigen::Matrix3d::Zero();    // of (p - c)(p - c)^T
};

struct NdtMap::Impl {
  static constexpr uint64_t kEmpty = ~uint64_t{0};
  struct Slot {
    uint64_t key = kEmpty;
    int32_t voxel = -1;
    int32_t gaussian = -1;
  };

  // [0] the voxel itself, [1..6] the face neighbours, [7..26] edges and corners.
  static const Eigen::Vector3i kNeighborOffsets[27];
  static int opposite_offset(int o);  // index of -kNeighborOffsets[o]
  using NeighborList = std::array<int32_t, 27>;

  NdtMapSettings settings;
  double inv_resolution = 1.0;
  std::vector<Slot> slots;  // size is a power of two
  uint64_t mask = 0;
  int shift = 64;
  std::vector<NdtVoxelStats> voxels;
  std::vector<NdtGaussian> gaussians;
  std::vector<NeighborList> neighbors;  // per voxel

  // 21 bits per axis: +-2^20 voxels (+-1048 km at 1 m, +-314 km at 0.3 m).
  static constexpr int kBias = 1 << 20;
  static bool in_range(const Eigen::Vector3i& c) {
    return (c.array() > -kBias).all() && (c.array() < kBias - 1).all();
  }
  static uint64_t pack(const Eigen::Vector3i& c) {
    return (uint64_t(c.x() + kBias) << 42) | (uint64_t(c.y() + kBias) << 21) | uint64_t(c.z() + kBias);
  }
  size_t home(uint64_t key) const { return size_t((key * 0x9E3779B97F4A7C15ull) >> shift); }

  // Voxel of p; coordinates beyond +-2^30 voxels (and NaN) come out as INT_MIN / INT_MAX, which
  // in_range rejects. An inline floor: std::floor is a libm call in the baseline x86-64 build.
  static int floor_int(double v) {
    if (!(std::abs(v) < 1073741824.0)) return v > 0 ? std::numeric_limits<int>::max() : std::numeric_limits<int>::min();
    return static_cast<int>(floor_i64(v));
  }
  Eigen::Vector3i coord_of(const Eigen::Vector3d& p) const {
    return {floor_int(p.x() * inv_resolution), floor_int(p.y() * inv_resolution), floor_int(p.z() * inv_resolution)};
  }
  Eigen::Vector3d centre_of(const Eigen::Vector3i& c) const {
    return (c.cast<double>().array() + 0.5) * settings.resolution_m;
  }

  // Packed key difference of a neighbour offset (no carries: keys stay inside the biased range).
  static uint64_t pack_offset(const Eigen::Vector3i& d) {
    return uint64_t((int64_t(d.x()) << 42) + (int64_t(d.y()) << 21) + int64_t(d.z()));
  }
  // Index of the Gaussian of voxel c, or -1 (no voxel, no Gaussian, or out of range).
  int find_gaussian(const Eigen::Vector3i& c) const { return in_range(c) ? find_gaussian_key(pack(c)) : -1; }
  int find_gaussian_key(uint64_t key) const {
    if (slots.empty()) return -1;
    for (size_t i = home(key);; i = (i + 1) & mask) {
      const Slot& s = slots[i];
      if (s.key == key) return s.gaussian;
      if (s.key == kEmpty) return -1;
    }
  }
  const Slot* find_slot(uint64_t key) const {
    if (slots.empty()) return nullptr;
    for (size_t i = home(key);; i = (i + 1) & mask) {
      const Slot& s = slots[i];
      if (s.key == key) return &s;
      if (s.key == kEmpty) return nullptr;
    }
  }
  Slot* find_slot(uint64_t key) { return const_cast<Slot*>(std::as_const(*this).find_slot(key)); }
  void fill_neighbors(size_t voxel);          // the voxel's list from 27 lookups
  // The voxel's Gaussian into the lists of its neighbours with index < below.
  void publish_gaussian(size_t voxel, size_t below);
  void rebuild_neighbors();
  int insert_voxel(const Eigen::Vector3i& c);  // returns the voxel index (new or existing)
  void rehash(size_t min_capacity);
  void refresh_gaussian(size_t voxel);
};

}  // namespace wearmap
