// Unit tests of the pipeline's internal parts: the evaluation's nearest-neighbour grid against brute
// force and against the kd-tree it replaced, the output map at UTM-sized coordinates, the bounded
// queue between the stages, the report's in-place floor-plan cut.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <random>
#include <thread>

#include "../../src/mapping/nn_grid.hpp"
#include "../../src/mapping/pipeline_queue.hpp"
#include "wearmap/core/atomic_file.hpp"
#include "wearmap/eval/cloud_metrics.hpp"
#include "wearmap/mapping/voxel_map.hpp"
#include "wearmap/preprocess/kdtree.hpp"
#include "wearmap/report/render.hpp"

using namespace wearmap;

namespace {

// Points on the walls and floor of a 10 x 6 x 3 m room, offset to UTM-sized coordinates.
std::vector<Eigen::Vector3d> room(std::mt19937& rng, size_t n, const Eigen::Vector3d& offset) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<Eigen::Vector3d> pts;
  for (size_t i = 0; i < n; ++i) {
    const double a = u(rng) * 10.0, b = u(rng) * 6.0, h = u(rng) * 3.0;
    Eigen::Vector3d p;
    switch (i % 4) {
      case 0: p = {a, b, noise(rng)}; break;           // floor
      case 1: p = {a, noise(rng), h}; break;           // wall y = 0
      case 2: p = {a, 6.0 + noise(rng), h}; break;     // wall y = 6
      default: p = {10.0 + noise(rng), b, h}; break;   // wall x = 10
    }
    pts.push_back(p + offset);
  }
  return pts;
}

double brute_nearest_sq(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : pts) best = std::min(best, (p - q).squaredNorm());
  return best;
}

}  // namespace

// Exact within float round-off (1e-6 m) for queries on the surfaces, off them, and far outside the
// room (beyond the grid's ring search: the brute-force fallback).
TEST(NnGrid, NearestMatchesBruteForceNearAndFar) {
  std::mt19937 rng(11);
  const Eigen::Vector3d offset(500000.0, 5000000.0, 100.0);
  const std::vector<Eigen::Vector3d> pts = room(rng, 20000, offset);
  detail::NnGrid grid(0.25);
  grid.add(std::vector<Eigen::Vector3d>(pts.begin(), pts.begin() + 10000));
  grid.add(std::vector<Eigen::Vector3d>(pts.begin() + 10000, pts.end()));
  ASSERT_EQ(grid.size(), pts.size());
  std::uniform_real_distribution<double> u(-6.0, 16.0);
  int far = 0;
  for (int i = 0; i < 600; ++i) {
    const Eigen::Vector3d q = offset + Eigen::Vector3d(u(rng), u(rng) * 0.7, u(rng) * 0.4);
    const double ref = std::sqrt(brute_nearest_sq(pts, q));
    far += ref > 2.0;
    EXPECT_NEAR(std::sqrt(grid.nearest_sq(q)), ref, 1e-6) << "query " << i;
  }
  EXPECT_GT(far, 20) << "some queries must be beyond the ring search (the fallback)";
  EXPECT_TRUE(std::isinf(detail::NnGrid(0.25).nearest_sq(offset)));
}

// The evaluation's case: queries 0-8 cm from the surfaces (the nearest point in the query's cell or
// one of its 26 neighbours, the rings the search handles without its general loop), at every
// position inside a cell, against brute force on the same float coordinates' round-off (1e-6 m).
TEST(NnGrid, NearSurfaceQueriesMatchBruteForce) {
  std::mt19937 rng(13);
  const Eigen::Vector3d offset(500000.0, 5000000.0, 100.0);
  const std::vector<Eigen::Vector3d> pts = room(rng, 6000, offset);  // sparse: 1-3 points per 25 cm cell
  detail::NnGrid grid(0.25);
  grid.add(pts);
  std::uniform_real_distribution<double> jitter(-0.08, 0.08);
  std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
  int beyond_own_cell = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d q = pts[pick(rng)] + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
    const double ref = std::sqrt(brute_nearest_sq(pts, q));
    const Eigen::Vector3d u = (q - pts[0]) / 0.25;  // the grid's cells start at its first point
    const Eigen::Vector3d fr = u - u.array().floor().matrix();
    beyond_own_cell += ref > 0.25 * std::min({fr.minCoeff(), 1.0 - fr.maxCoeff()});
    ASSERT_NEAR(std::sqrt(grid.nearest_sq(q)), ref, 1e-6) << "query " << i;
  }
  EXPECT_GT(beyond_own_cell, 1000) << "most queries must need the neighbouring cells";
}

