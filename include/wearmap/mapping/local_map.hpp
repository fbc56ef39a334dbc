#pragma once
// The registration target of the odometry, one interface for the paper's two strategies:
//  scan-to-map  NDT: an NdtMap in the world frame updated incrementally with each accepted sweep
//               (NdtMap::add, never rebuilt), plus a coarser one for retries and, with
//               ndt_fine_resolution_m, a finer one for a second stage from the first's result
//               (the 1 m Gaussians blur walls, corners and door frames together; 0.5 m ones
//               separate them, but their basin is too narrow to start from the motion guess);
//               optionally bounded around the wearer (local_map_radius_m). ICP: a voxel-hashed point map, the target
//               being built from the map points near the wearer each sweep.
//  scan-to-scan the previous accepted sweep only (poses chained).
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "wearmap/mapping/config.hpp"
#include "wearmap/registration/settings.hpp"

namespace wearmap {

class LocalMap {
 public:
  explicit LocalMap(const RunConfig& config);
  ~LocalMap();

  bool empty() const;
  // Registers points_body from T_guess (world_body). prior.R_target_source is given as R_world_body
  // (converted to the previous sweep's frame in scan-to-scan).
  // coarse: the retry (coarser NDT map / wider ICP correspondence distance).
  // The result's T_target_source is always T_world_body.
  RegistrationResult align(const std::vector<Eigen::Vector3d>& points_body, const Eigen::Isometry3d& T_guess,
                           const RotationPrior& prior_world, bool coarse) const;
  void add(const std::vector<Eigen::Vector3d>& points_body, const Eigen::Isometry3d& T_world_body);
  size_t size() const;          // voxels (NDT) or points (ICP)
  size_t memory_bytes() const;  // approximate

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wearmap
