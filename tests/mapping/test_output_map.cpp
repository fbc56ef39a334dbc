// The output map (CentroidVoxelMap, bricks + cold compaction) against two references: the plain
// per-voxel accumulation it must reproduce bit for bit while bricks are hot (float offsets from the
// voxel centre summed in point order: what the 40-byte-record hash did), and a brute-force double
// std::map for the compacted bricks (centroid within 1 um, time within 3 us after 4-5 compactions, intensity within 0.01).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <random>

#include "wearmap/mapping/voxel_map.hpp"

using namespace wearmap;

namespace {

struct Batch {
  std::vector<Eigen::Vector3d> xyz;
  std::vector<float> intensity;
  std::vector<double> time;
  uint32_t sweep = 0;
};

// A walk along a corridor at UTM-sized coordinates: each batch sees a 6 m stretch of two walls and
// the floor around the walker, who goes up and down the corridor (so bricks go cold and come back).
std::vector<Batch> walk(unsigned seed, int batches, int per_batch) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.004);
  const Eigen::Vector3d offset(612345.0, 5123456.0, 250.0);
  std::vector<Batch> out;
  for (int k = 0; k < batches; ++k) {
    const double phase = std::fmod(k * 0.4, 40.0), x0 = phase < 20.0 ? phase : 40.0 - phase;
    Batch b;
    b.sweep = static_cast<uint32_t>(k / 2);  // two LiDARs: two batches per sweep index
    for (int i = 0; i < per_batch; ++i) {
      const double a = x0 - 3.0 + 6.0 * u(rng), h = 2.5 * u(rng);
      Eigen::Vector3d p;
      switch (i % 3) {
        case 0: p = {a, 2.0 * u(rng), noise(rng)}; break;
        case 1: p = {a, noise(rng), h}; break;
        default: p = {a, 2.0 + noise(rng), h}; break;
      }
      b.xyz.push_back(p + offset);
      b.intensity.push_back(static_cast<float>(std::floor(255.0 * u(rng))));
      b.time.push_back(1.7e9 + 0.05 * k + 1e-5 * i);
    }
    out.push_back(std::move(b));
  }
  return out;
}

struct Ref {  // one voxel, both ways
  float off[3] = {0, 0, 0};
  float intensity = 0.0f;
  double time = 0.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double isum = 0.0;
  uint32_t count = 0, sweep = 0;
};
using Key = std::array<long, 3>;

Key key_of(const Eigen::Vector3d& p, const Eigen::Vector3d& origin, double voxel) {
  const Eigen::Vector3d q = ((p - origin) / voxel).array().floor();
  return {long(q.x()), long(q.y()), long(q.z())};
}

std::map<Key, Ref> reference(const std::vector<Batch>& batches, double voxel) {
  const Eigen::Vector3d origin = batches[0].xyz[0];
  std::map<Key, Ref> ref;
  for (const Batch& b : batches)
    for (size_t i = 0; i < b.xyz.size(); ++i) {
      const Key k = key_of(b.xyz[i], origin, voxel);
      auto [it, fresh] = ref.try_emplace(k);
      Ref& r = it->second;
      if (fresh) r.sweep = b.sweep;
      const Eigen::Vector3d c = (Eigen::Vector3d(k[0], k[1], k[2]).array() + 0.5).matrix() * voxel;
      const Eigen::Vector3d off = (b.xyz[i] - origin) - c;
      for (int a = 0; a < 3; ++a) r.off[a] += static_cast<float>(off[a]);
      r.intensity += b.intensity[i];
      r.time += b.time[i];
      r.sum += b.xyz[i] - origin;
      r.isum += b.intensity[i];
      ++r.count;
    }
  return ref;
}

}  // namespace

TEST(OutputMap, HotBricksAreBitIdenticalToPerVoxelAccumulation) {
  const double voxel = 0.02;
  const std::vector<Batch> batches = walk(1, 40, 20000);
  CentroidVoxelMap map(voxel, 1000000);  // never cold
  for (const Batch& b : batches) map.add(b.xyz, b.intensity, b.time, b.sweep);
  const std::map<Key, Ref> ref = reference(batches, voxel);
  const Eigen::Vector3d origin = batches[0].xyz[0];
  const PointCloud c = map.cloud();
  ASSERT_EQ(c.size(), ref.size());
  EXPECT_EQ(map.cold_voxels(), 0u);
  EXPECT_EQ(key_of(c.xyz[0], origin, voxel), (Key{0, 0, 0})) << "the first point's brick comes first";
  for (size_t i = 0; i < c.size(); ++i) {
    const Key k = key_of(c.xyz[i], origin, voxel);
    const auto it = ref.find(k);
    ASSERT_NE(it, ref.end()) << i;
    const Ref& r = it->second;
    const double inv = 1.0 / r.count;
    // The centre as the map computes it: origin + (key + 0.5) * voxel.
    const Eigen::Vector3d centre = origin + (Eigen::Vector3d(k[0], k[1], k[2]).array() + 0.5).matrix() / (1.0 / voxel);
    EXPECT_EQ(c.xyz[i], centre + Eigen::Vector3d(r.off[0], r.off[1], r.off[2]) * inv) << i;
    EXPECT_EQ(c.time[i], r.time * inv) << i;
    EXPECT_EQ(c.intensity[i], static_cast<float>(r.intensity * inv)) << i;
    EXPECT_EQ(c.sweep[i], r.sweep) << i;
  }
}

