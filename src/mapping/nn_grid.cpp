#include "nn_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wearmap::detail {
namespace {

// std::floor without the libm call (a PLT call without SSE4.1; three per point and per query):
// exact for |x| < 2^62, where the truncation is exact; beyond, std::floor.
inline double floor_fast(double x) {
  if (!(std::abs(x) < 4e18)) return std::floor(x);
  const double t = static_cast<double>(static_cast<int64_t>(x));
  return t > x ? t - 1.0 : t;
}

// KeyPacker::key (the cell of p relative to the origin, set by the first point) with floor_fast:
// the same cells.
inline uint64_t key_of_point(KeyPacker& k, const Eigen::Vector3d& p) {
  if (!k.origin) k.origin = p;
  const Eigen::Vector3d q = (p - *k.origin) * k.inv;
  return KeyPacker::pack(static_cast<int64_t>(floor_fast(q.x())), static_cast<int64_t>(floor_fast(q.y())),
                         static_cast<int64_t>(floor_fast(q.z())));
}

}  // namespace

NnGrid::NnGrid(double cell_m, double dedup_voxel_m) : cell_m_(cell_m), dedup_(dedup_voxel_m > 0.0) {
  cells_keys_.inv = 1.0 / cell_m;
  if (dedup_) voxel_keys_.inv = 1.0 / dedup_voxel_m;
}

void NnGrid::clear() {
  for (size_t s = 0; s < used_; ++s) cells_[s].pts.clear();  // each cell keeps its capacity
  const size_t cells = used_;
  used_ = 0;
  points_ = 0;
  cells_keys_.origin.reset();
  voxel_keys_.origin.reset();
  cells_index_ = SlotTable();
  voxel_index_ = SlotTable();
  voxel_key_of_.clear();
  // Room for as many cells as before without growing (and rehashing) on the way.
  cells_index_.reserve(cells, [this](uint32_t s) { return cells_[s].key; });
}

void NnGrid::add(const std::vector<Eigen::Vector3d>& points) {
  const auto cell_key_of = [this](uint32_t s) { return cells_[s].key; };
  const auto voxel_key_of = [this](uint32_t s) { return voxel_key_of_[s]; };
  for (const auto& p : points) {
    if (dedup_) {
      const uint64_t vk = key_of_point(voxel_keys_, p);
      bool inserted = false;
      voxel_index_.find_or_insert(vk, static_cast<uint32_t>(voxel_key_of_.size()), voxel_key_of, &inserted);
      if (!inserted) continue;
      voxel_key_of_.push_back(vk);
    }
    const uint64_t ck = key_of_point(cells_keys_, p);
    bool inserted = false;
    const uint32_t slot = cells_index_.find_or_insert(ck, static_cast<uint32_t>(used_), cell_key_of, &inserted);
    if (inserted) {
      if (used_ == cells_.size()) cells_.emplace_back();
      cells_[used_++].key = ck;
    }
    cells_[slot].pts.push_back((p - *cells_keys_.origin).cast<float>());
    ++points_;
  }
}

double NnGrid::brute_force_sq(const Eigen::Vector3f& q) const {
  float best = std::numeric_limits<float>::infinity();
  for (size_t s = 0; s < used_; ++s)
    for (const auto& p : cells_[s].pts) best = std::min(best, (p - q).squaredNorm());
  return best;
}

double NnGrid::nearest_sq(const Eigen::Vector3d& query) const {
  if (points_ == 0) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d rel = query - *cells_keys_.origin;
  const Eigen::Vector3d u = rel / cell_m_;
  const Eigen::Vector3d c(floor_fast(u.x()), floor_fast(u.y()), floor_fast(u.z()));
  const Eigen::Vector3d f = u - c;  // position inside the query's cell, [0, 1)^3
  const int64_t cx = static_cast<int64_t>(c.x()), cy = static_cast<int64_t>(c.y()), cz = static_cast<int64_t>(c.z());
  const Eigen::Vector3f q = rel.cast<float>();
  const double h = cell_m_;
  double margin = 1.0;  // distance (cells) from q to its own cell's faces
  for (int a = 0; a < 3; ++a) margin = std::min({margin, f[a], 1.0 - f[a]});
  // gap[a][d + kMaxRings]: distance (m) along axis a from q to the cells at offset d (0 inside),
  // filled ring by ring (most queries end in ring 0 or 1: no need for all 3 x 17 up front).
  double gap[3][2 * kMaxRings + 1];
  for (int a = 0; a < 3; ++a) gap[a][kMaxRings] = 0.0;
  const auto key_of = [this](uint32_t s) { return cells_[s].key; };
  double best = std::numeric_limits<double>::infinity();
  const auto visit = [&](int dx, int dy, int dz) {
    const double gx = gap[0][dx + kMaxRings], gy = gap[1][dy + kMaxRings], gz = gap[2][dz + kMaxRings];
    if (gx * gx + gy * gy + gz * gz >= best) return;  // the whole cell is farther than the best
    const uint32_t s = cells_index_.find(KeyPacker::pack(cx + dx, cy + dy, cz + dz), key_of);
    if (s == SlotTable::kNone) return;
    float b = static_cast<float>(std::min(best, 1e30));
    for (const auto& p : cells_[s].pts) b = std::min(b, (p - q).squaredNorm());
    best = std::min(best, static_cast<double>(b));
  };
  for (int r = 0; r <= kMaxRings; ++r) {
    if (r > 0)
      for (int a = 0; a < 3; ++a) {
        gap[a][kMaxRings + r] = (r - f[a]) * h;
        gap[a][kMaxRings - r] = (r - 1 + f[a]) * h;  // (-d - 1 + f) at d = -r
      }
    for (int dz = -r; dz <= r; ++dz)
      for (int dy = -r; dy <= r; ++dy) {
        if (std::abs(dz) == r || std::abs(dy) == r) {
          for (int dx = -r; dx <= r; ++dx) visit(dx, dy, dz);
        } else {
          visit(-r, dy, dz);
          if (r > 0) visit(r, dy, dz);
        }
      }
    // Every cell not visited yet is at least this far from q.
    const double bound = h * (r + margin);
    if (best <= bound * bound) return best;
  }
  return brute_force_sq(q);
}

size_t NnGrid::memory_bytes() const {
  size_t b = cells_index_.memory_bytes() + voxel_index_.memory_bytes() + voxel_key_of_.capacity() * 8 +
             cells_.capacity() * sizeof(Cell);
  for (const Cell& c : cells_) b += c.pts.capacity() * sizeof(Eigen::Vector3f);
  return b;
}

}  // namespace wearmap::detail
