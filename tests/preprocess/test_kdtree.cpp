// KdTree vs brute force: knn, nearest and radius give exactly the same indices and distances.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "wearmap/core/error.hpp"
#include "wearmap/preprocess/kdtree.hpp"

using namespace wearmap;

namespace {

std::vector<Eigen::Vector3d> random_points(size_t n, uint32_t seed, double extent = 10.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<Eigen::Vector3d> pts(n);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  return pts;
}

// All (squared distance, index), closest first.
std::vector<std::pair<double, size_t>> brute(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& q) {
  std::vector<std::pair<double, size_t>> d(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) d[i] = {(pts[i] - q).squaredNorm(), i};
  std::sort(d.begin(), d.end());
  return d;
}

}  // namespace

TEST(KdTree, KnnMatchesBruteForceExactly) {
  const auto pts = random_points(5000, 11);
  const KdTree tree(pts);
  ASSERT_EQ(tree.size(), pts.size());
  const auto queries = random_points(200, 12, 12.0);
  for (const auto& q : queries) {
    const auto ref = brute(pts, q);
    const size_t k = 8;
    size_t idx[k];
    double d2[k];
    ASSERT_EQ(tree.knn(q, k, idx, d2), k);
    for (size_t j = 0; j < k; ++j) {
      EXPECT_EQ(idx[j], ref[j].second);
      EXPECT_EQ(d2[j], ref[j].first);  // same formula, same doubles
    }
    size_t ni;
    double nd2;
    ASSERT_TRUE(tree.nearest(q, &ni, &nd2));
    EXPECT_EQ(ni, ref[0].second);
    EXPECT_EQ(nd2, ref[0].first);
  }
}

TEST(KdTree, RadiusMatchesBruteForceExactly) {
  const auto pts = random_points(5000, 13);
  const KdTree tree(pts);
  for (const auto& q : random_points(100, 14)) {
    const double r = 1.5;
    const auto ref = brute(pts, q);
    std::vector<std::pair<double, size_t>> expect;
    for (const auto& e : ref)
      if (e.first < r * r) expect.push_back(e);
    const auto got = tree.radius(q, r);
    ASSERT_EQ(got.size(), expect.size());
    for (size_t j = 0; j < got.size(); ++j) {
      EXPECT_EQ(got[j].first, expect[j].second);
      EXPECT_EQ(got[j].second, expect[j].first);
    }
  }
}

TEST(KdTree, KGreaterThanSize) {
  const auto pts = random_points(5, 15);
  const KdTree tree(pts);
  size_t idx[10];
  double d2[10];
  const Eigen::Vector3d q(0, 0, 0);
  ASSERT_EQ(tree.knn(q, 10, idx, d2), 5u);
  const auto ref = brute(pts, q);
  for (size_t j = 0; j < 5; ++j) EXPECT_EQ(idx[j], ref[j].second);
}

TEST(KdTree, EmptyTree) {
  const KdTree tree(std::vector<Eigen::Vector3d>{});
  EXPECT_EQ(tree.size(), 0u);
  size_t idx[3];
  double d2[3];
  EXPECT_EQ(tree.knn({0, 0, 0}, 3, idx, d2), 0u);
  EXPECT_FALSE(tree.nearest({0, 0, 0}, idx, d2));
  EXPECT_TRUE(tree.radius({0, 0, 0}, 10.0).empty());
}

TEST(KdTree, MovedTreeStillAnswersAndPointAccess) {
  const auto pts = random_points(100, 16);
  KdTree a(pts);
  KdTree b(std::move(a));
  EXPECT_EQ(b.size(), 100u);
  EXPECT_EQ(b.point(7), pts[7]);
  size_t i;
  double d2;
  ASSERT_TRUE(b.nearest(pts[42], &i, &d2));
  EXPECT_EQ(i, 42u);
  EXPECT_EQ(d2, 0.0);
}

TEST(KdTree, NonFinitePointRejected) {
  std::vector<Eigen::Vector3d> pts = {{0, 0, 0}, {NAN, 1, 2}};
  EXPECT_THROW(KdTree{pts}, Error);
}
