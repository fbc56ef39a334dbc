#pragma once
// Absolute accuracy (the paper's Table 5): fit a plane to the map points inside each of the two
// boxes of a reference distance and compare the plane-to-plane distance with the reference value.
#include <span>
#include <string>
#include <vector>

#include "wearmap/core/point_cloud.hpp"
#include "wearmap/io/dataset.hpp"

namespace wearmap {

struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double rms_m = 0.0;  // point-to-plane RMS (the wall's thickness in the map)
  size_t points = 0;
  bool ok = false;     // enough points (>= 3) and a clear plane
};
// Robust fit: PCA, then a few rounds dropping points beyond 3 sigma.
PlaneFit fit_plane(const std::vector<Eigen::Vector3d>& points);
PlaneFit fit_plane(const Eigen::Vector3d* points, size_t count);  // the same on count points from points

struct ReferenceCheck {
  std::string name;
  double reference_m = 0.0;
  double measured_m = 0.0;  // distance between the two planes (mean of centroid-to-plane both ways)
  double error_m = 0.0;     // measured - reference
  PlaneFit a, b;
  double angle_deg = 0.0;   // between the two plane normals
  bool ok = false;          // both planes fitted (>= kMinReferencePoints each), inside their boxes, parallel
  std::string warning;      // why ok is false (empty when ok)
};
constexpr size_t kMinReferencePoints = 10;
constexpr double kMaxPlaneAngleDeg = 5.0;
// A plane whose centroid lies closer to its box's faces (along the box axis nearest its normal) than
// this many of its point-to-plane RMS is cut by the box, and its offset is not the surface's: not ok.
constexpr double kMinEdgeMarginSigmas = 2.0;
// One reference distance (check_reference runs this for each).
ReferenceCheck check_reference_distance(const PointCloud& map_world, const ReferenceDistance& ref);
// The same from the points of its two boxes (each in the map's order, as in_box selects them).
ReferenceCheck check_reference_distance(std::span<const Eigen::Vector3d> points_a, std::span<const Eigen::Vector3d> points_b,
                                        const ReferenceDistance& ref);
// The containment test of a point in a reference box (faces included).
inline bool in_box(const Eigen::Vector3d& p, const Box& box) {
  return (p.array() >= box.min.array()).all() && (p.array() <= box.max.array()).all();
}

struct ReferenceSummary {
  std::vector<ReferenceCheck> checks;
  double rmse_m = 0.0;      // over the ok checks
  double max_abs_m = 0.0;
  size_t ok_count = 0;
};
ReferenceSummary check_reference(const PointCloud& map_world, const std::vector<ReferenceDistance>& refs);
// The summary (RMSE, max, count over the ok checks) of checks done one by one, in their order.
ReferenceSummary summarize_reference(std::vector<ReferenceCheck> checks);

}  // namespace wearmap
