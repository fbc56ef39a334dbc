// The output map (CentroidVoxelMap) against the plain per-voxel accumulation it must reproduce bit
// for bit (float offsets from the voxel centre summed in point order, double time sums), on a walk
// that goes up and down a corridor at UTM-sized coordinates: a reference for any rework of the map
// (a brick map with cold compaction was tried, commit 71fd5c0: see BENCHMARK.md).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <thread>
#include <unordered_map>

#include <unistd.h>

#include "../../src/mapping/map_table.hpp"
#include "../../src/mapping/voxel_hash.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/mapping/voxel_map.hpp"
#include "wearmap/preprocess/filters.hpp"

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
  size_t order = 0;  // rank of the voxel's first point over the whole walk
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
      if (fresh) {
        r.sweep = b.sweep;
        r.order = ref.size() - 1;
      }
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

void expect_bit_identical(const std::vector<Batch>& batches) {
  const double voxel = 0.02;
  CentroidVoxelMap map(voxel);
  for (const Batch& b : batches) map.add(b.xyz, b.intensity, b.time, b.sweep);
  const std::map<Key, Ref> ref = reference(batches, voxel);
  const Eigen::Vector3d origin = batches[0].xyz[0];
  const PointCloud c = map.cloud();
  ASSERT_EQ(c.size(), ref.size());
  EXPECT_EQ(key_of(c.xyz[0], origin, voxel), (Key{0, 0, 0})) << "insertion order: the first point's voxel first";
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
    ASSERT_EQ(r.order, i) << "the map's points in the order of each voxel's first point";
  }
  // take_cloud() gives the same cloud and leaves the map empty (and usable).
  const PointCloud t = map.take_cloud();
  EXPECT_EQ(t.xyz, c.xyz);
  EXPECT_EQ(t.time, c.time);
  EXPECT_EQ(t.intensity, c.intensity);
  EXPECT_EQ(t.sweep, c.sweep);
  EXPECT_EQ(map.size(), 0u);
  // The two-step form (the pipeline's: a Batcher on one thread, add(batch) on another) gives the
  // same cloud, also into the emptied map.
  CentroidVoxelMap::Batcher batcher(voxel);
  std::vector<CentroidVoxelMap::Batch> prepared(batches.size());
  std::thread prepare([&] {
    for (size_t k = 0; k < batches.size(); ++k) {
      batcher.prepare(batches[k].xyz, prepared[k]);
      prepared[k].intensity = batches[k].intensity;
      prepared[k].time_s = batches[k].time;
      prepared[k].sweep = batches[k].sweep;
    }
  });
  prepare.join();
  for (const auto& b : prepared) map.add(b);
  const PointCloud two_step = map.cloud();
  EXPECT_EQ(two_step.xyz, c.xyz);
  EXPECT_EQ(two_step.time, c.time);
  EXPECT_EQ(two_step.intensity, c.intensity);
  EXPECT_EQ(two_step.sweep, c.sweep);
}

}  // namespace

TEST(OutputMap, BitIdenticalToPerVoxelAccumulationInPointOrder) { expect_bit_identical(walk(1, 40, 20000)); }

// Dense batches: most voxels get several points of the same batch, not next to each other (the map
// groups a batch's points by voxel before merging them: the sums must keep point order).
TEST(OutputMap, BitIdenticalWithManyPointsPerVoxelInABatch) { expect_bit_identical(walk(2, 8, 150000)); }

// The first sweep of a voxel is not stored per voxel (it follows from the add() that appended it):
// sweep indices that go back and forth (a second LiDAR's sweeps merged late), and batches that add no
// new voxel (the same points again) between them.
TEST(OutputMap, FirstSweepWithSweepIndicesOutOfOrder) {
  std::vector<Batch> batches = walk(3, 30, 20000);
  const uint32_t pattern[] = {7, 3, 3, 9, 2, 9, 0, 5};
  for (size_t k = 0; k < batches.size(); ++k) batches[k].sweep = pattern[k % 8] + static_cast<uint32_t>(k / 8) * 10;
  for (size_t k : {4u, 11u, 20u}) {
    Batch again = batches[k - 1];
    again.sweep = 1000 + static_cast<uint32_t>(k);
    batches.insert(batches.begin() + static_cast<std::ptrdiff_t>(k), again);
  }
  expect_bit_identical(batches);
}

// The map keeps a voxel's key as its hash (mix64), split between its table and its record.
TEST(OutputMap, HashOfTheKeyIsInvertible) {
  std::mt19937_64 rng(5);
  std::vector<uint64_t> keys = {0, 1, ~uint64_t{0}, uint64_t{1} << 63, 0x7FFFFFFFFFFFFFFFULL};
  for (int i = 0; i < 100000; ++i) keys.push_back(rng());
  for (uint64_t k : keys) ASSERT_EQ(detail::unmix64(detail::mix64(k)), k) << k;
}