// A cleared and refilled grid (what the evaluation does with the previous sweep every sweep, its
// cells' memory reused) answers exactly like a fresh grid of the same points, bit for bit, near and
// beyond the ring search; cleared, it is empty.
TEST(NnGrid, ClearedAndRefilledEqualsFresh) {
  std::mt19937 rng(12);
  const Eigen::Vector3d offset(400000.0, 4500000.0, 80.0);
  detail::NnGrid reused(0.25, 0.05);
  reused.add(room(rng, 15000, offset + Eigen::Vector3d(3.0, -2.0, 0.5)));  // a different first sweep
  reused.clear();
  EXPECT_TRUE(reused.empty());
  EXPECT_TRUE(std::isinf(reused.nearest_sq(offset)));
  const std::vector<Eigen::Vector3d> pts = room(rng, 12000, offset);
  reused.add(pts);
  detail::NnGrid fresh(0.25, 0.05);
  fresh.add(pts);
  ASSERT_EQ(reused.size(), fresh.size());
  std::uniform_real_distribution<double> u(-6.0, 16.0);
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d q = offset + Eigen::Vector3d(u(rng), u(rng) * 0.7, u(rng) * 0.4);
    ASSERT_EQ(reused.nearest_sq(q), fresh.nearest_sq(q)) << "query " << i;
  }
  detail::NnGrid plain(0.25), plain_fresh(0.25);  // without deduplication, after a clear
  plain.add(room(rng, 5000, offset - Eigen::Vector3d(7.0, 1.0, 0.0)));
  plain.clear();
  plain.add(pts);
  plain_fresh.add(pts);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d q = offset + Eigen::Vector3d(u(rng), u(rng) * 0.7, u(rng) * 0.4);
    ASSERT_EQ(plain.nearest_sq(q), plain_fresh.nearest_sq(q)) << "query " << i;
    // Float coordinates relative to the grid's origin (up to ~20 m here: ulp 2 um): 1e-5 m.
    EXPECT_NEAR(std::sqrt(plain.nearest_sq(q)), std::sqrt(brute_nearest_sq(pts, q)), 1e-5) << "query " << i;
  }
}

// Deduplication keeps the first point of each voxel (what the kd-tree evaluation's NearPointMap kept).
TEST(NnGrid, DedupKeepsFirstPointPerVoxel) {
  detail::NnGrid grid(0.25, 0.05);
  grid.add({{0.0, 0.0, 0.0}, {0.01, 0.0, 0.0}, {0.06, 0.0, 0.0}});
  EXPECT_EQ(grid.size(), 2u);
  EXPECT_NEAR(std::sqrt(grid.nearest_sq({0.02, 0.0, 0.0})), 0.02, 1e-7) << "the second point was dropped";
}

// The per-sweep RMSE the pipeline reports, grid vs kd-tree (the evaluation before): within 1 mm
// by requirement, in fact equal to float round-off.
TEST(NnGrid, SweepRmseAgreesWithKdTreeWithin1mm) {
  std::mt19937 rng(5);
  const Eigen::Vector3d offset(300000.0, 4000000.0, 50.0);
  const std::vector<Eigen::Vector3d> fixed = room(rng, 30000, offset);
  std::vector<Eigen::Vector3d> moving = room(rng, 4000, offset + Eigen::Vector3d(0.02, -0.01, 0.015));
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < 40; ++i) moving.push_back(offset + Eigen::Vector3d(5 + u(rng), 3 + u(rng), 8 + u(rng)));  // outliers
  detail::NnGrid grid(0.25);
  grid.add(fixed);
  const CloudDistanceStats a = nn_distance_stats(moving, KdTree(fixed), 0.1, 2);
  const CloudDistanceStats b =
      nn_distance_stats(moving, [&grid](const Eigen::Vector3d& p) { return grid.nearest_sq(p); }, 0.1, 2);
  EXPECT_NEAR(a.rmse_m, b.rmse_m, 1e-3);
  EXPECT_NEAR(a.rmse_m, b.rmse_m, 1e-6) << "exact up to float round-off";
  EXPECT_NEAR(a.inlier_rmse_m, b.inlier_rmse_m, 1e-6);
  EXPECT_DOUBLE_EQ(a.fitness, b.fitness);
  EXPECT_GT(a.rmse_m, 0.5) << "the outliers dominate the RMSE: they must be found exactly too";
}

