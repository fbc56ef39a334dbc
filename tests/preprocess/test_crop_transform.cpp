// Crops keep exactly the points a direct check selects (with their attributes); transforms are rigid.
#include <gtest/gtest.h>

#include <random>

#include "wearmap/core/error.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/preprocess/filters.hpp"

using namespace wearmap;

namespace {
PointCloud cloud_with_ids(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  PointCloud c;
  for (size_t i = 0; i < n; ++i) {
    c.xyz.push_back({u(rng), u(rng), u(rng)});
    c.time.push_back(static_cast<double>(i));  // the time carries the original index
  }
  return c;
}
}  // namespace

TEST(Crop, RangeKeepsExactlyTheAnnulus) {
  const PointCloud c = cloud_with_ids(5000, 21);
  const PointCloud out = crop_range(c, 5.0, 15.0);
  size_t expected = 0;
  for (const auto& p : c.xyz) expected += (p.norm() >= 5.0 && p.norm() <= 15.0);
  ASSERT_EQ(out.size(), expected);
  ASSERT_EQ(out.time.size(), out.size());
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out.xyz[i], c.xyz[static_cast<size_t>(out.time[i])]);
    EXPECT_GE(out.xyz[i].norm(), 5.0 - 1e-12);
    EXPECT_LE(out.xyz[i].norm(), 15.0 + 1e-12);
  }
  EXPECT_THROW(crop_range(c, 10.0, 5.0), Error);
  EXPECT_THROW(crop_range(c, -1.0, 5.0), Error);
}

TEST(Crop, BoxInsideAndOutsidePartitionTheCloud) {
  const PointCloud c = cloud_with_ids(5000, 22);
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-5, -3, -1), Eigen::Vector3d(6, 7, 8));
  const PointCloud in = crop_box(c, box, true), out = crop_box(c, box, false);
  EXPECT_EQ(in.size() + out.size(), c.size());
  for (const auto& p : in.xyz) EXPECT_TRUE(box.contains(p));
  for (const auto& p : out.xyz) EXPECT_FALSE(box.contains(p));
  EXPECT_GT(in.size(), 0u);
}

TEST(Crop, RemoveNonfiniteCounts) {
  PointCloud c = cloud_with_ids(10, 23);
  c.xyz[2].x() = NAN;
  c.xyz[7].z() = -INFINITY;
  size_t dropped = 0;
  const PointCloud out = remove_nonfinite(c, &dropped);
  EXPECT_EQ(dropped, 2u);
  ASSERT_EQ(out.size(), 8u);
  EXPECT_EQ(out.time[2], 3.0);
}

TEST(Transform, RigidTransformPreservesDistancesAndMatchesEigen) {
  const PointCloud c = cloud_with_ids(100, 24);
  const Eigen::Isometry3d T = pose_from_xyz_rpy_deg({1.0, -2.0, 3.0}, {10.0, -20.0, 135.0});
  const PointCloud out = transformed(c, T);
  ASSERT_EQ(out.size(), c.size());
  EXPECT_EQ(out.time, c.time);
  for (size_t i = 0; i < c.size(); ++i) EXPECT_LT((out.xyz[i] - T * c.xyz[i]).norm(), 1e-12);
  PointCloud back = out;
  transform_in_place(back, T.inverse());
  for (size_t i = 0; i < c.size(); ++i) EXPECT_LT((back.xyz[i] - c.xyz[i]).norm(), 1e-12);
}
