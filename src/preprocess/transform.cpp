// Rigid transforms of a cloud (coordinates only; scalar attributes are frame-independent).
#include "wearmap/preprocess/filters.hpp"

namespace wearmap {

void transform_in_place(PointCloud& cloud, const Eigen::Isometry3d& T_dst_src) {
  const Eigen::Matrix3d R = T_dst_src.linear();
  const Eigen::Vector3d t = T_dst_src.translation();
  for (auto& p : cloud.xyz) p = R * p + t;
}

PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& T_dst_src) {
  PointCloud out = cloud;
  transform_in_place(out, T_dst_src);
  return out;
}

}  // namespace wearmap
