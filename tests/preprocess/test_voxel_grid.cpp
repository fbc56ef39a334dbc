// Voxel grid vs a brute-force std::map implementation; thread-count independence; bad parameters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include "wearmap/core/error.hpp"
#include "wearmap/preprocess/filters.hpp"

using namespace wearmap;

namespace {

PointCloud random_cloud(size_t n, double extent_m, uint32_t seed, const Eigen::Vector3d& offset = {0, 0, 0}) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent_m, extent_m);
  std::uniform_real_distribution<double> ui(0.0, 255.0);
  PointCloud c;
  for (size_t i = 0; i < n; ++i) {
    c.xyz.push_back(offset + Eigen::Vector3d(u(rng), u(rng), 0.2 * u(rng)));
    c.intensity.push_back(static_cast<float>(ui(rng)));
    c.ring.push_back(static_cast<uint16_t>(i % 16));
    c.time.push_back(1e-5 * static_cast<double>(i));
    c.sweep.push_back(static_cast<uint32_t>(i / 100));
  }
  c.extra.push_back({"reflectivity", {}});
  for (size_t i = 0; i < n; ++i) c.extra[0].values.push_back(std::sin(static_cast<double>(i)));
  return c;
}

// Reference: std::map keyed by the voxel triple, accumulating in point-index order.
struct RefVoxel {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double intensity = 0, time = 0, extra = 0;
  size_t n = 0, first = 0;
};
std::map<std::tuple<int64_t, int64_t, int64_t>, RefVoxel> brute_force(const PointCloud& c, double voxel_m) {
  std::map<std::tuple<int64_t, int64_t, int64_t>, RefVoxel> grid;
  for (size_t i = 0; i < c.size(); ++i) {
    const auto& p = c.xyz[i];
    auto key = std::make_tuple(static_cast<int64_t>(std::floor(p.x() / voxel_m)),
                               static_cast<int64_t>(std::floor(p.y() / voxel_m)),
                               static_cast<int64_t>(std::floor(p.z() / voxel_m)));
    RefVoxel& v = grid[key];
    if (v.n == 0) v.first = i;
    v.sum += p;
    v.intensity += c.intensity[i];
    v.time += c.time[i];
    v.extra += c.extra[0].values[i];
    ++v.n;
  }
  return grid;
}

void expect_matches_brute_force(const PointCloud& c, double voxel_m, int threads) {
  const PointCloud out = voxel_downsample(c, voxel_m, threads);
  const auto ref = brute_force(c, voxel_m);
  ASSERT_EQ(out.size(), ref.size());
  ASSERT_EQ(out.intensity.size(), out.size());
  ASSERT_EQ(out.extra.size(), 1u);
  size_t r = 0;
  for (const auto& [key, v] : ref) {  // std::map order = lexicographic voxel order = output order
    const double n = static_cast<double>(v.n);
    EXPECT_LT((out.xyz[r] - v.sum / n).norm(), 1e-12) << "centroid of voxel " << r << " off by > 1e-12 m";
    EXPECT_NEAR(out.intensity[r], v.intensity / n, 1e-3);
    EXPECT_NEAR(out.time[r], v.time / n, 1e-15);
    EXPECT_NEAR(out.extra[0].values[r], v.extra / n, 1e-12);
    EXPECT_EQ(out.ring[r], c.ring[v.first]);
    EXPECT_EQ(out.sweep[r], c.sweep[v.first]);
    ++r;
  }
}

}  // namespace

TEST(VoxelGrid, MatchesBruteForceCentroidsWithin1e12m) {
  expect_matches_brute_force(random_cloud(20000, 5.0, 1), 0.5, 1);
  expect_matches_brute_force(random_cloud(20000, 5.0, 2), 0.13, 2);
}

TEST(VoxelGrid, GeoreferencedCoordinatesMatchBruteForce) {
  // UTM-sized coordinates: voxel indices beyond 2^20 exercise the offset packing.
  expect_matches_brute_force(random_cloud(5000, 20.0, 3, {500000.0, 5400000.0, 300.0}), 0.1, 2);
}

