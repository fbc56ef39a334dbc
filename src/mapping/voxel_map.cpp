#include "wearmap/mapping/voxel_map.hpp"

#include <cmath>
#include <optional>
#include <type_traits>
#include <unordered_map>

#include "map_table.hpp"
#include "voxel_hash.hpp"

namespace wearmap {
namespace {

using detail::KeyPacker;

struct Mix {  // for the NearPointMap's std::unordered_maps
  size_t operator()(uint64_t k) const { return static_cast<size_t>(detail::mix64(k)); }
};

// One voxel of the output map, 40 bytes. Array of structs on purpose: points land in random voxels,
// and one record per voxel is one cache line touched per point (a struct of arrays would touch five).
// The centroid is accumulated as float offsets from the voxel centre: |offset| <= voxel/2 (1 cm at
// 2 cm), so float's 24-bit mantissa keeps it to well below a micrometre even over thousands of points.
struct Acc {
  uint64_t key = 0;
  double time_sum = 0.0;
  float offset_sum[3] = {0.0f, 0.0f, 0.0f};
  float intensity_sum = 0.0f;
  uint32_t count = 0;
  uint32_t sweep = 0;
};
static_assert(sizeof(Acc) == 40 && std::is_trivially_copyable_v<Acc>);

}  // namespace

// Records in 8 MB chunks (huge pages, zero-filled: a zero record is an empty voxel): no copy of the
// whole map when it grows, at most one chunk of slack. A chunk must be >= 4 MB to be mmap'ed
// (ZeroedBuffer): at 4 MB / 40 * 40 = 4 MB - 24 bytes the chunks were calloc'ed from the map
// thread's arena, got no huge pages and were not given back while take_cloud() filled the cloud
// (the 65 s walk's peak: 497 -> 434 MiB with 8 MB chunks, same output).
constexpr uint32_t kChunk = (uint32_t{8} << 20) / sizeof(Acc);
static_assert(size_t{kChunk} * sizeof(Acc) >= (size_t{4} << 20), "chunks must take ZeroedBuffer's mmap path");

struct CentroidVoxelMap::Impl {
  KeyPacker packer;
  detail::MapTable index{75};  // key -> slot (insertion order); load <= 3/4 (session 4: the 650 s peak)
  std::vector<detail::ZeroedBuffer> chunks;
  size_t count = 0;
  bool has_intensity = false;
  std::vector<uint64_t> keys, hashes;  // per point of the batch being added