// The key -> slot table through many grows, each prepared by committing the next table over the
// last 1/8 of the growth (MapTable::commit_next): every key keeps its slot, none is lost or doubled.
TEST(OutputMap, TableKeepsEverySlotThroughPreparedGrows) {
  detail::MapTable table(75);
  std::mt19937_64 rng(9);
  std::vector<uint64_t> keys;
  std::unordered_map<uint64_t, uint32_t> truth;
  const auto key_of = [&keys](uint32_t slot) { return keys[slot]; };
  size_t committed_seen = 0;
  for (int batch = 0; batch < 60; ++batch) {
    table.reserve(table.size() + 20000);
    // The table's own bytes are a power of two; more are the next table's committed pages.
    const size_t bytes = table.memory_bytes();
    if ((bytes & (bytes - 1)) != 0) ++committed_seen;
    for (int i = 0; i < 20000; ++i) {
      // Half the lookups are keys inserted before (an earlier batch or this one).
      const uint64_t k = (i % 2 && !keys.empty()) ? keys[rng() % keys.size()] : rng() >> 20;
      bool inserted = false;
      const uint32_t slot = table.find_or_insert(k, detail::mix64(k), static_cast<uint32_t>(keys.size()), key_of, &inserted);
      const auto it = truth.find(k);
      if (it == truth.end()) {
        ASSERT_TRUE(inserted);
        ASSERT_EQ(slot, keys.size());
        truth.emplace(k, slot);
        keys.push_back(k);
      } else {
        ASSERT_FALSE(inserted);
        ASSERT_EQ(slot, it->second);
      }
    }
  }
  EXPECT_EQ(table.size(), truth.size());
  EXPECT_GT(committed_seen, 0u);  // the next table was being committed in some batches
  for (const auto& [k, slot] : truth) {
    bool inserted = true;
    ASSERT_EQ(table.find_or_insert(k, detail::mix64(k), 0, key_of, &inserted), slot);
    ASSERT_FALSE(inserted);
  }
}

// Batches must come from the map's one Batcher: another one's keys are relative to another origin.
TEST(OutputMap, BatchOfAnotherBatcherIsRejected) {
  CentroidVoxelMap map(0.02);
  CentroidVoxelMap::Batcher a(0.02), b(0.02);
  CentroidVoxelMap::Batch first, second;
  a.prepare({Eigen::Vector3d(1, 2, 3)}, first);
  first.time_s = {0.0};
  b.prepare({Eigen::Vector3d(5, 2, 3)}, second);
  second.time_s = {0.1};
  map.add(first);
  EXPECT_THROW(map.add(second), std::invalid_argument);
  CentroidVoxelMap::Batch bad = first;
  bad.time_s.clear();
  EXPECT_THROW(map.add(bad), std::invalid_argument);  // sizes differ
  EXPECT_EQ(map.size(), 1u);
}

// take_cloud() on two threads (one the positions, one the attributes, the chunks freed by the one
// that ends second) and with the anchor move folded in: the same cloud as cloud() followed by
// transform_in_place, bit for bit; on a map of more than two 16 MB record chunks.
TEST(OutputMap, TakeCloudOnTwoThreadsAndMovedIsBitIdentical) {
  const auto build = [] {
    CentroidVoxelMap map(0.02);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> in(0.001, 0.019);
    for (uint32_t sweep = 0; sweep < 12; ++sweep) {  // ~1.1 M voxels of ~2 points
      std::vector<Eigen::Vector3d> pts;
      std::vector<float> intensity;
      std::vector<double> time;
      for (int i = 0; i < 200000; ++i) {
        const int v = static_cast<int>(sweep) * 100000 + i / 2;
        pts.emplace_back(612345.0 + 0.02 * (v % 100) + in(rng), 5123456.0 + 0.02 * ((v / 100) % 100) + in(rng),
                         250.0 + 0.02 * (v / 10000) + in(rng));
        intensity.push_back(static_cast<float>(i % 255));
        time.push_back(1.7e9 + sweep * 0.1 + i * 1e-6);
      }
      map.add(pts, intensity, time, sweep);
    }
    return map;
  };
  CentroidVoxelMap reference_map = build();
  ASSERT_GT(reference_map.size(), 2u * 524288u) << "voxels: more than two chunks of records";
  const PointCloud c = reference_map.cloud();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-612000.0, -5123000.0, 3.5);
  PointCloud moved = c;
  transform_in_place(moved, T);
  const Eigen::Isometry3d* moves[] = {nullptr, &T};
  for (int threads : {1, 2}) {
    for (const Eigen::Isometry3d* move : moves) {
      CentroidVoxelMap map = build();
      const PointCloud t = map.take_cloud(threads, move);
      const PointCloud& want = move ? moved : c;
      EXPECT_TRUE(t.xyz == want.xyz) << threads << " threads, moved " << (move != nullptr);
      EXPECT_TRUE(t.time == want.time && t.sweep == want.sweep && t.intensity == want.intensity) << threads;
      EXPECT_EQ(map.size(), 0u);
    }
  }
}

