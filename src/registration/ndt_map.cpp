// NdtMap: incremental voxel statistics and their regularized Gaussians (Magnusson 2009, sec. 6.2).
#include "wearmap/registration/ndt_map.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "ndt_map_impl.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap {

NdtMap::NdtMap(const NdtMapSettings& settings) : impl_(std::make_unique<Impl>()) {
  if (!(settings.resolution_m > 0.0) || !std::isfinite(settings.resolution_m))
    throw usage_error("resolution_m", "must be a positive number of metres, got " +
                                          std::to_string(settings.resolution_m));
  if (settings.min_points_per_voxel < 3)
    throw usage_error("min_points_per_voxel", "must be >= 3 (a 3D covariance needs 3 points)");
  if (!(settings.eigen_clamp_ratio > 0.0 && settings.eigen_clamp_ratio <= 1.0))
    throw usage_error("eigen_clamp_ratio", "must be in (0, 1]");
  impl_->settings = settings;
  impl_->inv_resolution = 1.0 / settings.resolution_m;
}
NdtMap::~NdtMap() = default;
NdtMap::NdtMap(NdtMap&&) noexcept = default;
NdtMap& NdtMap::operator=(NdtMap&&) noexcept = default;

const NdtMapSettings& NdtMap::settings() const { return impl_->settings; }
size_t NdtMap::num_voxels() const { return impl_->voxels.size(); }
size_t NdtMap::num_gaussians() const { return impl_->gaussians.size(); }
size_t NdtMap::memory_bytes() const {
  return impl_->slots.capacity() * sizeof(Impl::Slot) + impl_->voxels.capacity() * sizeof(NdtVoxelStats) +
         impl_->gaussians.capacity() * sizeof(NdtGaussian) + impl_->neighbors.capacity() * sizeof(Impl::NeighborList);
}

void NdtMap::clear() {
  impl_->slots.clear();
  impl_->voxels.clear();
  impl_->gaussians.clear();
  impl_->neighbors.clear();
  impl_->mask = 0;
  impl_->shift = 64;
}

const Eigen::Vector3i NdtMap::Impl::kNeighborOffsets[27] = {
    {0, 0, 0},   {1, 0, 0},   {-1, 0, 0},  {0, 1, 0},   {0, -1, 0},  {0, 0, 1},  {0, 0, -1},
    {1, 1, 0},   {1, -1, 0},  {-1, 1, 0},  {-1, -1, 0}, {1, 0, 1},   {1, 0, -1}, {-1, 0, 1},
    {-1, 0, -1}, {0, 1, 1},   {0, 1, -1},  {0, -1, 1},  {0, -1, -1}, {1, 1, 1},  {1, 1, -1},
    {1, -1, 1},  {1, -1, -1}, {-1, 1, 1},  {-1, 1, -1}, {-1, -1, 1}, {-1, -1, -1}};

int NdtMap::Impl::opposite_offset(int o) {
  for (int k = 0; k < 27; ++k)
    if (kNeighborOffsets[k] == -kNeighborOffsets[o]) return k;
  return 0;  // unreachable: the offset set is symmetric
}

void NdtMap::Impl::fill_neighbors(size_t v) {
  const Eigen::Vector3i c = voxels[v].coord;
  for (int o = 0; o < 27; ++o) neighbors[v][o] = find_gaussian(c + kNeighborOffsets[o]);
}

void NdtMap::Impl::publish_gaussian(size_t v, size_t below) {
  const Eigen::Vector3i c = voxels[v].coord;
  for (int o = 0; o < 27; ++o) {
    const Eigen::Vector3i n = c + kNeighborOffsets[o];
    if (!in_range(n)) continue;
    const Slot* s = find_slot(pack(n));
    if (s && size_t(s->voxel) < below) neighbors[s->voxel][opposite_offset(o)] = voxels[v].gaussian;
  }
}

void NdtMap::Impl::rebuild_neighbors() {
  neighbors.resize(voxels.size());
  for (size_t v = 0; v < voxels.size(); ++v) fill_neighbors(v);
}

void NdtMap::Impl::rehash(size_t min_capacity) {
  size_t cap = 16;
  int bits = 4;
  while (cap < 2 * min_capacity) cap <<= 1, ++bits;
  slots.assign(cap, Slot{});
  mask = cap - 1;
  shift = 64 - bits;
  for (size_t v = 0; v < voxels.size(); ++v) {
    const uint64_t key = pack(voxels[v].coord);
    size_t i = home(key);
    while (slots[i].key != kEmpty) i = (i + 1) & mask;
    slots[i] = {key, int32_t(v), voxels[v].gaussian};
  }
}

int NdtMap::Impl::insert_voxel(const Eigen::Vector3i& c) {
  if (2 * (voxels.size() + 1) > slots.size()) rehash(std::max<size_t>(voxels.size() + 1, 2 * voxels.size()));
  const uint64_t key = pack(c);
  size_t i = home(key);
  for (; slots[i].key != kEmpty; i = (i + 1) & mask)
    if (slots[i].key == key) return slots[i].voxel;
  NdtVoxelStats v;
  v.coord = c;
  voxels.push_back(v);
  slots[i] = {key, int32_t(voxels.size() - 1), -1};
  return int(voxels.size() - 1);
}

