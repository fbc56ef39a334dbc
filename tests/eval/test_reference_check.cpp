// Plane fit and reference distances on synthetic walls at known distances.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "wearmap/core/pose.hpp"
#include "wearmap/eval/reference_check.hpp"

using namespace wearmap;

namespace {

// n points on the wall x = x0 (y in [1,5], z in [0.5,2]) with Gaussian thickness sigma, rotated by
// yaw about the room centre; `outliers` extra points uniform in the wall's box.
void add_wall(PointCloud& c, double x0, size_t n, double sigma, size_t outliers, std::mt19937& rng,
              const Eigen::Isometry3d& T = Eigen::Isometry3d::Identity()) {
  std::uniform_real_distribution<double> uy(1.0, 5.0), uz(0.5, 2.0), ux(-0.15, 0.15);
  std::normal_distribution<double> nx(0.0, sigma);
  for (size_t i = 0; i < n; ++i) c.xyz.push_back(T * Eigen::Vector3d(x0 + nx(rng), uy(rng), uz(rng)));
  for (size_t i = 0; i < outliers; ++i) c.xyz.push_back(T * Eigen::Vector3d(x0 + ux(rng), uy(rng), uz(rng)));
}

ReferenceDistance room(double value) {
  ReferenceDistance r;
  r.name = "room";
  r.value_m = value;
  r.between[0] = {{-0.15, 1.0, 0.5}, {0.15, 5.0, 2.0}};
  r.between[1] = {{6.0, 1.0, 0.5}, {6.3, 5.0, 2.0}};
  return r;
}

}  // namespace

TEST(PlaneFit, RecoversNormalAndOffset) {
  std::mt19937 rng(1);
  PointCloud c;
  const Eigen::Isometry3d T = pose_from_xyz_rpy_deg({1, 2, 3}, {10, 20, 30});
  add_wall(c, 0.0, 1000, 0.01, 0, rng, T);
  const PlaneFit f = fit_plane(c.xyz);
  ASSERT_TRUE(f.ok);
  const Eigen::Vector3d n_true = T.linear() * Eigen::Vector3d::UnitX();
  EXPECT_LT(std::acos(std::min(1.0, std::abs(f.normal.dot(n_true)))) * 180 / M_PI, 0.5) << "normal within 0.5 deg";
  EXPECT_LT(std::abs(n_true.dot(f.centroid - T.translation())), 0.002) << "plane offset within 2 mm";
  EXPECT_NEAR(f.rms_m, 0.01, 0.001) << "thickness RMS ~ sigma (1 cm)";
  EXPECT_GT(f.points, 980u);  // 3-sigma trimming drops only ~0.3 % of Gaussian points
}

TEST(PlaneFit, DegenerateInputs) {
  EXPECT_FALSE(fit_plane({}).ok);
  EXPECT_FALSE(fit_plane({{0, 0, 0}, {1, 0, 0}}).ok);
  // Points on a line: no plane.
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 50; ++i) line.push_back({i * 0.1, 0, 0});
  EXPECT_FALSE(fit_plane(line).ok);
  // A blob (isotropic): no clear plane.
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::Vector3d> blob(500);
  for (auto& p : blob) p = {n(rng), n(rng), n(rng)};
  EXPECT_FALSE(fit_plane(blob).ok);
}

TEST(ReferenceCheck, WallsAtKnownDistanceWithin1mm) {
  // 1000 points per wall, sigma 1 cm, walls 6.156 m apart: measured within 1 mm.
  for (uint32_t seed = 10; seed < 15; ++seed) {
    std::mt19937 rng(seed);
    PointCloud c;
    add_wall(c, 0.0, 1000, 0.01, 0, rng);
    add_wall(c, 6.156, 1000, 0.01, 0, rng);
    const ReferenceCheck r = check_reference_distance(c, room(6.156));
    ASSERT_TRUE(r.ok) << r.warning;
    EXPECT_NEAR(r.measured_m, 6.156, 0.001) << "seed " << seed;
    EXPECT_NEAR(r.error_m, r.measured_m - 6.156, 1e-15);
    EXPECT_LT(r.angle_deg, 1.0);
  }
}

