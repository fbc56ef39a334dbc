#pragma once
// Nearest-neighbour search over a fixed set of 3D points (nanoflann kd-tree behind a pimpl, so this
// header stays Eigen-only). The points are copied; queries are thread-safe.
#include <Eigen/Core>
#include <memory>
#include <utility>
#include <vector>

namespace wearmap {

class KdTree {
 public:
  explicit KdTree(const std::vector<Eigen::Vector3d>& points);  // throws on a non-finite point
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;

  size_t size() const;
  const Eigen::Vector3d& point(size_t i) const;
  // k nearest neighbours, closest first; returns how many were found (< k when size() < k).
  size_t knn(const Eigen::Vector3d& query, size_t k, size_t* indices, double* sq_distances) const;
  // Closest point; returns false when the tree is empty.
  bool nearest(const Eigen::Vector3d& query, size_t* index, double* sq_distance) const;
  // All points with distance < radius_m (strict), as (index, squared distance), closest first.
  std::vector<std::pair<size_t, double>> radius(const Eigen::Vector3d& query, double radius_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wearmap
