// Range and box crops, non-finite removal: each keeps the selected points with all attributes.
#include <cmath>

#include "wearmap/core/error.hpp"
#include "wearmap/preprocess/filters.hpp"

namespace wearmap {

PointCloud crop_range(const PointCloud& cloud, double min_m, double max_m) {
  if (!(min_m >= 0.0) || !(max_m >= min_m))
    throw usage_error("crop_range", "need 0 <= min <= max, got [" + std::to_string(min_m) + ", " +
                                        std::to_string(max_m) + "] m");
  const double lo2 = min_m * min_m, hi2 = max_m * max_m;
  std::vector<size_t> keep;
  keep.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const double d2 = cloud.xyz[i].squaredNorm();
    if (d2 >= lo2 && d2 <= hi2) keep.push_back(i);  // NaN compares false: dropped
  }
  return cloud.select(keep);
}

PointCloud crop_box(const PointCloud& cloud, const Eigen::AlignedBox3d& box, bool keep_inside) {
  std::vector<size_t> keep;
  keep.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.xyz[i];
    if (!p.allFinite()) continue;
    if (box.contains(p) == keep_inside) keep.push_back(i);
  }
  return cloud.select(keep);
}

PointCloud remove_nonfinite(const PointCloud& cloud, size_t* dropped) {
  std::vector<size_t> keep;
  keep.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i)
    if (cloud.xyz[i].allFinite()) keep.push_back(i);
  if (dropped) *dropped = cloud.size() - keep.size();
  return cloud.select(keep);
}

}  // namespace wearmap
