#pragma once
// Internal to wearmap_mapping: the records of CentroidVoxelMap (voxel_map.cpp) and its spill to
// disk under a memory budget (voxel_spill.cpp).
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "map_table.hpp"
#include "voxel_hash.hpp"
#include "wearmap/mapping/voxel_map.hpp"

namespace wearmap {

using detail::KeyPacker;

// One voxel of the output map, 32 bytes: half a cache line, never two (the chunks are 2 MB-aligned).
// Array of structs on purpose: points land in random voxels, and one record per voxel is one cache
// line touched per point (a struct of arrays would touch five). The centroid is accumulated as float
// offsets from the voxel centre: |offset| <= voxel/2 (1 cm at 2 cm), so float's 24-bit mantissa keeps
// it to well below a micrometre even over thousands of points.
// The key is not stored: hash = mix64(key) is, its low 32 bits here (to confirm a fingerprint match
// of the table), its top 32 bits (the table's fingerprint) in an array beside the records, only
// written and read at the output (mix64 is a bijection: detail::unmix64). The first sweep is not
// stored either: records are appended in insertion order, so it is the sweep of the add() whose range
// of new slots holds the record (Impl::sweep_starts). (Session 6's 40-byte record held both: 2.4
// cache lines per distinct voxel, 209 MB of fresh memory on the 65 s walk.)
struct Acc {
  uint32_t hash_lo = 0;
  uint32_t count = 0;
  double time_sum = 0.0;
  float offset_sum[3] = {0.0f, 0.0f, 0.0f};
  float intensity_sum = 0.0f;
};
static_assert(sizeof(Acc) == 32 && std::is_trivially_copyable_v<Acc>);

// Records in chunks (huge pages, zero-filled: a zero record is an empty voxel): no copy of the
// whole map when it grows, at most one chunk of slack. A chunk must be >= 4 MB to be mmap'ed
// (ZeroedBuffer): with 40-byte records at 4 MB / 40 * 40 = 4 MB - 24 bytes the chunks were calloc'ed
// from the map thread's arena, got no huge pages and were not given back while take_cloud() filled
// the cloud (the 65 s walk's peak: 497 -> 434 MiB with 8 MB chunks, same output).
// Each chunk: kChunk records (16 MB, 2 MB-aligned) then the kChunk hash tops (2 MB): 9 huge pages,
// none half used (8 MB + 1 MB chunks zeroed 10 MB each).
constexpr uint32_t kChunk = (uint32_t{16} << 20) / sizeof(Acc);
constexpr size_t kChunkBytes = size_t{kChunk} * (sizeof(Acc) + sizeof(uint32_t));
static_assert(size_t{kChunk} * sizeof(Acc) >= (size_t{4} << 20), "chunks must take ZeroedBuffer's mmap path");

// The map's spill under a memory budget (CentroidVoxelMap::set_spill): a record as written out
// (exact partial sums: merging two is adding them), 64 unnamed bucket files by the hash's top bits,
// so the merge after the walk holds one bucket at a time.
struct SpillRecord {
  uint64_t hash;
  uint32_t count, sweep;  // sweep: of the add() that made the record
  double time_sum;
  float offset_sum[3];
  float intensity_sum;
};
static_assert(sizeof(SpillRecord) == 40);
struct VoxelSpill {
  static constexpr int kBucketBits = 6, kBuckets = 1 << kBucketBits;
  std::filesystem::path dir;
  size_t budget_bytes = 0;
  std::array<int, kBuckets> fd;  // -1 until the first spill
  std::array<size_t, kBuckets> records{};
  size_t spills = 0, bytes = 0;
  // Records in memory at the first spill: the map keeps its memory and spills again at this count.
  size_t records_limit = 0;
  bool due(size_t records, size_t memory_bytes) const {
    return budget_bytes && (records_limit ? records >= records_limit : memory_bytes >= budget_bytes);
  }
  VoxelSpill(std::filesystem::path d, size_t budget) : dir(std::move(d)), budget_bytes(budget) { fd.fill(-1); }
  ~VoxelSpill();
  VoxelSpill(const VoxelSpill&) = delete;
  VoxelSpill& operator=(const VoxelSpill&) = delete;
};

// The first sweep of the records in slot order, from Impl::sweep_starts (the (first slot, sweep) of
// each add() that appended records): of(slot) for increasing slots.
class SweepOfSlot {
 public:
  explicit SweepOfSlot(const std::vector<std::pair<uint32_t, uint32_t>>& starts) : starts_(starts) {}
  uint32_t of(size_t slot) {
    while (next_ < starts_.size() && starts_[next_].first <= slot) sweep_ = starts_[next_++].second;
    return sweep_;
  }

 private:
  const std::vector<std::pair<uint32_t, uint32_t>>& starts_;
  size_t next_ = 0;
  uint32_t sweep_ = 0;
};

struct CentroidVoxelMap::Impl {
  explicit Impl(double voxel) : voxel_m(voxel), batcher(voxel) { packer.inv = 1.0 / voxel; }
  double voxel_m;
  KeyPacker packer;
  detail::MapTable index{75};  // key -> slot (insertion order); load <= 3/4 (session 4: the 650 s peak)
  std::vector<detail::ZeroedBuffer> chunks;
  size_t count = 0;
  bool has_intensity = false;
  CentroidVoxelMap::Batcher batcher;  // add(points): the hashes and offsets of the points being added
  CentroidVoxelMap::Batch batch;
  // (first slot, sweep) of each add() that appended records with a new sweep index, in slot order.
  std::vector<std::pair<uint32_t, uint32_t>> sweep_starts;

  Acc& acc(uint32_t slot) { return static_cast<Acc*>(chunks[slot / kChunk].data())[slot % kChunk]; }
  const Acc& acc(uint32_t slot) const { return static_cast<const Acc*>(chunks[slot / kChunk].data())[slot % kChunk]; }
  static uint32_t* hash_tops(const detail::ZeroedBuffer& chunk) {
    return reinterpret_cast<uint32_t*>(static_cast<char*>(chunk.data()) + size_t{kChunk} * sizeof(Acc));
  }
  // After a spill the chunks are reused as they are, not cleared: a record is then zeroed as it is
  // appended (only then: +1% merge time in bench_map when always).
  bool recycled = false;
  void append(uint64_t hash) {
    if (count % kChunk == 0 && count / kChunk == chunks.size()) chunks.emplace_back(kChunkBytes);
    const uint32_t slot = static_cast<uint32_t>(count++);
    if (recycled) acc(slot) = Acc{};
    acc(slot).hash_lo = static_cast<uint32_t>(hash);
    hash_tops(chunks[slot / kChunk])[slot % kChunk] = static_cast<uint32_t>(hash >> 32);
  }
  void prefetch_record(uint32_t slot) const { __builtin_prefetch(&acc(slot)); }
  size_t used_chunks() const { return (count + kChunk - 1) / kChunk; }
  std::unique_ptr<VoxelSpill> spill;  // set_spill
  // Writes every record to the spill's buckets and empties the map (the key origin stays).
  void spill_all();
  // add(): the batch's hashes and offsets, the points' attributes (one per point; intensity may be empty).
  void merge(const Batch& batch, const std::vector<float>& intensity, const std::vector<double>& time_s,
             uint32_t sweep);
};

}  // namespace wearmap
