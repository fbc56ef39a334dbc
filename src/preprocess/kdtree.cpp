// KdTree: nanoflann 1.4 over a contiguous copy of the points, double precision.
#include "wearmap/preprocess/kdtree.hpp"

#include <nanoflann.hpp>

#include "wearmap/core/error.hpp"

namespace wearmap {
namespace {

// nanoflann's dataset interface over the copied points.
struct PointsAdaptor {
  std::vector<Eigen::Vector3d> pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(size_t i, size_t dim) const { return pts[i][static_cast<Eigen::Index>(dim)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }  // let nanoflann compute it
};

using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>,
                                                  PointsAdaptor, 3, size_t>;

// Leaf size 16: bench_preprocess (BM_LeafSize*, 1M-point map, 100k near-surface 1-NN queries)
// measured 4..32; CPU-time medians were 184-341 ms, 16-32 the fastest, and larger leaves build
// faster (BENCHMARK.md, preprocessing). 16 sits in that flat region.
constexpr size_t kLeafSize = 16;

}  // namespace

struct KdTree::Impl {
  PointsAdaptor data;
  std::unique_ptr<Index> index;
};

KdTree::KdTree(const std::vector<Eigen::Vector3d>& points) : impl_(std::make_unique<Impl>()) {
  impl_->data.pts = points;
  for (size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite())
      throw Error("KdTree", "point " + std::to_string(i) + " has a non-finite coordinate");
  impl_->index = std::make_unique<Index>(3, impl_->data, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

size_t KdTree::size() const { return impl_ ? impl_->data.pts.size() : 0; }

const Eigen::Vector3d& KdTree::point(size_t i) const { return impl_->data.pts.at(i); }

size_t KdTree::knn(const Eigen::Vector3d& query, size_t k, size_t* indices, double* sq_distances) const {
  if (size() == 0 || k == 0) return 0;
  return impl_->index->knnSearch(query.data(), k, indices, sq_distances);
}

bool KdTree::nearest(const Eigen::Vector3d& query, size_t* index, double* sq_distance) const {
  size_t i = 0;
  double d2 = 0.0;
  if (knn(query, 1, &i, &d2) != 1) return false;
  if (index) *index = i;
  if (sq_distance) *sq_distance = d2;
  return true;
}

std::vector<std::pair<size_t, double>> KdTree::radius(const Eigen::Vector3d& query, double radius_m) const {
  std::vector<std::pair<size_t, double>> out;
  if (size() == 0 || !(radius_m > 0.0)) return out;
  // nanoflann's L2 adaptors compare squared distances; it keeps d^2 < r^2 (strict).
  impl_->index->radiusSearch(query.data(), radius_m * radius_m, out, nanoflann::SearchParams(32, 0.0f, true));
  return out;
}

}  // namespace wearmap
