// align_ndt: one NDT solve, or for 7/27 neighbours and large clouds a thinned warm-up first, with
// a fallback to the single solve when the result has a barely constrained translation.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <vector>

#include "ndt_stage.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/registration/registration.hpp"

namespace wearmap {

double translation_conditioning(const Eigen::Matrix<double, 6, 6>& H) {
  const Eigen::Matrix3d Ht = H.block<3, 3>(3, 3);
  if (!Ht.allFinite()) return 0.0;
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Ht, Eigen::EigenvaluesOnly).eigenvalues();
  return ev(2) > 0.0 ? std::max(ev(0), 0.0) / ev(2) : 0.0;
}

// The far-from-optimum iterations only have to find the basin: a thinned cloud (every k-th point,
// spatially uniform after a voxel filter) does that at a fraction of the cost, and the full cloud
// then refines from close by in two or three iterations (measured on the hdl32 pair: see
// BENCHMARK.md). Only for 7 and 27 neighbours: the 1-neighbour score has false minima ~0.3 deg
// from the true one next to it (it changes its voxel assignment discontinuously), and which one a
// solve ends in depends on its path. A 1-neighbour warm-up ended there from the identity start;
// from 180 random starts (+-0.5 m, +-5 deg) 17 ended there without a warm-up and 21 after a
// 7-neighbour one, so DIRECT1 keeps the single-stage path. For 7 neighbours: 2 of 180 without,
// 1 of 240 with the warm-up.
RegistrationResult align_ndt(const NdtMap& target, const std::vector<Eigen::Vector3d>& source,
                             const Eigen::Isometry3d& T_init, const RegistrationSettings& s) {
  if (s.warmup_points < 0) throw usage_error("warmup_points", "must be >= 0");
  const size_t stride = s.warmup_points > 0 ? source.size() / size_t(s.warmup_points) : 0;
  if (stride < 2 || s.max_iterations < 4 || s.neighbors == 1) return align_ndt_stage(target, source, T_init, s);
  if (!(s.warmup_eps_factor >= 1.0)) throw usage_error("warmup_eps_factor", "must be >= 1");
  std::vector<Eigen::Vector3d> thinned;
  thinned.reserve(source.size() / stride + 1);
  for (size_t i = 0; i < source.size(); i += stride) thinned.push_back(source[i]);
  RegistrationSettings warm = s;
  warm.translation_eps_m *= s.warmup_eps_factor;
  warm.rotation_eps_rad *= s.warmup_eps_factor;
  warm.max_iterations = s.max_iterations / 2;  // both stages together stay within max_iterations
  warm.lambda_decrease = s.warmup_lambda_decrease;
  const RegistrationResult coarse = align_ndt_stage(target, thinned, T_init, warm);
  RegistrationSettings fine = s;
  fine.max_iterations = s.max_iterations - coarse.iterations;
  RegistrationResult res = align_ndt_stage(target, source, coarse.T_target_source, fine);
  res.iterations += coarse.iterations;
  res.time_ms += coarse.time_ms;
  // A thinned cloud can move the solution along a barely constrained direction (a plane registered
  // on itself: 10 cm along the plane, where the full cloud has no pull back): when the full
  // solve finds such a direction, it is solved again from T_init without the warm-up.
  if (translation_conditioning(res.H) < s.warmup_min_conditioning) {
    RegistrationResult single = align_ndt_stage(target, source, T_init, s);
    single.iterations += res.iterations;
    single.time_ms += res.time_ms;
    return single;
  }
  return res;
}

}  // namespace wearmap
