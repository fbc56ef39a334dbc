// ICP baselines (point-to-point, point-to-plane) on the same reduction and optimizer as NDT.
#include <nanoflann.hpp>

#include <Eigen/Eigenvalues>
#include <memory>

#include "optimizer.hpp"
#include "reduction.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/registration/registration.hpp"

namespace wearmap {
namespace {

struct PointsAdaptor {
  const std::vector<Eigen::Vector3d>* pts;
  size_t kdtree_get_point_count() const { return pts->size(); }
  double kdtree_get_pt(size_t i, size_t d) const { return (*pts)[i][d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>,
                                                 PointsAdaptor, 3, size_t>;

}  // namespace

struct IcpTarget::Impl {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;  // empty without normals; zero where PCA had < 3 points
  PointsAdaptor adaptor;
  std::unique_ptr<Tree> tree;

  bool nearest(const Eigen::Vector3d& q, size_t* index, double* sq) const {
    if (points.empty()) return false;
    nanoflann::KNNResultSet<double, size_t> rs(1);
    rs.init(index, sq);
    tree->findNeighbors(rs, q.data(), nanoflann::SearchParams(32, 0.0, false));
    return rs.size() == 1;
  }
};

IcpTarget::IcpTarget(const std::vector<Eigen::Vector3d>& points, bool with_normals, int normal_neighbors,
                     int num_threads)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.points = points;
  m.adaptor.pts = &m.points;
  m.tree = std::make_unique<Tree>(3, m.adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  m.tree->buildIndex();
  if (!with_normals) return;
  if (normal_neighbors < 3) throw usage_error("normal_neighbors", "must be >= 3");
  // Normals: eigenvector of the smallest eigenvalue of the k-neighbourhood covariance (PCA).
  m.normals.assign(m.points.size(), Eigen::Vector3d::Zero());
  auto body = [&](const tbb::blocked_range<size_t>& r) {
    std::vector<size_t> idx(normal_neighbors);
    std::vector<double> d2(normal_neighbors);
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const size_t n = m.tree->knnSearch(m.points[i].data(), normal_neighbors, idx.data(), d2.data());
      if (n < 3) continue;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (size_t j = 0; j < n; ++j) mean += m.points[idx[j]];
      mean /= double(n);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (size_t j = 0; j < n; ++j) cov.noalias() += (m.points[idx[j]] - mean) * (m.points[idx[j]] - mean).transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(cov);
      if (es.eigenvalues()(1) <= 0.0) continue;  // collinear neighbourhood: no plane
      m.normals[i] = es.eigenvectors().col(0).normalized();
    }
  };
  if (num_threads <= 1) {
    body(tbb::blocked_range<size_t>(0, m.points.size()));
  } else {
    tbb::task_arena arena(num_threads);
    arena.execute([&] { tbb::parallel_for(tbb::blocked_range<size_t>(0, m.points.size(), 256), body); });
  }
}
IcpTarget::~IcpTarget() = default;
IcpTarget::IcpTarget(IcpTarget&&) noexcept = default;
IcpTarget& IcpTarget::operator=(IcpTarget&&) noexcept = default;

RegistrationResult align_icp(const IcpTarget& target, const std::vector<Eigen::Vector3d>& source,
                             const Eigen::Isometry3d& T_init, const RegistrationSettings& s) {
  const IcpTarget::Impl& m = target.impl();
  const bool plane = s.method == RegistrationMethod::PointToPlane;
  if (plane && m.normals.empty())
    throw usage_error("method", "point-to-plane needs an IcpTarget built with normals");
  if (!(s.max_correspondence_m > 0.0)) throw usage_error("max_correspondence_m", "must be positive");
  if (s.num_threads < 1) throw usage_error("num_threads", "must be >= 1");
  const double max_sq = s.max_correspondence_m * s.max_correspondence_m;
  const std::unique_ptr<tbb::task_arena> arena = make_arena(s.num_threads);

  // Gauss-Newton factors of the cost 0.5 r^2 with r = q - p (point-to-point) or n.(q - p).
  auto linearize = [&](const Eigen::Isometry3d& T) {
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    return reduce_points(source.size(), arena.get(), [&](size_t i, Linearization& acc) {
      const Eigen::Vector3d y = R * source[i];
      const Eigen::Vector3d q = y + t;
      size_t j;
      double sq;
      if (!m.nearest(q, &j, &sq) || sq > max_sq) return;
      const Eigen::Vector3d r = q - m.points[j];
      if (plane) {
        const Eigen::Vector3d& n = m.normals[j];
        if (n.squaredNorm() == 0.0) return;
        const double rn = n.dot(r);
        acc.add_point(y, {n.x() * n.x(), n.x() * n.y(), n.x() * n.z(), n.y() * n.y(), n.y() * n.z(), n.z() * n.z()},
                      rn * n, 0.5 * rn * rn, false);
      } else {
        acc.add_point(y, {1, 0, 0, 1, 0, 1}, r, 0.5 * r.squaredNorm(), false);
      }
    });
  };
  return optimize(T_init, s, source.size(), linearize);
}

}  // namespace wearmap