TEST(OutputMap, ColdBricksWithin1umAnd3us) {
  const double voxel = 0.02;
  const std::vector<Batch> batches = walk(2, 240, 6000);  // the walker passes each place 4-5 times
  CentroidVoxelMap hot(voxel, 1000000), cold(voxel, 4);
  size_t most_cold = 0;
  for (const Batch& b : batches) {
    hot.add(b.xyz, b.intensity, b.time, b.sweep);
    cold.add(b.xyz, b.intensity, b.time, b.sweep);
    most_cold = std::max(most_cold, cold.cold_voxels());
  }
  ASSERT_EQ(cold.size(), hot.size());
  EXPECT_GT(most_cold, cold.size() / 2) << "most of the map was compacted at some point";
  EXPECT_GT(cold.cold_voxels(), 0u);
  EXPECT_LT(cold.memory_bytes(), 0.75 * hot.memory_bytes());
  // Same bricks in the same order hot or cold, so the clouds correspond point by point; the hot
  // map is the exact accumulation (the test above), so the difference is the compaction's rounding.
  // (Matching voxels by the centroid's position instead is ambiguous: a centroid may lie on a face.)
  const PointCloud c = cold.cloud(), h = hot.cloud();
  ASSERT_EQ(c.size(), reference(batches, voxel).size());
  double worst_m = 0.0, worst_s = 0.0, worst_i = 0.0;
  for (size_t i = 0; i < c.size(); ++i) {
    worst_m = std::max(worst_m, (c.xyz[i] - h.xyz[i]).norm());
    worst_s = std::max(worst_s, std::abs(c.time[i] - h.time[i]));
    worst_i = std::max(worst_i, double(std::abs(c.intensity[i] - h.intensity[i])));
    EXPECT_EQ(c.sweep[i], h.sweep[i]) << i;
  }
  EXPECT_LT(worst_m, 1e-6) << "m";
  EXPECT_LT(worst_s, 3e-6) << "s: 0.5 us rounding per compaction, the walker comes back 4-5 times";
  EXPECT_LT(worst_i, 0.01);
  EXPECT_GT(worst_m, 0.0) << "the compaction rounds: the comparison is not vacuous";
}

TEST(OutputMap, ChunksAndTakenCloudEqualTheCloud) {
  const std::vector<Batch> batches = walk(3, 60, 5000);
  CentroidVoxelMap map(0.02, 3);
  for (const Batch& b : batches) map.add(b.xyz, b.intensity, b.time, b.sweep);
  const PointCloud c = map.cloud();
  PointCloud joined;
  size_t chunks = 0;
  map.for_each_chunk(4096, [&](const PointCloud& part) {
    EXPECT_LE(part.size(), 4096u);
    EXPECT_GT(part.size(), 0u);
    joined.append(part);
    ++chunks;
  });
  EXPECT_GT(chunks, 3u);
  EXPECT_TRUE(joined.xyz == c.xyz && joined.time == c.time && joined.sweep == c.sweep && joined.intensity == c.intensity);
  const PointCloud taken = map.take_cloud();
  EXPECT_TRUE(taken.xyz == c.xyz && taken.time == c.time && taken.sweep == c.sweep && taken.intensity == c.intensity);
  EXPECT_EQ(map.size(), 0u);
}

// Counts above 65535 cannot be compacted: that brick stays hot (exact), the others go cold.
TEST(OutputMap, AVoxelWithMoreThan65535PointsStaysExact) {
  CentroidVoxelMap map(0.02, 1);
  std::vector<Eigen::Vector3d> pts(70000, Eigen::Vector3d(0.005, 0.005, 0.005));
  pts[0] = Eigen::Vector3d::Zero();
  std::vector<double> t(pts.size(), 5.0);
  map.add(pts, {}, t, 0);
  for (int k = 1; k <= 16; ++k) map.add({Eigen::Vector3d(1.0 + k, 0.0, 0.0)}, {}, {5.0 + k}, k);
  const PointCloud c = map.cloud();
  ASSERT_EQ(c.size(), 17u);
  // 5 um: float sums of 70000 offsets (as the 40-byte records had); compacting would add 0.15 um more
  EXPECT_NEAR(c.xyz[0].x(), (69999 * 0.005) / 70000, 5e-6);
  EXPECT_EQ(c.time[0], 5.0);
  EXPECT_GT(map.cold_voxels(), 0u);
  EXPECT_LT(map.cold_voxels(), 17u);
}