// Under a memory budget the map goes to disk and is merged there after the walk (issue #5's memory
// target). A budget of 1 byte spills after the first batch and then whenever the map holds as many voxels, so most voxels of the walk (which
// goes up and down a corridor) is merged from several records: against the per-voxel reference,
// centroids within 1e-6 m, mean times within 1e-5 s (sums of ~1.7e9 s in another order), the same
// first sweep; within each of the 64 x 16 parts of the merge (the hash's top 10 bits) the voxels in
// the order of their first point.
TEST(OutputMap, SpilledToDiskUnderABudgetMergesToTheSameVoxels) {
  const double voxel = 0.02;
  const std::vector<Batch> batches = walk(1, 40, 20000);
  const std::map<Key, Ref> ref = reference(batches, voxel);
  const Eigen::Vector3d origin = batches[0].xyz[0];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-612000.0, -5123000.0, 3.5);
  const Eigen::Isometry3d* moves[] = {nullptr, &T};
  for (const Eigen::Isometry3d* move : moves) {
    CentroidVoxelMap map(voxel);
    map.set_spill(std::filesystem::temp_directory_path(), 1);
    for (const Batch& b : batches) map.add(b.xyz, b.intensity, b.time, b.sweep);
    // At the first spill the map holds one batch's voxels; it spills again whenever it holds as many.
    EXPECT_GE(map.spills(), batches.size() / 2) << "spills";
    EXPECT_GT(map.spilled_bytes(), 40u * ref.size());
    const ChunkedCloud disk = map.take_chunked(2, move);
    ASSERT_FALSE(disk.in_memory());
    const PointCloud c = disk.load();
    ASSERT_EQ(c.size(), ref.size());
    ASSERT_EQ(disk.size(), ref.size());
    const Eigen::Isometry3d T_map_dst = move ? move->inverse() : Eigen::Isometry3d::Identity();
    std::vector<size_t> last_order(1024, 0);
    std::vector<bool> seen(1024, false);
    size_t checked = 0;
    for (size_t i = 0; i < c.size(); ++i) {
      const Eigen::Vector3d p = T_map_dst * c.xyz[i];
      const Key k = key_of(p, origin, voxel);
      const auto it = ref.find(k);
      ASSERT_NE(it, ref.end()) << i;
      const Ref& r = it->second;
      const Eigen::Vector3d want = origin + r.sum / r.count;
      ASSERT_LT((p - want).norm(), 1e-6) << i << ": centroid (m)";
      ASSERT_NEAR(c.time[i], r.time / r.count, 1e-5) << i;
      ASSERT_NEAR(c.intensity[i], r.isum / r.count, 1e-3) << i;
      ASSERT_EQ(c.sweep[i], r.sweep) << i;
      const uint64_t hash = detail::mix64(detail::KeyPacker::pack(k[0], k[1], k[2]));
      const size_t bucket = hash >> 54;
      if (seen[bucket]) {
        ASSERT_GT(r.order, last_order[bucket]) << i << ": first-insertion order within a part";
      }
      seen[bucket] = true, last_order[bucket] = r.order;
      ++checked;
    }
    EXPECT_EQ(checked, ref.size());
    EXPECT_EQ(map.size(), 0u);
  }
}

// The writers stream a map on disk chunk by chunk: the same bytes as from the whole cloud.
TEST(OutputMap, MapOnDiskWritesTheSameLasAndPlyBytes) {
  const std::vector<Batch> batches = walk(3, 12, 20000);
  CentroidVoxelMap map(0.02);
  map.set_spill(std::filesystem::temp_directory_path(), 1);
  for (const Batch& b : batches) map.add(b.xyz, b.intensity, b.time, b.sweep);
  const ChunkedCloud disk = map.take_chunked();
  ASSERT_FALSE(disk.in_memory());
  const PointCloud whole = disk.load();
  const auto dir = std::filesystem::temp_directory_path();
  ChunkedCloud::Writer w(dir, true);  // the same points read back in chunks of 7777 (and a partial one)
  w.chunk_points(7777);
  w.append(whole);
  const ChunkedCloud chunked = w.finish();
  size_t chunks = 0;
  chunked.for_each_chunk([&chunks](const PointCloud&) { ++chunks; });
  ASSERT_GT(chunks, 10u);
  const auto bytes = [](const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  for (const char* ext : {".las", ".ply"}) {
    const auto a = dir / (std::string("wearmap_disk_map_") + std::to_string(::getpid()) + ext);
    const auto b = dir / (std::string("wearmap_mem_map_") + std::to_string(::getpid()) + ext);
    write_cloud(b, whole);
    const std::string db = bytes(b);
    EXPECT_GT(db.size(), whole.size() * 20) << ext;
    for (const ChunkedCloud* c : {&disk, &chunked}) {
      write_cloud(a, *c);
      EXPECT_TRUE(bytes(a) == db) << ext << ": the streamed file differs";
    }
    std::filesystem::remove(a);
    std::filesystem::remove(b);
  }
}
