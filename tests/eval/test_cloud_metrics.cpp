// nn_distance_stats vs brute force, 1 vs 2 threads.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "wearmap/core/error.hpp"
#include "wearmap/eval/cloud_metrics.hpp"

using namespace wearmap;

TEST(CloudMetrics, MatchesBruteForce) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::normal_distribution<double> n(0.0, 0.1);
  std::vector<Eigen::Vector3d> fixed(3000), moving(1000);
  for (auto& p : fixed) p = {u(rng), u(rng), 0.0};
  for (auto& p : moving) p = {u(rng), u(rng), n(rng)};
  const KdTree tree(fixed);
  const double maxd = 0.15;
  double s2 = 0, s = 0, in2 = 0;
  size_t in = 0;
  for (const auto& q : moving) {
    double best = INFINITY;
    for (const auto& f : fixed) best = std::min(best, (f - q).squaredNorm());
    s2 += best, s += std::sqrt(best);
    if (best <= maxd * maxd) in2 += best, ++in;
  }
  const CloudDistanceStats st = nn_distance_stats(moving, tree, maxd, 1);
  EXPECT_EQ(st.points, moving.size());
  EXPECT_NEAR(st.rmse_m, std::sqrt(s2 / moving.size()), 1e-12);
  EXPECT_NEAR(st.mean_m, s / moving.size(), 1e-12);
  EXPECT_NEAR(st.fitness, double(in) / moving.size(), 1e-15);
  EXPECT_NEAR(st.inlier_rmse_m, std::sqrt(in2 / in), 1e-12);
  EXPECT_GT(in, 100u);
  EXPECT_LT(in, moving.size());  // the threshold must actually split the set

  const CloudDistanceStats st2 = nn_distance_stats(moving, tree, maxd, 2);
  EXPECT_EQ(st2.rmse_m, st.rmse_m);
  EXPECT_EQ(st2.fitness, st.fitness);
}

TEST(CloudMetrics, EmptyInputsAndBadThreshold) {
  const KdTree empty(std::vector<Eigen::Vector3d>{});
  const KdTree one(std::vector<Eigen::Vector3d>{{0, 0, 0}});
  EXPECT_EQ(nn_distance_stats({}, one, 0.1, 1).points, 0u);
  EXPECT_THROW(nn_distance_stats({{1, 0, 0}}, empty, 0.1, 1), Error);
  EXPECT_THROW(nn_distance_stats({{1, 0, 0}}, one, 0.0, 1), Error);
  const auto st = nn_distance_stats({{3, 4, 0}}, one, 1.0, 1);
  EXPECT_DOUBLE_EQ(st.rmse_m, 5.0);
  EXPECT_EQ(st.fitness, 0.0);
}
