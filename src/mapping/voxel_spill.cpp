// The output map under a memory budget (issue #5: a 10x longer walk of the same site must not need
// much more memory, but the 2 cm map of a site keeps filling in with every pass: 1.69x the voxels
// for 10x the walk). Past the budget, every record goes to disk and the map starts again empty; a
// voxel seen again later just gets a second record. The records are exact partial sums, so after
// the walk each bucket's records are merged by key (one bucket in memory at a time) into the same
// centroids as one map in memory would hold, up to the float rounding of summing in another order.
#include <algorithm>
#include <array>
#include <future>
#include <unistd.h>

#include "centroid_map_impl.hpp"
#include "wearmap/core/chunked_cloud.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap {

VoxelSpill::~VoxelSpill() {
  for (int f : fd)
    if (f >= 0) ::close(f);
}

void CentroidVoxelMap::set_spill(const std::filesystem::path& dir, size_t budget_bytes) {
  impl_->spill = std::make_unique<VoxelSpill>(dir, budget_bytes);
}

size_t CentroidVoxelMap::spills() const { return impl_->spill ? impl_->spill->spills : 0; }
size_t CentroidVoxelMap::spilled_bytes() const { return impl_->spill ? impl_->spill->bytes : 0; }

void CentroidVoxelMap::Impl::spill_all() {
  VoxelSpill& s = *spill;
  const std::string where = s.dir.string();
  if (s.fd[0] < 0)
    for (int& f : s.fd) f = open_unnamed_file(s.dir);
  constexpr size_t kBuf = 1024;  // records per bucket between writes (64 x 40 KB)
  std::vector<SpillRecord> buf(size_t{VoxelSpill::kBuckets} * kBuf);
  std::array<size_t, VoxelSpill::kBuckets> used{};
  const auto flush = [&](int b) {
    write_all(s.fd[b], buf.data() + size_t(b) * kBuf, used[b] * sizeof(SpillRecord), where);
    s.records[b] += used[b];
    s.bytes += used[b] * sizeof(SpillRecord);
    used[b] = 0;
  };
  SweepOfSlot sweeps(sweep_starts);
  for (size_t slot = 0; slot < count; ++slot) {
    const uint32_t sweep = sweeps.of(slot);
    const Acc& a = acc(static_cast<uint32_t>(slot));
    const uint64_t hash = (uint64_t{hash_tops(chunks[slot / kChunk])[slot % kChunk]} << 32) | a.hash_lo;
    const int b = static_cast<int>(hash >> (64 - VoxelSpill::kBucketBits));
    buf[size_t(b) * kBuf + used[b]++] = {hash,
                                         a.count,
                                         sweep,
                                         a.time_sum,
                                         {a.offset_sum[0], a.offset_sum[1], a.offset_sum[2]},
                                         a.intensity_sum};
    if (used[b] == kBuf) flush(b);
  }
  for (int b = 0; b < VoxelSpill::kBuckets; ++b) flush(b);
  ++s.spills;
  if (!s.records_limit) s.records_limit = std::max<size_t>(count, 1);
  // The chunks and the table are kept and refilled: fresh pages cost their clearing (~0.6 GB/s
  // on this project's VM) each time; the budget is the memory the map holds anyway.
  index.clear();
  count = 0;
  recycled = true;
  sweep_starts.clear();
}

