// NDT point-to-distribution factor (Magnusson 2009, ch. 6.2) against an NdtMap.
#include <cmath>
#include <memory>

#include "ndt_map_impl.hpp"
#include "optimizer.hpp"
#include "reduction.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/registration/registration.hpp"

namespace wearmap {
namespace {

// Score constants of the Gaussian + uniform-outlier mixture (Magnusson 2009, eq. 6.8; PCL's
// formulas): c1 = 10 (1 - outlier_ratio), c2 = outlier_ratio / resolution^3.
struct NdtConstants {
  double d1, d2;
  NdtConstants(double resolution_m, double outlier_ratio) {
    const double c1 = 10.0 * (1.0 - outlier_ratio);
    const double c2 = outlier_ratio / (resolution_m * resolution_m * resolution_m);
    const double d3 = -std::log(c2);
    d1 = -std::log(c1 + c2) - d3;
    d2 = -2.0 * std::log((-std::log(c1 * std::exp(-0.5) + c2) - d3) / d1);
  }
};

const Eigen::Vector3i kOffsets[27] = {
    {0, 0, 0},   {1, 0, 0},   {-1, 0, 0},  {0, 1, 0},   {0, -1, 0},  {0, 0, 1},  {0, 0, -1},
    {1, 1, 0},   {1, -1, 0},  {-1, 1, 0},  {-1, -1, 0}, {1, 0, 1},   {1, 0, -1}, {-1, 0, 1},
    {-1, 0, -1}, {0, 1, 1},   {0, 1, -1},  {0, -1, 1},  {0, -1, -1}, {1, 1, 1},  {1, 1, -1},
    {1, -1, 1},  {1, -1, -1}, {-1, 1, 1},  {-1, 1, -1}, {-1, -1, 1}, {-1, -1, -1}};

}  // namespace

RegistrationResult align_ndt(const NdtMap& target, const std::vector<Eigen::Vector3d>& source,
                             const Eigen::Isometry3d& T_init, const RegistrationSettings& s) {
  if (s.neighbors != 1 && s.neighbors != 7 && s.neighbors != 27)
    throw usage_error("neighbors", "must be 1, 7 or 27, got " + std::to_string(s.neighbors));
  if (!(s.outlier_ratio > 0.0 && s.outlier_ratio < 1.0)) throw usage_error("outlier_ratio", "must be in (0, 1)");
  if (s.num_threads < 1) throw usage_error("num_threads", "must be >= 1");
  const NdtMap::Impl& map = target.impl();
  const NdtConstants k(map.settings.resolution_m, s.outlier_ratio);
  const int num_offsets = s.neighbors;
  uint64_t offset_keys[27];
  for (int o = 0; o < 27; ++o) offset_keys[o] = NdtMap::Impl::pack_offset(kOffsets[o]);
  const bool full = s.ndt_full_hessian;
  const std::unique_ptr<tbb::task_arena> arena = make_arena(s.num_threads);

  auto linearize = [&](const Eigen::Isometry3d& T) {
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    return reduce_points(source.size(), arena.get(), [&](size_t i, Linearization& acc) {
      const Eigen::Vector3d y = R * source[i];
      const Eigen::Vector3d q = y + t;
      const Eigen::Vector3i c = map.coord_of(q);
      if (!NdtMap::Impl::in_range(c)) return;
      const uint64_t key = NdtMap::Impl::pack(c);
      Sym3 M;
      Eigen::Vector3d b = Eigen::Vector3d::Zero();
      double cost = 0.0;
      bool any = false;
      for (int o = 0; o < num_offsets; ++o) {
        const int gi = map.find_gaussian_key(key + offset_keys[o]);
        if (gi < 0) continue;
        const NdtGaussian& G = map.gaussians[gi];
        const double x0 = q.x() - G.mean.x(), x1 = q.y() - G.mean.y(), x2 = q.z() - G.mean.z();
        const double* u = G.icov;
        const double c0 = u[0] * x0 + u[1] * x1 + u[2] * x2;  // C x
        const double c1 = u[1] * x0 + u[3] * x1 + u[4] * x2;
        const double c2 = u[2] * x0 + u[4] * x1 + u[5] * x2;
        const double a = 0.5 * k.d2 * (x0 * c0 + x1 * c1 + x2 * c2);
        // exp(-30) ~ 1e-13 of |d1|: such Gaussians contribute nothing measurable; skip the exp.
        if (a > 30.0) continue;
        // Point score -d1 exp(-d2/2 x^T C x) (eq. 6.9); we minimize its negative, whose gradient
        // w.r.t. q is w C x with w = -d1 d2 exp(...) > 0 (d1 < 0), Hessian w (C - d2 Cx Cx^T).
        const double e = std::exp(-a);
        const double w = -k.d1 * k.d2 * e;
        cost += k.d1 * e;
        b.x() += w * c0, b.y() += w * c1, b.z() += w * c2;
        M.xx += w * u[0], M.xy += w * u[1], M.xz += w * u[2];
        M.yy += w * u[3], M.yz += w * u[4], M.zz += w * u[5];
        if (full) {
          const double wd = w * k.d2;
          M.xx -= wd * c0 * c0, M.xy -= wd * c0 * c1, M.xz -= wd * c0 * c2;
          M.yy -= wd * c1 * c1, M.yz -= wd * c1 * c2, M.zz -= wd * c2 * c2;
        }
        any = true;
      }
      if (any) acc.add_point(y, M, b, cost, full);
    });
  };
  return optimize(T_init, s, source.size(), linearize);
}

}  // namespace wearmap