  Acc& acc(uint32_t slot) { return static_cast<Acc*>(chunks[slot / kChunk].data())[slot % kChunk]; }
  const Acc& acc(uint32_t slot) const { return static_cast<const Acc*>(chunks[slot / kChunk].data())[slot % kChunk]; }
  Acc& append() {
    if (count % kChunk == 0) chunks.emplace_back(size_t{kChunk} * sizeof(Acc));
    return acc(static_cast<uint32_t>(count++));
  }
  // Both cache lines of a record that straddles two (a 40-byte record does at half the positions).
  void prefetch_record(uint32_t slot) const {
    const char* p = reinterpret_cast<const char*>(&acc(slot));
    __builtin_prefetch(p);
    __builtin_prefetch(p + sizeof(Acc) - 1);
  }
};

CentroidVoxelMap::CentroidVoxelMap(double voxel_m) : impl_(std::make_unique<Impl>()) {
  impl_->packer.inv = 1.0 / voxel_m;
}
CentroidVoxelMap::~CentroidVoxelMap() = default;
CentroidVoxelMap::CentroidVoxelMap(CentroidVoxelMap&&) noexcept = default;
CentroidVoxelMap& CentroidVoxelMap::operator=(CentroidVoxelMap&&) noexcept = default;

void CentroidVoxelMap::add(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& intensity,
                           const std::vector<double>& time_s, uint32_t sweep) {
  Impl& m = *impl_;
  const size_t n = points.size();
  if (n == 0) return;
  if (!intensity.empty()) m.has_intensity = true;
  if (!m.packer.origin) m.packer.origin = points[0];
  const Eigen::Vector3d origin = *m.packer.origin;
  const double inv = m.packer.inv, voxel = 1.0 / inv;
  const auto key_of = [&m](uint32_t slot) { return m.acc(slot).key; };
  m.keys.resize(n);
  m.hashes.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = (points[i] - origin) * inv;
    m.keys[i] = KeyPacker::pack(floor_i64(q.x()), floor_i64(q.y()), floor_i64(q.z()));
    m.hashes[i] = detail::mix64(m.keys[i]);
  }
  m.index.reserve(m.index.size() + n);
  // Software pipeline over the points: the table entry of point i + kAhead is prefetched, the record
  // of point i + kAhead / 2 (found from its now cached entry) too, then point i is accumulated.
  // (Skipping the probe of a point whose voxel an earlier point of the batch just had, through a
  // small cache of recent keys, was tried: 23% fewer probes, not faster: those lines were in cache.)
  constexpr size_t kAhead = 16;
  for (size_t i = 0; i < std::min(n, kAhead); ++i) m.index.prefetch(m.hashes[i]);
  uint64_t last_key = ~0ULL;  // consecutive points of a scan line often share a voxel
  uint32_t last_slot = 0;
  for (size_t i = 0; i < n; ++i) {
    if (i + kAhead < n) m.index.prefetch(m.hashes[i + kAhead]);
    if (i + kAhead / 2 < n) {
      const uint32_t s = m.index.peek(m.hashes[i + kAhead / 2]);
      if (s != detail::MapTable::kNone && s < m.count) m.prefetch_record(s);
    }
    const uint64_t k = m.keys[i];
    uint32_t slot = last_slot;
    if (k != last_key) {
      bool inserted = false;
      slot = m.index.find_or_insert(k, m.hashes[i], static_cast<uint32_t>(m.count), key_of, &inserted);
      if (inserted) {
        Acc& a = m.append();
        a.key = k;
        a.sweep = sweep;
      }
      last_key = k;
      last_slot = slot;
    }
    Acc& a = m.acc(slot);
    // point - voxel centre, from the integer voxel coordinates of the key
    const Eigen::Vector3d off = (points[i] - origin) - (KeyPacker::unpack(k).array() + 0.5).matrix() * voxel;
    a.offset_sum[0] += static_cast<float>(off.x());
    a.offset_sum[1] += static_cast<float>(off.y());
    a.offset_sum[2] += static_cast<float>(off.z());
    a.time_sum += time_s[i];
    if (!intensity.empty()) a.intensity_sum += intensity[i];
    ++a.count;
  }
}

size_t CentroidVoxelMap::size() const { return impl_->count; }

size_t CentroidVoxelMap::memory_bytes() const {
  return impl_->chunks.size() * size_t{kChunk} * sizeof(Acc) + impl_->index.memory_bytes();
}

namespace {
void fill_points(const Acc* accs, size_t n, size_t first, const KeyPacker& packer, bool intensity, PointCloud& out) {
  for (size_t j = 0; j < n; ++j) {
    const Acc& a = accs[j];
    const size_t i = first + j;
    const double inv = 1.0 / a.count;
    out.xyz[i] = packer.centre(a.key) + Eigen::Vector3d(a.offset_sum[0], a.offset_sum[1], a.offset_sum[2]) * inv;
    out.time[i] = a.time_sum * inv;
    out.sweep[i] = a.sweep;
    if (intensity) out.intensity[i] = static_cast<float>(a.intensity_sum * inv);
  }
}

PointCloud sized_cloud(size_t n, bool intensity) {
  PointCloud out;
  out.xyz.resize(n);
  out.time.resize(n);
  out.sweep.resize(n);
  if (intensity) out.intensity.resize(n);
  return out;
}
}  // namespace

PointCloud CentroidVoxelMap::cloud() const {
  const Impl& m = *impl_;
  PointCloud out = sized_cloud(m.count, m.has_intensity);
  for (size_t c = 0; c < m.chunks.size(); ++c) {
    const size_t first = c * kChunk;
    fill_points(static_cast<const Acc*>(m.chunks[c].data()), std::min<size_t>(kChunk, m.count - first), first,
                m.packer, m.has_intensity, out);
  }
  return out;
}

