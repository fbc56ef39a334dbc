// The evaluation's fixed-cloud structures against plain references: the block set of the map's
// "first point per voxel" test against std::set, the deduplicating grid against a grid of the
// points a brute-force first-per-voxel pass keeps (bit for bit).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "../../src/mapping/key_set.hpp"
#include "../../src/mapping/nn_grid.hpp"

using namespace wearmap;

// Keys of a 40^3-voxel region around the origin of the packing (negative coordinates wrap into the
// 21-bit fields) and far out, inserted twice in random order: every insert answers as std::set's.
TEST(VoxelBlockSet, InsertAnswersAsStdSet) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> u(-20, 19), far(-1000000, 1000000), pick(0, 9);
  detail::VoxelBlockSet set;
  std::set<uint64_t> ref;
  size_t new_keys = 0;
  for (int batch = 0; batch < 200; ++batch) {
    set.reserve_more(300);
    for (int i = 0; i < 300; ++i) {
      const bool distant = pick(rng) == 0;
      const uint64_t key = detail::KeyPacker::pack(distant ? far(rng) : u(rng), u(rng), distant ? far(rng) : u(rng));
      const bool inserted = set.insert_hashed(key, detail::VoxelBlockSet::hash_of(key));
      ASSERT_EQ(inserted, ref.insert(key).second) << "batch " << batch << " key " << key;
      new_keys += inserted;
    }
  }
  EXPECT_EQ(set.size(), ref.size());
  EXPECT_GT(new_keys, 20000u) << "the region must fill up";
  EXPECT_LT(new_keys, 60000u) << "and keys must repeat";
}

// A deduplicating grid holds exactly the first point of each voxel (of edge 5 cm, counted from the
// first point ever added), over several adds: its nearest distances equal, bit for bit, those of
// a plain grid of the points a std::floor + std::set pass keeps.
TEST(NnGridDedup, EqualsGridOfBruteForceFirstPointPerVoxel) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  const Eigen::Vector3d offset(300000.0, 4200000.0, 50.0);
  detail::NnGrid dedup(0.35, 0.05), plain(0.35);
  std::set<std::tuple<int64_t, int64_t, int64_t>> seen;
  std::vector<Eigen::Vector3d> kept;
  Eigen::Vector3d origin;
  for (int sweep = 0; sweep < 6; ++sweep) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 7001; ++i) {  // a floor and a wall, overlapping from sweep to sweep
      const double a = u(rng) * 4.0 + 0.5 * sweep, b = u(rng) * 3.0;
      pts.push_back(offset + (i % 2 ? Eigen::Vector3d(a, b, noise(rng)) : Eigen::Vector3d(a, 3.0 + noise(rng), b)));
    }
    if (sweep == 0) origin = pts[0];
    for (const Eigen::Vector3d& p : pts) {
      const Eigen::Vector3d q = (p - origin) * (1.0 / 0.05);
      const auto key = std::make_tuple(static_cast<int64_t>(std::floor(q.x())), static_cast<int64_t>(std::floor(q.y())),
                                       static_cast<int64_t>(std::floor(q.z())));
      if (seen.insert(key).second) kept.push_back(p);
    }
    dedup.add(pts);
  }
  plain.add(kept);
  ASSERT_EQ(dedup.size(), kept.size());
  ASSERT_LT(kept.size(), 6u * 7001u) << "some points must be dropped";
  std::uniform_real_distribution<double> qx(-1.0, 8.0), qy(-1.0, 4.0);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d q = offset + Eigen::Vector3d(qx(rng), qy(rng), qy(rng));
    ASSERT_EQ(dedup.nearest_sq(q), plain.nearest_sq(q)) << "query " << i;
  }
}

// The bulk build of the previous-sweep grid (assign) answers as clear() + add() of the same points,
// bit for bit, near the points, in between and beyond the ring search; grown by add() afterwards it
// still answers as a grid built by add() alone.
TEST(NnGridAssign, EqualsClearAndAdd) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d offset(350000.0, 4300000.0, 20.0);
  const auto walls = [&](size_t n, double shift) {
    std::vector<Eigen::Vector3d> pts;
    for (size_t i = 0; i < n; ++i) {
      const double a = u(rng) * 6.0 + shift, b = u(rng) * 2.5;
      pts.push_back(offset + (i % 3 ? Eigen::Vector3d(a, b, 0.01 * u(rng)) : Eigen::Vector3d(a, 2.5, b)));
    }
    return pts;
  };
  detail::NnGrid bulk(0.35), incremental(0.35);
  bulk.add(walls(3000, -4.0));  // earlier content, cleared by assign()
  const std::vector<Eigen::Vector3d> first = walls(9001, 0.0), more = walls(4003, 3.0);
  bulk.assign(first);
  incremental.clear();
  incremental.add(first);
  ASSERT_EQ(bulk.size(), incremental.size());
  std::uniform_real_distribution<double> qx(-3.0, 12.0), qy(-3.0, 6.0);
  for (int i = 0; i < 1500; ++i) {
    const Eigen::Vector3d q = offset + Eigen::Vector3d(qx(rng), qy(rng), qy(rng));
    ASSERT_EQ(bulk.nearest_sq(q), incremental.nearest_sq(q)) << "query " << i;
  }
  bulk.add(more);
  incremental.add(more);
  for (int i = 0; i < 1500; ++i) {
    const Eigen::Vector3d q = offset + Eigen::Vector3d(qx(rng), qy(rng), qy(rng));
    ASSERT_EQ(bulk.nearest_sq(q), incremental.nearest_sq(q)) << "after add, query " << i;
  }
  bulk.assign({});
  EXPECT_TRUE(bulk.empty());
  EXPECT_TRUE(std::isinf(bulk.nearest_sq(offset)));
}
