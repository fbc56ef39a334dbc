// NdtMap against brute force: voxel statistics, Gaussians, incremental add, bounded map.
#include <gtest/gtest.h>

#include <limits>

#include <Eigen/Eigenvalues>
#include <map>
#include <random>

#include "../../src/registration/fast_exp.hpp"
#include "../../src/registration/ndt_map_impl.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/registration/ndt_map.hpp"

namespace wearmap {
namespace {

std::vector<Eigen::Vector3d> random_points(int n, double extent, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(u(rng), u(rng), 0.3 * u(rng));
  return pts;
}

// Brute-force Gaussians keyed by voxel coordinate.
std::map<std::array<int, 3>, std::vector<Eigen::Vector3d>> bucket(const std::vector<Eigen::Vector3d>& pts, double res) {
  std::map<std::array<int, 3>, std::vector<Eigen::Vector3d>> b;
  for (const auto& p : pts) {
    const Eigen::Vector3i c = (p / res).array().floor().cast<int>();
    b[{c.x(), c.y(), c.z()}].push_back(p);
  }
  return b;
}

// Every voxel's neighbour list (kept incrementally for the 7/27-neighbour search) equals fresh
// lookups of its 27 neighbours.
void expect_neighbor_lists_match_lookups(const NdtMap& map) {
  const auto& m = map.impl();
  ASSERT_EQ(m.neighbors.size(), m.voxels.size());
  size_t mismatches = 0, non_empty = 0;
  for (size_t v = 0; v < m.voxels.size(); ++v)
    for (int o = 0; o < 27; ++o) {
      const int expected = m.find_gaussian(m.voxels[v].coord + NdtMap::Impl::kNeighborOffsets[o]);
      mismatches += m.neighbors[v][o] != expected;
      non_empty += expected >= 0;
    }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GT(non_empty, 0u);
}

void expect_matches_brute_force(const NdtMap& map, const std::vector<Eigen::Vector3d>& pts) {
  expect_neighbor_lists_match_lookups(map);
  const auto& m = map.impl();
  const auto buckets = bucket(pts, m.settings.resolution_m);
  EXPECT_EQ(map.num_voxels(), buckets.size());
  size_t gaussians = 0;
  for (const auto& [key, vp] : buckets) {
    const int gi = m.find_gaussian(Eigen::Vector3i(key[0], key[1], key[2]));
    if (int(vp.size()) < m.settings.min_points_per_voxel) {
      EXPECT_EQ(gi, -1);
      continue;
    }
    ASSERT_GE(gi, 0);
    ++gaussians;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : vp) mean += p;
    mean /= double(vp.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : vp) cov += (p - mean) * (p - mean).transpose();
    cov /= double(vp.size() - 1);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    Eigen::Vector3d ev = es.eigenvalues().cwiseMax(m.settings.eigen_clamp_ratio * es.eigenvalues()(2));
    const Eigen::Matrix3d icov = es.eigenvectors() * ev.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
    const NdtGaussian& G = m.gaussians[gi];
    EXPECT_LT((G.mean - mean).norm(), 1e-9);
    const double u[6] = {icov(0, 0), icov(0, 1), icov(0, 2), icov(1, 1), icov(1, 2), icov(2, 2)};
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(G.icov[k], u[k], 1e-6 * icov.norm());
  }
  EXPECT_EQ(map.num_gaussians(), gaussians);
}

TEST(NdtMap, GaussiansMatchBruteForceAtSeveralResolutions) {
  const auto pts = random_points(20000, 5.0, 1);
  for (double res : {0.3, 1.0, 3.0}) {
    NdtMap map({res, 5, 1e-2});
    map.add(pts);
    expect_matches_brute_force(map, pts);
  }
}

TEST(NdtMap, IncrementalAddEqualsBatchAndThreadsDoNotMatter) {
  const auto pts = random_points(20000, 5.0, 2);
  NdtMap inc({1.0, 5, 1e-2});
  for (size_t i = 0; i < pts.size(); i += 3000)
    inc.add(std::vector<Eigen::Vector3d>(pts.begin() + i, pts.begin() + std::min(pts.size(), i + 3000)), 2);
  expect_matches_brute_force(inc, pts);
}

// Small adds (about one point per voxel each): voxels appear next to old ones and old voxels reach
// min_points in later adds, so neighbour lists are both looked up and published.
TEST(NdtMap, NeighborListsStayExactUnderManySmallAdds) {
  const auto pts = random_points(6000, 4.0, 5);
  NdtMap map({0.5, 5, 1e-2});
  for (size_t i = 0; i < pts.size(); i += 150) {
    map.add(std::vector<Eigen::Vector3d>(pts.begin() + i, pts.begin() + std::min(pts.size(), i + 150)));
    if (i > 0 && i % 1500 == 0) expect_neighbor_lists_match_lookups(map);
  }
  expect_matches_brute_force(map, pts);
}

TEST(FastExp, MatchesStdExpToAFewUlp) {
  double worst = 0.0;
  for (int i = 0; i <= 300000; ++i) {
    const double a = kExpNegMax * i / 300000.0;
    worst = std::max(worst, std::abs(exp_neg(a) - std::exp(-a)) / std::exp(-a));
  }
  EXPECT_LT(worst, 1e-15);
  EXPECT_EQ(exp_neg(0.0), 1.0);
  double worst4 = 0.0;  // the four-lane version
  for (int i = 0; i <= 300000; i += 4) {
    v4d a;
    for (int l = 0; l < 4; ++l) a[l] = kExpNegMax * (i + l) / 300003.0;
    const v4d e = exp_neg(a);
    for (int l = 0; l < 4; ++l) worst4 = std::max(worst4, std::abs(e[l] - std::exp(-a[l])) / std::exp(-a[l]));
  }
  EXPECT_LT(worst4, 1e-15);
}

TEST(NdtMap, RemoveOutsideKeepsOnlyNearVoxels) {
  const auto pts = random_points(20000, 5.0, 3);
  NdtMap map({1.0, 5, 1e-2});
  map.add(pts);
  const size_t before = map.num_voxels();
  const size_t removed = map.remove_outside(Eigen::Vector3d(2, 0, 0), 3.0);
  EXPECT_GT(removed, 0u);
  EXPECT_EQ(map.num_voxels(), before - removed);
  std::vector<Eigen::Vector3d> kept;
  for (const auto& p : pts) {
    const Eigen::Vector3d c = ((p / 1.0).array().floor() + 0.5).matrix();
    if ((c - Eigen::Vector3d(2, 0, 0)).norm() <= 3.0) kept.push_back(p);
  }
  expect_matches_brute_force(map, kept);
  map.add(random_points(100, 1.0, 4));  // still usable after compaction
  EXPECT_GT(map.num_gaussians(), 0u);
}

TEST(NdtMap, RejectsBadSettingsAndFarPoints) {
  EXPECT_THROW(NdtMap({0.0, 5, 1e-2}), Error);
  EXPECT_THROW(NdtMap({1.0, 2, 1e-2}), Error);
  NdtMap map({0.3, 5, 1e-2});
  EXPECT_THROW(map.add({Eigen::Vector3d(1e6, 0, 0)}), Error);  // beyond 2^20 voxels of 0.3 m
  EXPECT_THROW(map.add({Eigen::Vector3d(0, -1e300, 0)}), Error);  // beyond int: no undefined cast
  const double nan = std::numeric_limits<double>::quiet_NaN();
  map.add({Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(0, 0, nan)});  // skipped
  EXPECT_EQ(map.num_voxels(), 0u);
}

}  // namespace
}  // namespace wearmap
