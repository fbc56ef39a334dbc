#pragma once
// Streaming point maps keyed by voxel: memory grows with the explored volume, not with the number
// of sweeps, so raw sweeps never have to be kept.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "wearmap/core/chunked_cloud.hpp"
#include "wearmap/core/point_cloud.hpp"

namespace wearmap {

// The output map: one centroid per voxel of edge voxel_m, with mean intensity, mean absolute time
// and the index of the first sweep that reached the voxel.
class CentroidVoxelMap {
 public:
  explicit CentroidVoxelMap(double voxel_m);
  ~CentroidVoxelMap();
  CentroidVoxelMap(CentroidVoxelMap&&) noexcept;
  CentroidVoxelMap& operator=(CentroidVoxelMap&&) noexcept;

  // points in the map frame; intensity may be empty; time_s absolute (seconds), one per point.
  void add(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& intensity,
           const std::vector<double>& time_s, uint32_t sweep);

  // add() in two steps, which may run on two threads: a Batcher reads the points (per point, the
  // hash of its voxel key and its offset from the voxel centre: the part of add() that needs no map),
  // add(batch) merges them. The batches of one map must come from one Batcher, in order; the result
  // is bit-identical to add() of the same points.
  struct Batch {
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // of the voxel keys: the Batcher's first point
    std::vector<uint64_t> hashes;                       // per point
    std::vector<float> offsets;                         // per point: x, y, z
    std::vector<float> intensity;                       // empty, or per point
    std::vector<double> time_s;                         // per point (absolute)
    uint32_t sweep = 0;
    size_t size() const { return hashes.size(); }
  };
  class Batcher {
   public:
    explicit Batcher(double voxel_m) : inv_(1.0 / voxel_m) {}
    // Fills out's origin, hashes and offsets (resized; out's other fields are the caller's).
    void prepare(const std::vector<Eigen::Vector3d>& points, Batch& out);

   private:
    double inv_;
    bool has_origin_ = false;
    Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  };
  void add(const Batch& batch);

  size_t size() const;  // voxels in memory (since the last spill)
  size_t memory_bytes() const;  // a spill keeps the memory (refilled): this is also its peak
  PointCloud cloud() const;  // deterministic order (first insertion); of the voxels in memory

  // A memory budget: when the records and their table reach budget_bytes, they are all written to
  // unnamed files in dir (exact partial sums) and the map goes on empty. 0: never.
  void set_spill(const std::filesystem::path& dir, size_t budget_bytes);
  size_t spills() const;
  size_t spilled_bytes() const;  // written so far
  // take_cloud as a ChunkedCloud: in memory when nothing was spilled (the same cloud), else the
  // spilled records merged voxel by voxel into a cloud on disk in dir (the same voxels and
  // attributes up to the float rounding of the sums; in the order of first insertion within each
  // of 1024 parts by the hash's top 10 bits). The map is left empty.
  ChunkedCloud take_chunked(int num_threads = 1, const Eigen::Isometry3d* T_dst_map = nullptr);
  // The same cloud (moved by T_dst_map when given: transform_in_place's arithmetic); the map is
  // left empty, its memory freed while the cloud is filled (the peak is about the larger of the
  // two, not their sum). num_threads >= 2: on two threads (the same cloud).
  PointCloud take_cloud(int num_threads = 1, const Eigen::Isometry3d* T_dst_map = nullptr);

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