PointCloud CentroidVoxelMap::take_cloud() {
  Impl& m = *impl_;
  PointCloud out;
  // Reserved, not resized: the cloud's pages are committed as it is filled, while the converted
  // chunks are freed, so the map and the cloud are never both whole (the peak is about the larger).
  out.xyz.reserve(m.count);
  out.time.reserve(m.count);
  out.sweep.reserve(m.count);
  if (m.has_intensity) out.intensity.reserve(m.count);
  detail::advise_huge_pages(out.xyz.data(), out.xyz.capacity() * sizeof(Eigen::Vector3d));
  detail::advise_huge_pages(out.time.data(), out.time.capacity() * sizeof(double));
  detail::advise_huge_pages(out.sweep.data(), out.sweep.capacity() * sizeof(uint32_t));
  detail::advise_huge_pages(out.intensity.data(), out.intensity.capacity() * sizeof(float));
  m.index = detail::MapTable();
  m.keys = {};  // (not `keys = hashes = {}`: a copy-assignment from an empty vector keeps the capacity)
  m.hashes = {};
  for (size_t c = 0; c < m.chunks.size(); ++c) {
    const Acc* accs = static_cast<const Acc*>(m.chunks[c].data());
    const size_t n = std::min<size_t>(kChunk, m.count - c * kChunk);
    for (size_t j = 0; j < n; ++j) {
      const Acc& a = accs[j];
      const double inv = 1.0 / a.count;
      out.xyz.push_back(m.packer.centre(a.key) + Eigen::Vector3d(a.offset_sum[0], a.offset_sum[1], a.offset_sum[2]) * inv);
      out.time.push_back(a.time_sum * inv);
      out.sweep.push_back(a.sweep);
      if (m.has_intensity) out.intensity.push_back(static_cast<float>(a.intensity_sum * inv));
    }
    m.chunks[c] = detail::ZeroedBuffer();
  }
  const double inv_voxel = m.packer.inv;
  impl_ = std::make_unique<Impl>();
  impl_->packer.inv = inv_voxel;
  return out;
}

struct NearPointMap::Impl {
  double voxel_m, block_m;
  KeyPacker voxel_keys, block_keys;
  std::unordered_map<uint64_t, char, Mix> voxels;
  std::unordered_map<uint64_t, std::vector<Eigen::Vector3d>, Mix> blocks;
  std::vector<std::pair<Eigen::Vector3d, uint64_t>> block_centres;  // for near()
  size_t count = 0;
};

NearPointMap::NearPointMap(double voxel_m, double block_m) : impl_(std::make_unique<Impl>()) {
  impl_->voxel_m = voxel_m;
  impl_->block_m = block_m;
  impl_->voxel_keys.inv = 1.0 / voxel_m;
  impl_->block_keys.inv = 1.0 / block_m;
}
NearPointMap::~NearPointMap() = default;
NearPointMap::NearPointMap(NearPointMap&&) noexcept = default;
NearPointMap& NearPointMap::operator=(NearPointMap&&) noexcept = default;

void NearPointMap::add(const std::vector<Eigen::Vector3d>& points) {
  Impl& m = *impl_;
  for (const auto& p : points) {
    if (!m.voxels.try_emplace(m.voxel_keys.key(p), 1).second) continue;
    const uint64_t bk = m.block_keys.key(p);
    auto [it, inserted] = m.blocks.try_emplace(bk);
    if (inserted) {
      const Eigen::Vector3d q = (p - *m.block_keys.origin) / m.block_m;
      const Eigen::Vector3d centre =
          *m.block_keys.origin + (q.array().floor() + 0.5).matrix() * m.block_m;
      m.block_centres.emplace_back(centre, bk);
    }
    it->second.push_back(p);
    ++m.count;
  }
}

std::vector<Eigen::Vector3d> NearPointMap::near(const Eigen::Vector3d& center, double radius_m) const {
  const Impl& m = *impl_;
  const double reach = radius_m + 0.87 * m.block_m;  // half the block diagonal
  std::vector<Eigen::Vector3d> out;
  for (const auto& [c, key] : m.block_centres) {
    if ((c - center).squaredNorm() > reach * reach) continue;
    const auto& pts = m.blocks.at(key);
    out.insert(out.end(), pts.begin(), pts.end());
  }
  return out;
}

size_t NearPointMap::size() const { return impl_->count; }

void NearPointMap::clear() {
  const double v = impl_->voxel_m, b = impl_->block_m;
  impl_ = std::make_unique<Impl>();
  impl_->voxel_m = v;
  impl_->block_m = b;
  impl_->voxel_keys.inv = 1.0 / v;
  impl_->block_keys.inv = 1.0 / b;
}

}  // namespace wearmap
