// One-call registration: builds the target for the method (and NDT's coarse levels), then aligns.
#include <algorithm>
#include <chrono>

#include "wearmap/core/error.hpp"
#include "wearmap/registration/registration.hpp"

namespace wearmap {

static double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

RegistrationResult align(const std::vector<Eigen::Vector3d>& target, const std::vector<Eigen::Vector3d>& source,
                         const Eigen::Isometry3d& T_init, const RegistrationSettings& s, double* target_ms) {
  double build_ms = 0.0, align_ms = 0.0;
  RegistrationResult res;
  if (s.method == RegistrationMethod::Ndt) {
    // Coarse to fine: each level starts from the previous level's estimate.
    std::vector<double> levels = s.coarse_resolutions_m;
    levels.push_back(s.resolution_m);
    Eigen::Isometry3d T = T_init;
    int iterations = 0;
    for (size_t l = 0; l < levels.size(); ++l) {
      auto t0 = std::chrono::steady_clock::now();
      NdtMap map({levels[l], s.min_points_per_voxel, s.eigen_clamp_ratio});
      map.add(target, s.num_threads);
      build_ms += ms_since(t0);
      // A coarse level only has to bring the estimate into the next level's basin; its cost is
      // rough (few, wide voxels), so its step thresholds scale with its resolution.
      RegistrationSettings level = s;
      if (l + 1 < levels.size()) {
        level.translation_eps_m = std::max(s.translation_eps_m, 0.005 * levels[l]);
        level.rotation_eps_rad = std::max(s.rotation_eps_rad, 5e-4 * levels[l]);
      }
      res = align_ndt(map, source, T, level);
      T = res.T_target_source;
      iterations += res.iterations;
      align_ms += res.time_ms;
    }
    res.iterations = iterations;  // total; converged/score/H are those of the finest level
  } else {
    auto t0 = std::chrono::steady_clock::now();
    IcpTarget icp(target, s.method == RegistrationMethod::PointToPlane, s.normal_neighbors, s.num_threads);
    build_ms = ms_since(t0);
    res = align_icp(icp, source, T_init, s);
    align_ms = res.time_ms;
  }
  res.time_ms = align_ms;
  if (target_ms) *target_ms = build_ms;
  return res;
}

}  // namespace wearmap