TEST(VoxelGrid, HugeExtentUsesFallbackAndMatchesBruteForce) {
  // 2^21 voxels of 1 cm are 21 km: a 60 km wide cloud cannot be packed into 21 bits per axis.
  expect_matches_brute_force(random_cloud(3000, 30000.0, 4), 0.01, 2);
}

TEST(VoxelGrid, OneAndTwoThreadsIdentical) {
  const PointCloud c = random_cloud(50000, 10.0, 5);
  const PointCloud a = voxel_downsample(c, 0.2, 1), b = voxel_downsample(c, 0.2, 2);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.xyz[i], b.xyz[i]) << i;  // bitwise: each voxel is summed in index order
    ASSERT_EQ(a.intensity[i], b.intensity[i]);
    ASSERT_EQ(a.ring[i], b.ring[i]);
  }
}

TEST(VoxelGrid, EmptyCloudAndMissingAttributes) {
  EXPECT_TRUE(voxel_downsample(PointCloud{}, 0.1, 2).empty());
  PointCloud c;
  c.xyz = {{0.01, 0.01, 0.01}, {0.03, 0.05, 0.07}, {1.5, 0, 0}};
  const PointCloud out = voxel_downsample(c, 0.1, 1);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FALSE(out.has_intensity());
  EXPECT_FALSE(out.has_ring());
  EXPECT_LT((out.xyz[0] - Eigen::Vector3d(0.02, 0.03, 0.04)).norm(), 1e-15);
}

TEST(VoxelGrid, NonFinitePointsIgnored) {
  PointCloud c;
  c.xyz = {{0.01, 0.01, 0.01}, {NAN, 0, 0}, {0.03, 0.03, 0.03}, {0, INFINITY, 0}};
  const PointCloud out = voxel_downsample(c, 1.0, 2);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_LT((out.xyz[0] - Eigen::Vector3d(0.02, 0.02, 0.02)).norm(), 1e-15);
}

TEST(VoxelGrid, NonPositiveVoxelIsUsageError) {
  const PointCloud c = random_cloud(10, 1.0, 6);
  for (double v : {0.0, -0.1, double(NAN)}) {
    try {
      voxel_downsample(c, v, 1);
      FAIL() << "voxel " << v << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_code(), 2);
    }
  }
}

TEST(VoxelGrid, InconsistentAttributesRejected) {
  PointCloud c = random_cloud(10, 1.0, 7);
  c.intensity.pop_back();
  EXPECT_THROW(voxel_downsample(c, 0.1, 1), Error);
}

// The positions-only variant the odometry and the evaluation use: the same centroids, in the same
// order, bit for bit (so the trajectory does not move), with its output buffer reused across calls
// of different sizes, non-finite points, negative and georeferenced coordinates, points exactly on
// voxel faces, and the huge-extent fallback.
TEST(VoxelGrid, PositionsOnlyVariantIsBitIdentical) {
  std::vector<PointCloud> clouds = {random_cloud(30000, 20.0, 11), random_cloud(4000, 3.0, 12),
                                    random_cloud(5000, 20.0, 13, {500000.0, 5400000.0, 300.0}),
                                    random_cloud(3000, 30000.0, 14)};
  PointCloud faces;  // on the faces of 0.2 m / 0.05 m voxels, both signs
  for (int i = -40; i <= 40; ++i) faces.xyz.push_back(Eigen::Vector3d(0.2 * i, -0.05 * i, 0.1 * (i % 7)));
  clouds.push_back(faces);
  clouds[1].xyz[17] = Eigen::Vector3d(NAN, 0.0, 0.0);
  clouds[1].xyz[18] = Eigen::Vector3d(0.0, 0.0, -INFINITY);
  std::vector<Eigen::Vector3d> out = {Eigen::Vector3d(9, 9, 9)};  // stale content must not survive
  for (const PointCloud& c : clouds)
    for (double v : {0.2, 0.05, 0.01}) {
      voxel_downsample_xyz(c.xyz, v, out);
      const PointCloud ref = voxel_downsample(c, v, 1);
      ASSERT_EQ(out.size(), ref.size()) << "voxel " << v;
      for (size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], ref.xyz[i]) << "voxel " << v << " centroid " << i;
    }
  voxel_downsample_xyz({}, 0.1, out);
  EXPECT_TRUE(out.empty());
  EXPECT_THROW(voxel_downsample_xyz(clouds[0].xyz, 0.0, out), Error);
}

