// NearPointMap (voxel_map.hpp): one representative point per voxel, bucketed by blocks.
#include <unordered_map>
#include <vector>

#include "voxel_hash.hpp"
#include "wearmap/mapping/voxel_map.hpp"

namespace wearmap {
namespace {

using detail::KeyPacker;

struct Mix {  // for the std::unordered_maps: voxel keys are highly regular
  size_t operator()(uint64_t k) const { return static_cast<size_t>(detail::mix64(k)); }
};

}  // namespace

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
