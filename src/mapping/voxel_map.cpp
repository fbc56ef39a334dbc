#include "wearmap/mapping/voxel_map.hpp"

#include <cmath>
#include <optional>
#include <unordered_map>

namespace wearmap {
namespace {

// Voxel indices relative to an origin fixed at the first point (UTM-sized coordinates stay small),
// packed 21 bits per axis: +-1M voxels, i.e. +-20 km at 2 cm.
struct KeyPacker {
  std::optional<Eigen::Vector3d> origin;
  double inv = 1.0;
  uint64_t key(const Eigen::Vector3d& p) {
    if (!origin) origin = p;
    const Eigen::Vector3d q = (p - *origin) * inv;
    const uint64_t x = static_cast<uint64_t>(static_cast<int64_t>(std::floor(q.x())) + (1 << 20)) & 0x1FFFFF;
    const uint64_t y = static_cast<uint64_t>(static_cast<int64_t>(std::floor(q.y())) + (1 << 20)) & 0x1FFFFF;
    const uint64_t z = static_cast<uint64_t>(static_cast<int64_t>(std::floor(q.z())) + (1 << 20)) & 0x1FFFFF;
    return x | (y << 21) | (z << 42);
  }
};

struct Mix {  // splitmix64 finalizer: voxel keys are highly regular
  size_t operator()(uint64_t k) const {
    k ^= k >> 30; k *= 0xbf58476d1ce4e5b9ULL; k ^= k >> 27; k *= 0x94d049bb133111ebULL; k ^= k >> 31;
    return static_cast<size_t>(k);
  }
};

struct Acc {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double time_sum = 0.0;
  float intensity_sum = 0.0f;
  uint32_t count = 0;
  uint32_t sweep = 0;
};

}  // namespace

struct CentroidVoxelMap::Impl {
  KeyPacker packer;
  std::unordered_map<uint64_t, uint32_t, Mix> index;  // key -> slot in accs (insertion order)
  std::vector<Acc> accs;
  bool has_intensity = false;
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
  if (!intensity.empty()) m.has_intensity = true;
  for (size_t i = 0; i < points.size(); ++i) {
    const uint64_t k = m.packer.key(points[i]);
    auto [it, inserted] = m.index.try_emplace(k, static_cast<uint32_t>(m.accs.size()));
    if (inserted) {
      m.accs.emplace_back();
      m.accs.back().sweep = sweep;
    }
    Acc& a = m.accs[it->second];
    a.sum += points[i];
    a.time_sum += time_s[i];
    if (!intensity.empty()) a.intensity_sum += intensity[i];
    ++a.count;
  }
}

size_t CentroidVoxelMap::size() const { return impl_->accs.size(); }

size_t CentroidVoxelMap::memory_bytes() const {
  return impl_->accs.capacity() * sizeof(Acc) + impl_->index.size() * (sizeof(uint64_t) + 2 * sizeof(void*) + 8) +
         impl_->index.bucket_count() * sizeof(void*);
}

PointCloud CentroidVoxelMap::cloud() const {
  const Impl& m = *impl_;
  PointCloud out;
  const size_t n = m.accs.size();
  out.xyz.resize(n);
  out.time.resize(n);
  out.sweep.resize(n);
  if (m.has_intensity) out.intensity.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Acc& a = m.accs[i];
    const double inv = 1.0 / a.count;
    out.xyz[i] = a.sum * inv;
    out.time[i] = a.time_sum * inv;
    out.sweep[i] = a.sweep;
    if (m.has_intensity) out.intensity[i] = static_cast<float>(a.intensity_sum * inv);
  }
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