TEST(ReferenceCheck, RobustToFivePercentOutliers) {
  for (uint32_t seed = 20; seed < 25; ++seed) {
    std::mt19937 rng(seed);
    PointCloud c;
    add_wall(c, 0.0, 950, 0.01, 50, rng);   // 5 % of the points anywhere in the 30 cm deep box
    add_wall(c, 6.156, 950, 0.01, 50, rng);
    const ReferenceCheck r = check_reference_distance(c, room(6.156));
    ASSERT_TRUE(r.ok) << r.warning;
    EXPECT_NEAR(r.measured_m, 6.156, 0.002) << "seed " << seed << ": within 2 mm despite outliers";
    EXPECT_LT(r.a.rms_m, 0.015) << "outliers trimmed";
  }
}

TEST(ReferenceCheck, FewPointsAndNonParallelAreFlagged) {
  std::mt19937 rng(30);
  PointCloud c;
  add_wall(c, 0.0, 1000, 0.01, 0, rng);
  add_wall(c, 6.156, 5, 0.01, 0, rng);  // < 10 points
  ReferenceCheck r = check_reference_distance(c, room(6.156));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.warning.find("second box holds 5 points"), std::string::npos) << r.warning;

  PointCloud d;
  add_wall(d, 0.0, 1000, 0.01, 0, rng);
  // Second wall turned by 10 deg about z around its own centre.
  const Eigen::Vector3d ctr(6.156, 3.0, 1.25);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(ctr).rotate(Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitZ())).translate(-ctr);
  std::uniform_real_distribution<double> uy(1.5, 4.5), uz(0.5, 2.0);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d p = T * Eigen::Vector3d(6.156, uy(rng), uz(rng));
    if (p.x() >= 6.0 && p.x() <= 6.3) d.xyz.push_back(p);
  }
  r = check_reference_distance(d, room(6.156));
  EXPECT_FALSE(r.ok);
  EXPECT_NEAR(r.angle_deg, 10.0, 0.5);
  EXPECT_NE(r.warning.find("not parallel"), std::string::npos) << r.warning;
}

TEST(ReferenceCheck, SummaryOverOkChecks) {
  std::mt19937 rng(40);
  PointCloud c;
  add_wall(c, 0.0, 1000, 0.005, 0, rng);
  add_wall(c, 6.156, 1000, 0.005, 0, rng);
  ReferenceDistance bad = room(3.0);
  bad.name = "empty";
  bad.between[1] = {{20, 20, 20}, {21, 21, 21}};  // nothing there
  const ReferenceSummary s = check_reference(c, {room(6.150), room(6.160), bad});
  ASSERT_EQ(s.checks.size(), 3u);
  EXPECT_EQ(s.ok_count, 2u);
  const double e1 = s.checks[0].error_m, e2 = s.checks[1].error_m;
  EXPECT_NEAR(e1, 0.006, 0.001);
  EXPECT_NEAR(e2, -0.004, 0.001);
  EXPECT_NEAR(s.rmse_m, std::sqrt(0.5 * (e1 * e1 + e2 * e2)), 1e-15);
  EXPECT_DOUBLE_EQ(s.max_abs_m, std::max(std::abs(e1), std::abs(e2)));
}

TEST(ReferenceCheck, PlaneCutByItsBoxIsFlagged) {
  // The second wall's surface lies 4 cm outside its slab [6.0, 6.3]: with 1.5 cm noise only its tail
  // reaches in (the demo's 20 s walk saw R2's wall from the corridor side only: 106 tail points fitted
  // 1.4 cm inside the slab, 14 cm from the reference). Without the edge test this passes as 'ok'.
  std::mt19937 rng(50);
  PointCloud c;
  add_wall(c, 0.0, 1000, 0.01, 0, rng);
  add_wall(c, 5.96, 20000, 0.015, 0, rng);
  ReferenceCheck r = check_reference_distance(c, room(6.156));
  EXPECT_GE(r.b.points, kMinReferencePoints) << "the tail alone is enough points for a plane";
  EXPECT_FALSE(r.ok) << "measured " << r.measured_m;
  EXPECT_NE(r.warning.find("second plane lies at the box's edge"), std::string::npos) << r.warning;

  // A wall 8 cm off the slab's centre (a drifted map) is still measured: 7 cm from the edge.
  PointCloud d;
  add_wall(d, 0.0, 1000, 0.01, 0, rng);
  add_wall(d, 6.15 + 0.08, 1000, 0.01, 0, rng);
  r = check_reference_distance(d, room(6.156));
  ASSERT_TRUE(r.ok) << r.warning;
  EXPECT_NEAR(r.measured_m, 6.23, 0.002);
}