// Float offsets from the voxel centre keep centroids to < 1 um at UTM-sized coordinates.
TEST(CentroidVoxelMap, CentroidsAtUtmCoordinatesWithin1um) {
  std::mt19937 rng(7);
  const Eigen::Vector3d offset(612345.0, 5123456.0, 250.0);
  const std::vector<Eigen::Vector3d> pts = room(rng, 50000, offset);
  CentroidVoxelMap map(0.02);
  map.add(pts, {}, std::vector<double>(pts.size(), 1.7e9), 3);
  std::map<std::array<long, 3>, std::pair<Eigen::Vector3d, int>> ref;
  for (const auto& p : pts) {
    const Eigen::Vector3d q = (p - pts[0]) / 0.02;
    auto& e = ref.try_emplace({long(std::floor(q.x())), long(std::floor(q.y())), long(std::floor(q.z()))},
                              Eigen::Vector3d::Zero(), 0).first->second;
    e.first += p - offset;
    e.second++;
  }
  const PointCloud c = map.cloud();
  ASSERT_EQ(c.size(), ref.size());
  // Insertion order: the first point's voxel first.
  const Eigen::Vector3d q0 = (c.xyz[0] - pts[0]) / 0.02;
  EXPECT_EQ(std::floor(q0.x()), 0.0);
  double worst = 0.0;
  for (size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d q = (c.xyz[i] - pts[0]) / 0.02;
    const auto it = ref.find({long(std::floor(q.x())), long(std::floor(q.y())), long(std::floor(q.z()))});
    ASSERT_NE(it, ref.end()) << i;
    worst = std::max(worst, (it->second.first / it->second.second - (c.xyz[i] - offset)).norm());
    EXPECT_EQ(c.sweep[i], 3u);
    EXPECT_DOUBLE_EQ(c.time[i], 1.7e9);
  }
  EXPECT_LT(worst, 1e-6) << "m";
  const PointCloud taken = map.take_cloud();  // what the pipeline uses: the same cloud, map emptied
  EXPECT_TRUE(taken.xyz == c.xyz && taken.time == c.time && taken.sweep == c.sweep);
  EXPECT_EQ(map.size(), 0u);
}

// ~60 bytes per voxel at a realistic size, added sweep by sweep (std::unordered_map: ~110), and
// every voxel counted once.
TEST(CentroidVoxelMap, MemoryPerVoxelOfALargeMap) {
  std::mt19937 rng(8);
  std::uniform_int_distribution<int> cell(0, 99);
  std::uniform_real_distribution<double> in(0.001, 0.019);
  std::vector<char> seen(100 * 100 * 100, 0);
  CentroidVoxelMap map(0.02);
  size_t distinct = 0;
  for (int sweep = 0; sweep < 24; ++sweep) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 50000; ++i) {
      const int x = cell(rng), y = cell(rng), z = cell(rng);
      if (sweep == 0 && i == 0) {  // the map's origin: a voxel corner
        pts.emplace_back(0.0, 0.0, 0.0);
        distinct += !seen[0]++;
        continue;
      }
      distinct += !seen[(x * 100 + y) * 100 + z]++;
      pts.emplace_back(0.02 * x + in(rng), 0.02 * y + in(rng), 0.02 * z + in(rng));
    }
    map.add(pts, {}, std::vector<double>(pts.size(), 0.0), sweep);
  }
  EXPECT_EQ(map.size(), distinct);
  EXPECT_GT(distinct, 500000u);
  EXPECT_LT(map.memory_bytes() / double(map.size()), 80.0) << "bytes per voxel";
}

// The report's floor-plan cut is drawn in place (RenderOptions::max_z) instead of rendering a copy
// of the points below the cut: the two pictures must be the same, byte for byte.
TEST(RenderCut, MaxZDrawsTheSamePictureAsACopyOfThePointsBelow) {
  std::mt19937 rng(11);
  PointCloud c;
  c.xyz = room(rng, 20000, Eigen::Vector3d(500000.0, 5400000.0, 300.0));
  for (size_t i = 0; i < c.size(); ++i) c.sweep.push_back(static_cast<uint32_t>(i / 500));
  const double z_cut = 301.0;
  std::vector<size_t> below;
  for (size_t i = 0; i < c.size(); ++i)
    if (c.xyz[i].z() <= z_cut) below.push_back(i);
  ASSERT_GT(below.size(), 1000u);
  ASSERT_LT(below.size(), c.size() - 1000);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "wearmap_render_cut";
  std::filesystem::create_directories(dir);
  for (ColorBy by : {ColorBy::Height, ColorBy::Sweep}) {
    RenderOptions o;
    o.color = by;
    const RenderInfo a = render_png(dir / "copy.png", c.select(below), o);
    o.max_z = z_cut;
    const RenderInfo b = render_png(dir / "cut.png", c, o);
    EXPECT_EQ(a.points_drawn, b.points_drawn);
    EXPECT_EQ(a.value_lo, b.value_lo);
    EXPECT_EQ(a.value_hi, b.value_hi);
    EXPECT_EQ(read_file(dir / "copy.png"), read_file(dir / "cut.png")) << "colour by " << int(by);
  }
  std::filesystem::remove_all(dir);
}
