#pragma once
// Streaming point maps keyed by voxel: memory grows with the explored volume, not with the number
// of sweeps, so raw sweeps never have to be kept.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "wearmap/core/point_cloud.hpp"

namespace wearmap {

// The output map: one centroid per voxel of edge voxel_m, with mean intensity, mean absolute time
// and the index of the first sweep that reached the voxel. Bricks of 8^3 voxels not touched by the
// last cold_after_adds add() calls are kept compacted (16 bytes a voxel: centroids to voxel/65534,
// 0.31 um at 2 cm; times to 1 us; intensity to 1/65535 of the brick's largest) and expanded again when
// a point lands in them (src/mapping/centroid_map.cpp).
class CentroidVoxelMap {
 public:
  explicit CentroidVoxelMap(double voxel_m, unsigned cold_after_adds = 64);
  ~CentroidVoxelMap();
  CentroidVoxelMap(CentroidVoxelMap&&) noexcept;
  CentroidVoxelMap& operator=(CentroidVoxelMap&&) noexcept;

  // points in the map frame; intensity may be empty; time_s absolute (seconds), one per point.
  void add(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& intensity,
           const std::vector<double>& time_s, uint32_t sweep);
  size_t size() const;
  size_t cold_voxels() const;  // voxels held in compacted bricks
  size_t memory_bytes() const;
  // Deterministic order: bricks in the order they were first reached, voxels by local index.
  PointCloud cloud() const;
  // The same points in that order, in clouds of at most max_points (a whole brick per cloud): the
  // map's files can be written without a whole PointCloud of it.
  void for_each_chunk(size_t max_points, const std::function<void(const PointCloud&)>& f) const;
  // The same cloud; the map is left empty, its memory freed while the cloud is filled (the peak
  // is about the larger of the two, not their sum).
  PointCloud take_cloud();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One representative point per voxel, bucketed by blocks so the points near a position are found
// without touching the whole map (ICP scan-to-map targets, evaluation fixed clouds).
class NearPointMap {
 public:
  NearPointMap(double voxel_m, double block_m = 8.0);
  ~NearPointMap();
  NearPointMap(NearPointMap&&) noexcept;
  NearPointMap& operator=(NearPointMap&&) noexcept;

  void add(const std::vector<Eigen::Vector3d>& points);
  // Points of the blocks within radius_m of center (block granularity: may return a bit more).
  std::vector<Eigen::Vector3d> near(const Eigen::Vector3d& center, double radius_m) const;
  size_t size() const;
  void clear();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wearmap
