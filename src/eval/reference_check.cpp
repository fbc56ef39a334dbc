// Absolute accuracy against reference distances (the paper's Table 5).
#include "wearmap/eval/reference_check.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace wearmap {
namespace {

// How far the plane's centroid lies inside the box along the box axis closest to the plane's normal
// (a reference box is a slab around its surface: that axis is its thin one).
double margin_along_normal(const PlaneFit& f, const Box& box) {
  int a = 0;
  f.normal.cwiseAbs().maxCoeff(&a);
  return std::min(f.centroid(a) - box.min(a), box.max(a) - f.centroid(a));
}

std::vector<Eigen::Vector3d> points_in(const PointCloud& cloud, const Box& box) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : cloud.xyz)
    if (in_box(p, box)) out.push_back(p);
  return out;
}

}  // namespace

ReferenceCheck check_reference_distance(const PointCloud& map_world, const ReferenceDistance& ref) {
  return check_reference_distance(points_in(map_world, ref.between[0]), points_in(map_world, ref.between[1]), ref);
}

ReferenceCheck check_reference_distance(std::span<const Eigen::Vector3d> points_a, std::span<const Eigen::Vector3d> points_b,
                                        const ReferenceDistance& ref) {
  ReferenceCheck c;
  c.name = ref.name;
  c.reference_m = ref.value_m;
  c.a = fit_plane(points_a.data(), points_a.size());
  c.b = fit_plane(points_b.data(), points_b.size());
  const char* side[2] = {"first", "second"};
  const PlaneFit* fits[2] = {&c.a, &c.b};
  for (int k = 0; k < 2; ++k) {
    if (fits[k]->points < kMinReferencePoints) {
      c.warning += std::string(c.warning.empty() ? "" : "; ") + side[k] + " box holds " +
                   std::to_string(fits[k]->points) + " points (< " + std::to_string(kMinReferencePoints) + ")";
    } else if (!fits[k]->ok) {
      c.warning += std::string(c.warning.empty() ? "" : "; ") + side[k] + " box holds no clear plane";
    } else if (margin_along_normal(*fits[k], ref.between[k]) < kMinEdgeMarginSigmas * fits[k]->rms_m) {
      // The box cuts the surface: e.g. only the noise tail of a wall's other face reaches into it
      // (a short walk that never saw the room: 106 points 1.4 cm inside a 30 cm slab, 14 cm off).
      c.warning += std::string(c.warning.empty() ? "" : "; ") + side[k] +
                   " plane lies at the box's edge (the surface is not inside the box)";
    }
  }
  if (!c.warning.empty()) return c;
  c.angle_deg = std::acos(std::min(1.0, std::abs(c.a.normal.dot(c.b.normal)))) * 180.0 / M_PI;
  // Mean of the two centroid-to-other-plane distances: symmetric in a and b, and for slightly
  // non-parallel planes the distance at the middle of the two patches.
  const double d_ab = std::abs(c.b.normal.dot(c.a.centroid - c.b.centroid));
  const double d_ba = std::abs(c.a.normal.dot(c.b.centroid - c.a.centroid));
  c.measured_m = 0.5 * (d_ab + d_ba);
  c.error_m = c.measured_m - c.reference_m;
  if (c.angle_deg > kMaxPlaneAngleDeg) {
    c.warning = "planes are not parallel (" + std::to_string(c.angle_deg) + " deg > " +
                std::to_string(kMaxPlaneAngleDeg) + " deg)";
    return c;
  }
  c.ok = true;
  return c;
}

ReferenceSummary check_reference(const PointCloud& map_world, const std::vector<ReferenceDistance>& refs) {
  std::vector<ReferenceCheck> checks;
  for (const auto& ref : refs) checks.push_back(check_reference_distance(map_world, ref));
  return summarize_reference(std::move(checks));
}

ReferenceSummary summarize_reference(std::vector<ReferenceCheck> checks) {
  ReferenceSummary s;
  s.checks = std::move(checks);
  double sum2 = 0.0;
  for (const ReferenceCheck& c : s.checks) {
    if (!c.ok) continue;
    ++s.ok_count;
    sum2 += c.error_m * c.error_m;
    s.max_abs_m = std::max(s.max_abs_m, std::abs(c.error_m));
  }
  if (s.ok_count) s.rmse_m = std::sqrt(sum2 / static_cast<double>(s.ok_count));
  return s;
}

}  // namespace wearmap
