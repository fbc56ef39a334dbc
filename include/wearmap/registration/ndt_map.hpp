#pragma once
// The NDT target: a hash map of cubic voxels, each keeping the sufficient statistics of its points
// (count, sum, sum of outer products) so that adding points updates only the touched voxels:
// scan-to-map stays O(sweep) per sweep, never O(map). A Gaussian (mean, regularized inverse
// covariance) is derived for voxels with at least min_points points.
#include <Eigen/Core>
#include <memory>
#include <vector>

namespace wearmap {

struct NdtMapSettings {
  double resolution_m = 1.0;
  int min_points_per_voxel = 5;
  double eigen_clamp_ratio = 1e-2;
};

class NdtMap {
 public:
  explicit NdtMap(const NdtMapSettings& settings = {});
  ~NdtMap();
  NdtMap(NdtMap&&) noexcept;
  NdtMap& operator=(NdtMap&&) noexcept;

  // Adds points given in the map frame; refreshes the Gaussians of the voxels they touch.
  void add(const std::vector<Eigen::Vector3d>& points_map, int num_threads = 1);
  // Bounded local map: drops voxels whose centre is farther than radius_m from center_map.
  size_t remove_outside(const Eigen::Vector3d& center_map, double radius_m);
  void clear();

  const NdtMapSettings& settings() const;
  size_t num_voxels() const;        // voxels holding any point
  size_t num_gaussians() const;     // voxels with a valid Gaussian
  size_t memory_bytes() const;      // approximate

  struct Impl;
  const Impl& impl() const { return *impl_; }  // for the registration factors

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace wearmap