namespace {
// Records merged by hash, in the order of each voxel's first record (the order of first insertion:
// spills are in walk order, records in slot order). An open-addressing table of indices into
// `out`, addressed by the hash's low bits (the top bits chose the bucket).
void merge_records(const SpillRecord* records, size_t n, std::vector<SpillRecord>& out) {
  const size_t base = out.size();
  size_t cap = 16;
  while (cap < 2 * n) cap <<= 1;
  constexpr uint32_t kEmpty = ~uint32_t{0};
  std::vector<uint32_t> table(cap, kEmpty);
  const size_t mask = cap - 1;
  for (size_t j = 0; j < n; ++j) {
    const SpillRecord& r = records[j];
    size_t i = r.hash & mask;
    while (table[i] != kEmpty && out[base + table[i]].hash != r.hash) i = (i + 1) & mask;
    if (table[i] == kEmpty) {
      table[i] = static_cast<uint32_t>(out.size() - base);
      out.push_back(r);
      continue;
    }
    SpillRecord& a = out[base + table[i]];
    a.count += r.count;
    // a.sweep stays: the sweep of the voxel's first record, the first to reach it in insertion order
    // (as in memory: the other LiDARs' sweeps are merged late, with earlier sweep indices).
    a.time_sum += r.time_sum;
    for (int k = 0; k < 3; ++k) a.offset_sum[k] += r.offset_sum[k];
    a.intensity_sum += r.intensity_sum;
  }
}

// One bucket's voxels: its records split (stably) into 16 parts by the next 4 bits of the hash, each
// merged on its own, so the table and the merged records of a part stay in cache (the 650 s walk's
// buckets hold ~700 k records: 36 MB of table and records, hit at random). Order: part by part,
// first insertion within a part.
constexpr int kPartBits = 4;
std::vector<SpillRecord> merge_bucket(const std::vector<SpillRecord>& records) {
  constexpr int kShift = 64 - VoxelSpill::kBucketBits - kPartBits;
  constexpr size_t kParts = size_t{1} << kPartBits;
  std::array<size_t, kParts + 1> begin{};
  for (const SpillRecord& r : records) ++begin[((r.hash >> kShift) & (kParts - 1)) + 1];
  for (size_t p = 0; p < kParts; ++p) begin[p + 1] += begin[p];
  std::vector<SpillRecord> parted(records.size());
  std::array<size_t, kParts> at{};
  std::copy(begin.begin(), begin.end() - 1, at.begin());
  for (const SpillRecord& r : records) parted[at[(r.hash >> kShift) & (kParts - 1)]++] = r;
  std::vector<SpillRecord> out;
  out.reserve(records.size());
  for (size_t p = 0; p < kParts; ++p) merge_records(parted.data() + begin[p], begin[p + 1] - begin[p], out);
  return out;
}
}  // namespace

ChunkedCloud CentroidVoxelMap::take_chunked(int num_threads, const Eigen::Isometry3d* T_dst_map) {
  Impl& m = *impl_;
  if (!m.spill || m.spill->spills == 0) return ChunkedCloud(take_cloud(num_threads, T_dst_map));
  if (m.count) m.spill_all();
  m.chunks.clear();  // the memory of the map goes before the merge's comes
  m.index = detail::MapTable();
  m.batch = {};
  VoxelSpill& s = *m.spill;
  const std::string where = s.dir.string();
  const Eigen::Matrix3d R = T_dst_map ? Eigen::Matrix3d(T_dst_map->linear()) : Eigen::Matrix3d::Identity();
  const Eigen::Vector3d t = T_dst_map ? Eigen::Vector3d(T_dst_map->translation()) : Eigen::Vector3d::Zero();
  // Bucket b's voxels as points (its file is closed: the disk space given back).
  const auto bucket_points = [&](int b) {
    std::vector<SpillRecord> records(s.records[b]);
    read_all_at(s.fd[b], records.data(), records.size() * sizeof(SpillRecord), 0, where);
    ::close(s.fd[b]);
    s.fd[b] = -1;
    const std::vector<SpillRecord> voxels = merge_bucket(records);
    records = {};
    PointCloud part;
    part.xyz.resize(voxels.size());
    part.time.resize(voxels.size());
    part.sweep.resize(voxels.size());
    if (m.has_intensity) part.intensity.resize(voxels.size());
    for (size_t j = 0; j < voxels.size(); ++j) {
      const SpillRecord& a = voxels[j];
      const double inv = 1.0 / a.count;
      // The centroid as take_cloud computes it (chunk_positions), then R p + t.
      const Eigen::Vector3d p = m.packer.centre(detail::unmix64(a.hash)) +
                                Eigen::Vector3d(a.offset_sum[0], a.offset_sum[1], a.offset_sum[2]) * inv;
      part.xyz[j] = T_dst_map ? Eigen::Vector3d(R * p + t) : p;
      part.time[j] = a.time_sum * inv;
      part.sweep[j] = a.sweep;
      if (m.has_intensity) part.intensity[j] = static_cast<float>(a.intensity_sum * inv);
    }
    return part;
  };
  // Two buckets at a time on two threads (the 650 s walk's merge: 45 M records of 1.8 GB), written
  // in bucket order.
  ChunkedCloud::Writer writer(s.dir, m.has_intensity);
  for (int b = 0; b < VoxelSpill::kBuckets; b += 2) {
    if (num_threads < 2) {
      writer.append(bucket_points(b));
      writer.append(bucket_points(b + 1));
      continue;
    }
    std::future<PointCloud> next = std::async(std::launch::async, bucket_points, b + 1);
    writer.append(bucket_points(b));
    writer.append(next.get());
  }
  impl_ = std::make_unique<Impl>(m.voxel_m);
  return writer.finish();
}

}  // namespace wearmap
