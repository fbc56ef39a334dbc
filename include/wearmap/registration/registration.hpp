#pragma once
// Registration front: NDT against an (incremental) NdtMap, ICP baselines against a kd-tree target,
// and a one-call helper that builds the target from points.
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "wearmap/registration/ndt_map.hpp"
#include "wearmap/registration/settings.hpp"

namespace wearmap {

// NDT (Magnusson 2009) of source points (source frame) against target (target frame), from T_init
// = initial T_target_source. Multi-resolution levels in settings.coarse_resolutions_m build their
// own coarse maps from the target's points only in align(); here the given map is used as is.
// With 7/27 neighbours and a large source, a thinned warm-up runs first (settings.warmup_points);
// the result's iterations and time_ms include it, everything else is the full cloud's.
RegistrationResult align_ndt(const NdtMap& target, const std::vector<Eigen::Vector3d>& source,
                             const Eigen::Isometry3d& T_init, const RegistrationSettings& settings);

// Smallest / largest eigenvalue of the translation block of a registration Hessian (tangent order
// [rotation, translation]): ~0 when a direction of motion is unconstrained (along a featureless
// corridor, in a single plane), ~0.1-1 in a room; 0 for a non-finite block or no curvature.
double translation_conditioning(const Eigen::Matrix<double, 6, 6>& H);

// Target for the ICP baselines: points + kd-tree (+ normals for point-to-plane).
class IcpTarget {
 public:
  IcpTarget(const std::vector<Eigen::Vector3d>& points, bool with_normals, int normal_neighbors = 10,
            int num_threads = 1);
  ~IcpTarget();
  IcpTarget(IcpTarget&&) noexcept;
  IcpTarget& operator=(IcpTarget&&) noexcept;
  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

RegistrationResult align_icp(const IcpTarget& target, const std::vector<Eigen::Vector3d>& source,
                             const Eigen::Isometry3d& T_init, const RegistrationSettings& settings);

// Builds the target for settings.method (and coarse levels), then aligns. target_ms receives the
// target build time.
RegistrationResult align(const std::vector<Eigen::Vector3d>& target, const std::vector<Eigen::Vector3d>& source,
                         const Eigen::Isometry3d& T_init, const RegistrationSettings& settings,
                         double* target_ms = nullptr);

}  // namespace wearmap
