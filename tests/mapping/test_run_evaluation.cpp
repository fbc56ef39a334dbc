// The whole-run evaluation's reference check (one pass over the map, split over threads) against
// check_reference on the whole map moved by the trajectory alignment, the way it was done before.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "wearmap/core/pose.hpp"
#include "wearmap/mapping/outputs.hpp"
#include "wearmap/preprocess/filters.hpp"

using namespace wearmap;

namespace {

ReferenceDistance slab_pair(const std::string& name, double x0, double x1, double y0) {
  ReferenceDistance r;
  r.name = name;
  r.value_m = x1 - x0;
  r.between[0] = {{x0 - 0.1, y0, 0.2}, {x0 + 0.1, y0 + 3.0, 2.2}};
  r.between[1] = {{x1 - 0.1, y0, 0.2}, {x1 + 0.1, y0 + 3.0, 2.2}};
  return r;
}

}  // namespace

TEST(RunEvaluation, ReferenceCheckEqualsTheCheckOfTheWholeMovedMap) {
  // Walls at x = 0, 4, 9 (in the reference frame), 1 cm thick, plus clutter everywhere; the map is
  // in the first sweep's frame, T_gt_map away, so the check runs through the trajectory alignment.
  const Eigen::Isometry3d T_gt_map = pose_from_xyz_rpy_deg({3.0, -2.0, 0.4}, {1.0, -2.0, 35.0});
  std::mt19937 rng(5);
  std::normal_distribution<double> thick(0.0, 0.01);
  std::uniform_real_distribution<double> u(-1.0, 11.0), uy(-1.0, 8.0), uz(0.0, 2.5);
  RunResult r;
  r.config.num_threads = 1;
  PointCloud map;
  for (int i = 0; i < 240000; ++i) {
    Eigen::Vector3d p_gt;
    if (i % 4 == 3) p_gt = {u(rng), uy(rng), uz(rng)};  // clutter, in and out of the boxes
    else p_gt = {std::array<double, 3>{0.0, 4.0, 9.0}[i % 4] + thick(rng), uy(rng), uz(rng)};
    if (i % 1000 == 0) p_gt = {0.1, 2.0, 1.0};  // on a box face (up to the move's rounding)
    map.xyz.push_back(T_gt_map.inverse() * p_gt);
  }
  r.map = ChunkedCloud(map);
  Recording rec;
  rec.reference = {slab_pair("a", 0.0, 4.0, 0.0), slab_pair("b", 4.0, 9.0, 3.5), slab_pair("c", 0.0, 9.0, 5.0)};
  rec.reference[2].between[1] = {{20, 20, 20}, {21, 21, 21}};  // nothing there: not ok
  Trajectory gt;
  for (int k = 0; k < 30; ++k) {
    const Eigen::Isometry3d T = pose_from_xyz_rpy_deg({0.2 * k, 0.05 * k * k, 0.01 * k}, {0.0, 0.0, 3.0 * k});
    r.trajectory.push_back(0.1 * k, T);
    gt.push_back(0.1 * k, T_gt_map * T);
  }
  rec.groundtruth = gt;
  // The same map on disk (a spilled output map), read in 5 chunks: the same box points in the same
  // order, so the same checks bit for bit.
  ChunkedCloud::Writer disk(std::filesystem::temp_directory_path(), false);
  disk.chunk_points(50000);
  disk.append(map);
  const ChunkedCloud on_disk = disk.finish();
  ASSERT_FALSE(on_disk.in_memory());
  for (int run = 0; run < 4; ++run) {
    const int threads = std::min(run + 1, 3);
    RunResult e = r;
    if (run == 3) e.map = on_disk;
    SCOPED_TRACE(run == 3 ? "map on disk" : "map in memory");
    evaluate_run_threads(e, rec, threads);
    ASSERT_TRUE(e.evaluation.has_reference);
    ASSERT_TRUE(e.evaluation.reference_via_groundtruth);
    EXPECT_LT((e.evaluation.ate_aligned.T_gt_est.translation() - T_gt_map.translation()).norm(), 1e-6);
    const ReferenceSummary want = check_reference(transformed(map, e.evaluation.ate_aligned.T_gt_est), rec.reference);
    const ReferenceSummary& got = e.evaluation.reference;
    ASSERT_EQ(got.checks.size(), want.checks.size());
    EXPECT_EQ(got.ok_count, 2u);
    EXPECT_EQ(got.ok_count, want.ok_count);
    EXPECT_EQ(got.rmse_m, want.rmse_m);
    EXPECT_EQ(got.max_abs_m, want.max_abs_m);
    for (size_t i = 0; i < want.checks.size(); ++i) {
      const ReferenceCheck &g = got.checks[i], &w = want.checks[i];
      EXPECT_EQ(g.name, w.name);
      EXPECT_EQ(g.ok, w.ok) << i;
      EXPECT_EQ(g.warning, w.warning) << i;
      EXPECT_EQ(g.measured_m, w.measured_m) << i << " threads " << threads;
      EXPECT_EQ(g.a.points, w.a.points) << i;
      EXPECT_EQ(g.b.points, w.b.points) << i;
      EXPECT_EQ(g.a.rms_m, w.a.rms_m) << i;
      EXPECT_EQ(g.b.rms_m, w.b.rms_m) << i;
      EXPECT_EQ(g.a.centroid, w.a.centroid) << i;
      EXPECT_EQ(g.b.normal, w.b.normal) << i;
    }
    EXPECT_NEAR(got.checks[0].measured_m, 4.0, 0.002);
    EXPECT_NEAR(got.checks[1].measured_m, 5.0, 0.002);
  }
}
