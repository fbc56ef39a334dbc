// Robust plane fit for the reference check: PCA, then rounds dropping points beyond 3 sigma.
#include <Eigen/Eigenvalues>
#include <cmath>

#include "wearmap/eval/reference_check.hpp"

namespace wearmap {
namespace {

struct Pca {
  Eigen::Vector3d centroid, normal;
  Eigen::Vector3d eigenvalues;  // ascending
};

Pca pca(const Eigen::Vector3d* pts, size_t count, const std::vector<char>& use, size_t n) {
  // Two passes (centroid, then centred covariance) so world coordinates of 1e6 m lose nothing.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < count; ++i)
    if (use[i]) c += pts[i];
  c /= static_cast<double>(n);
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < count; ++i)
    if (use[i]) C += (pts[i] - c) * (pts[i] - c).transpose();
  C /= static_cast<double>(n);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  return {c, es.eigenvectors().col(0), es.eigenvalues()};
}

}  // namespace

PlaneFit fit_plane(const std::vector<Eigen::Vector3d>& points) { return fit_plane(points.data(), points.size()); }

PlaneFit fit_plane(const Eigen::Vector3d* points, size_t count) {
  PlaneFit f;
  std::vector<char> use(count, 0);
  size_t n = 0;
  for (size_t i = 0; i < count; ++i)
    if (points[i].allFinite()) use[i] = 1, ++n;
  f.points = n;
  if (n < 3) return f;

  Pca p = pca(points, count, use, n);
  constexpr int kMaxRounds = 10;
  for (int round = 0; round < kMaxRounds; ++round) {
    const double sigma = std::sqrt(std::max(p.eigenvalues[0], 0.0));  // RMS point-to-plane distance
    std::vector<char> keep(count, 0);
    size_t m = 0;
    bool changed = false;
    for (size_t i = 0; i < count; ++i) {
      if (!points[i].allFinite()) continue;
      // Every round re-tests all points against the current plane, so a point dropped by a bad
      // early plane can come back.
      keep[i] = std::abs(p.normal.dot(points[i] - p.centroid)) <= 3.0 * sigma;
      m += keep[i];
      changed = changed || keep[i] != use[i];
    }
    if (!changed || m < 3) break;
    use.swap(keep);
    n = m;
    p = pca(points, count, use, n);
  }
  f.points = n;
  f.centroid = p.centroid;
  f.normal = p.normal;
  f.rms_m = std::sqrt(std::max(p.eigenvalues[0], 0.0));
  // A clear plane: the thickness is small against the extent in the second direction.
  f.ok = p.eigenvalues[1] > 0.0 && p.eigenvalues[0] < 0.05 * p.eigenvalues[1];
  return f;
}

}  // namespace wearmap