// Every voxel of a 2.4 m cube occupied (3 points each, the cube's voxels in a shuffled order): the
// positions-only path's blocks of 8^3 voxels are full, and their voxel lists must hold all 512
// (the branch-free list writes one entry past the last voxel). Same centroids as the generic path.
TEST(VoxelGrid, FullBlocksOfVoxelsMatchTheGenericPath) {
  const double v = 0.1;
  std::vector<Eigen::Vector3d> cells;
  for (int x = 0; x < 24; ++x)
    for (int y = 0; y < 24; ++y)
      for (int z = 0; z < 24; ++z) cells.push_back(Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5) * v);
  std::shuffle(cells.begin(), cells.end(), std::mt19937(7));
  PointCloud c;
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(-0.02, 0.01, 0.0), Eigen::Vector3d(0.01, -0.03, 0.02),
                                   Eigen::Vector3d(0.0, 0.02, -0.04)})
    for (const Eigen::Vector3d& p : cells) c.xyz.push_back(p + d);
  std::vector<Eigen::Vector3d> out;
  voxel_downsample_xyz(c.xyz, v, out);
  const PointCloud ref = voxel_downsample(c, v, 1);
  ASSERT_EQ(ref.size(), cells.size());
  ASSERT_EQ(out.size(), ref.size());
  for (size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], ref.xyz[i]) << "centroid " << i;
}

// A point whose voxel index does not fit (|x| / voxel > 1e18) is a usage error naming the first such
// finite point, in both paths; a non-finite point before it is skipped, a far one is not.
TEST(VoxelGrid, PointTooFarFromOriginIsNamed) {
  PointCloud c;
  c.xyz = {{0.0, 0.0, 0.0}, {NAN, 1e30, 0.0}, {1.0, 2.0, 3.0}, {0.0, -5e16, 0.0}, {1e17, 0.0, 0.0}};
  for (int path = 0; path < 2; ++path) {
    try {
      std::vector<Eigen::Vector3d> out;
      if (path == 0) voxel_downsample(c, 0.01, 1);
      else voxel_downsample_xyz(c.xyz, 0.01, out);
      ADD_FAILURE() << "no error, path " << path;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("point 3 is too far"), std::string::npos) << e.what();
    }
  }
  c.xyz[3] = {0.0, -5e15, 0.0};  // 5e17 voxels: fits
  c.xyz[4] = {1e15, 0.0, 0.0};
  EXPECT_NO_THROW(voxel_downsample(c, 0.01, 1));
}

// Voxel indices from the library's floor (no libm call) agree with std::floor on faces and
// just off them: every point of a voxel face lands in the voxel above it, as floor() says.
TEST(VoxelGrid, FaceAndNearFacePointsFollowStdFloor) {
  PointCloud c;
  for (int i = -50; i <= 50; ++i)
    for (double eps : {0.0, 1e-12, -1e-12}) c.xyz.push_back(Eigen::Vector3d(i * 0.25 + eps, 0.0, 0.0));
  const PointCloud out = voxel_downsample(c, 0.25, 1);
  std::map<int64_t, std::pair<double, int>> ref;  // voxel -> (sum x, n), std::floor of x * (1 / 0.25)
  for (const auto& p : c.xyz) {
    auto& e = ref[static_cast<int64_t>(std::floor(p.x() * (1.0 / 0.25)))];
    e.first += p.x();
    ++e.second;
  }
  ASSERT_EQ(out.size(), ref.size());
  size_t r = 0;
  for (const auto& [k, e] : ref) EXPECT_EQ(out.xyz[r++].x(), e.first / e.second) << "voxel " << k;
}