// Gaussian of one voxel: covariance eigenvalues raised to eigen_clamp_ratio * largest so that
// planar voxels keep a finite inverse (Magnusson 2009, eq. 6.11). Degenerate voxels (all points
// at one spot) get no Gaussian. The Gaussian array slot is assigned serially by the caller.
static bool gaussian_of(const NdtVoxelStats& v, const Eigen::Vector3d& centre, double clamp_ratio,
                        NdtGaussian* out) {
  const double n = v.count;
  const Eigen::Vector3d mean_local = v.sum / n;
  Eigen::Matrix3d cov = (v.sum_outer - n * mean_local * mean_local.transpose()) / (n - 1.0);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  Eigen::Vector3d ev = es.eigenvalues();  // ascending
  const double max_ev = ev(2);
  if (!(max_ev > 1e-12) || !std::isfinite(max_ev)) return false;
  ev = ev.cwiseMax(clamp_ratio * max_ev);
  const Eigen::Matrix3d icov = es.eigenvectors() * ev.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  out->mean = centre + mean_local;
  const double u[6] = {icov(0, 0), icov(0, 1), icov(0, 2), icov(1, 1), icov(1, 2), icov(2, 2)};
  std::copy(u, u + 6, out->icov);
  return true;
}

void NdtMap::add(const std::vector<Eigen::Vector3d>& points_map, int num_threads) {
  Impl& m = *impl_;
  const size_t old_voxels = m.voxels.size();
  std::vector<uint8_t> touched(old_voxels, 0);
  std::vector<int> touched_list;
  for (size_t i = 0; i < points_map.size(); ++i) {
    const Eigen::Vector3d& p = points_map[i];
    if (!p.allFinite()) continue;
    const Eigen::Vector3i c = m.coord_of(p);
    if (!Impl::in_range(c))
      throw Error("NdtMap::add", "point " + std::to_string(i) + " (" + std::to_string(p.x()) + ", " +
                                     std::to_string(p.y()) + ", " + std::to_string(p.z()) +
                                     ") is outside the voxel grid's range; use a local frame");
    const int vi = m.insert_voxel(c);
    if (size_t(vi) >= touched.size()) touched.resize(vi + 1, 0);
    if (!touched[vi]) touched[vi] = 1, touched_list.push_back(vi);
    NdtVoxelStats& v = m.voxels[vi];
    const Eigen::Vector3d d = p - m.centre_of(c);
    ++v.count;
    v.sum += d;
    v.sum_outer.noalias() += d * d.transpose();
  }
  // Gaussians of the touched voxels, in parallel; then assign array slots serially (deterministic).
  std::vector<NdtGaussian> fresh(touched_list.size());
  std::vector<uint8_t> ok(touched_list.size(), 0);
  const int min_points = m.settings.min_points_per_voxel;
  const double clamp = m.settings.eigen_clamp_ratio;
  auto body = [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k < r.end(); ++k) {
      const NdtVoxelStats& v = m.voxels[touched_list[k]];
      ok[k] = v.count >= min_points && gaussian_of(v, m.centre_of(v.coord), clamp, &fresh[k]);
    }
  };
  if (num_threads <= 1) {
    body(tbb::blocked_range<size_t>(0, touched_list.size()));
  } else {
    tbb::task_arena arena(num_threads);
    arena.execute([&] { tbb::parallel_for(tbb::blocked_range<size_t>(0, touched_list.size(), 256), body); });
  }
  bool dropped = false;
  std::vector<int> created;  // voxels whose Gaussian appeared
  for (size_t k = 0; k < touched_list.size(); ++k) {
    NdtVoxelStats& v = m.voxels[touched_list[k]];
    if (ok[k]) {
      if (v.gaussian < 0) {
        v.gaussian = int(m.gaussians.size());
        m.gaussians.push_back(fresh[k]);
        m.find_slot(Impl::pack(v.coord))->gaussian = v.gaussian;
        created.push_back(touched_list[k]);
      } else {
        m.gaussians[v.gaussian] = fresh[k];
      }
    } else if (v.gaussian >= 0) {
      dropped = true;  // became degenerate (rare): rebuild the index below
      v.gaussian = -1;
    }
  }
  if (dropped) {
    std::vector<NdtGaussian> kept;
    for (auto& v : m.voxels)
      if (v.gaussian >= 0) kept.push_back(m.gaussians[v.gaussian]), v.gaussian = int(kept.size() - 1);
    m.gaussians = std::move(kept);
    m.rehash(m.voxels.size());
    m.rebuild_neighbors();
    return;
  }
  // Neighbour lists: new voxels look theirs up (seeing this call's Gaussians too), new Gaussians are
  // published to the voxels that existed before.
  m.neighbors.resize(m.voxels.size());
  for (size_t v = old_voxels; v < m.voxels.size(); ++v) m.fill_neighbors(v);
  if (old_voxels > 0)
    for (const int v : created) m.publish_gaussian(v, old_voxels);
}

size_t NdtMap::remove_outside(const Eigen::Vector3d& center_map, double radius_m) {
  Impl& m = *impl_;
  const double r2 = radius_m * radius_m;
  std::vector<NdtVoxelStats> kept_voxels;
  std::vector<NdtGaussian> kept_gaussians;
  kept_voxels.reserve(m.voxels.size());
  for (auto& v : m.voxels) {
    if ((m.centre_of(v.coord) - center_map).squaredNorm() > r2) continue;
    if (v.gaussian >= 0) {
      kept_gaussians.push_back(m.gaussians[v.gaussian]);
      v.gaussian = int(kept_gaussians.size() - 1);
    }
    kept_voxels.push_back(v);
  }
  const size_t removed = m.voxels.size() - kept_voxels.size();
  if (removed == 0) return 0;
  m.voxels = std::move(kept_voxels);
  m.gaussians = std::move(kept_gaussians);
  m.rehash(m.voxels.size());
  m.rebuild_neighbors();
  return removed;
}

}  // namespace wearmap
