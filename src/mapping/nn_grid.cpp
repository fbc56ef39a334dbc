#include "nn_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace wearmap::detail {
namespace {

// std::floor without the libm call (a PLT call without SSE4.1), as a double: floor_i64 (branch-free
// below 4e18; coordinates relative to the grid's first point are negative about half the time, and
// a branch there mispredicted on nearly as many queries: callgrind --branch-sim), std::floor beyond.
inline double floor_fast(double x) { return std::abs(x) < 4e18 ? static_cast<double>(floor_i64(x)) : std::floor(x); }

}  // namespace

NnGrid::NnGrid(double cell_m, double dedup_voxel_m) : cell_m_(cell_m), dedup_(dedup_voxel_m > 0.0) {
  cells_keys_.inv = 1.0 / cell_m;
  if (dedup_) voxel_keys_.inv = 1.0 / dedup_voxel_m;
}

float NnGrid::scan(const Cell& c, const float q[3], float best) const {
  if (bulk_) return scan(arena_.data() + c.offset, size_t{(c.n + 3) / 4} * kBlock, q, best);
  return scan(c.blocks.data(), c.blocks.size(), q, best);
}

float NnGrid::scan(const float* p, size_t floats, const float q[3], float best) {
  typedef float v4 __attribute__((vector_size(16)));  // GCC / Clang vector extension: SSE on x86-64
  const v4 qx = {q[0], q[0], q[0], q[0]}, qy = {q[1], q[1], q[1], q[1]}, qz = {q[2], q[2], q[2], q[2]};
  v4 b = {best, best, best, best};
  for (size_t k = 0; k < floats; k += kBlock) {
    v4 x, y, z;
    std::memcpy(&x, p + k, sizeof(v4));
    std::memcpy(&y, p + k + 4, sizeof(v4));
    std::memcpy(&z, p + k + 8, sizeof(v4));
    const v4 dx = x - qx, dy = y - qy, dz = z - qz;
    // dx^2 + (dy^2 + dz^2): the order of Eigen's unrolled squaredNorm of a Vector3f (it splits the
    // sum in halves), so every distance is the float the scalar code computed, bit for bit.
    const v4 d = dx * dx + (dy * dy + dz * dz);
    b = d < b ? d : b;
  }
  return std::min(std::min(b[0], b[1]), std::min(b[2], b[3]));
}

// The slots of the cells met last (direct-mapped by key): the points come in voxel order (x, then
// y, then z), so a run of them alternates between a few cells (a column's floor and ceiling and
// walls); a cell is looked up in the table only when it is not here. A cell met for the first time
// is never here, so cell_slot() appends the new cells in the same order as one lookup per point.
struct NnGrid::RecentCells {
  struct Entry {
    uint64_t key1 = 0;  // the cell key + 1 (0: unused)
    uint32_t slot = 0;
  };
  Entry e[64];
  uint32_t slot(uint64_t ck, NnGrid& g) {
    Entry& r = e[(ck * 0x9E3779B97F4A7C15ULL) >> 58];
    if (r.key1 != ck + 1) r = {ck + 1, g.cell_slot(ck)};
    return r.slot;
  }
};

void NnGrid::clear() {
  for (size_t s = 0; s < used_; ++s) cells_[s].blocks.clear(), cells_[s].n = 0;  // each keeps its capacity
  const size_t cells = used_;
  used_ = 0;
  points_ = 0;
  bulk_ = false;
  cells_keys_.origin.reset();
  voxel_keys_.origin.reset();
  cells_index_ = SlotTable();
  voxels_.clear();
  // Room for as many cells as before without growing (and rehashing) on the way.
  cells_index_.reserve(cells, [this](uint32_t s) { return cells_[s].key; });
}

void NnGrid::assign(const std::vector<Eigen::Vector3d>& points) {
  clear();
  if (dedup_) return add(points);
  // (1) The cell of each point (mostly one of the cells met last: known without a lookup).
  cell_of_.resize(points.size());
  RecentCells recent;
  for (size_t i = 0; i < points.size(); ++i) {
    const uint32_t slot = recent.slot(cells_keys_.key(points[i]), *this);
    cell_of_[i] = slot;
    ++cells_[slot].n;
  }
  // (2) The cells' blocks one after the other; unused lanes hold kFar.
  uint32_t floats = 0;
  for (size_t c = 0; c < used_; ++c) {
    cells_[c].offset = floats;
    floats += (cells_[c].n + 3) / 4 * kBlock;
    cells_[c].n = 0;  // counted again while filling
  }
  arena_.assign(floats, kFar);
  // (3) The points in index order into their cell's blocks (the order add() gives).
  for (size_t i = 0; i < points.size(); ++i) {
    Cell& cell = cells_[cell_of_[i]];
    const Eigen::Vector3f v = (points[i] - *cells_keys_.origin).cast<float>();
    float* b = arena_.data() + cell.offset + cell.n / 4 * kBlock + cell.n % 4;
    b[0] = v.x(), b[4] = v.y(), b[8] = v.z();
    ++cell.n;
  }
  points_ = points.size();
  bulk_ = true;
}

uint32_t NnGrid::cell_slot(uint64_t ck) {
  bool inserted = false;
  const uint32_t slot = cells_index_.find_or_insert(
      ck, static_cast<uint32_t>(used_), [this](uint32_t s) { return cells_[s].key; }, &inserted);
  if (inserted) {
    if (used_ == cells_.size()) cells_.emplace_back();
    cells_[used_++].key = ck;
  }
  return slot;
}

void NnGrid::add(const std::vector<Eigen::Vector3d>& points) {
  if (bulk_) {  // a grid built by assign() grows as add() would have built it: its cells get their own blocks
    for (size_t c = 0; c < used_; ++c) {
      Cell& cell = cells_[c];
      const float* b = arena_.data() + cell.offset;
      cell.blocks.assign(b, b + (cell.n + 3) / 4 * kBlock);
    }
    bulk_ = false;
  }
  // The points come sorted by voxel (the evaluation's downsample order): mostly in one of the cells
  // met last, whose slot is then known without a hash lookup.
  RecentCells recent;
  // Deduplication in batches: the voxel keys of a batch are hashed and their table entries
  // prefetched first (the map's table is tens of MB: a cache miss per point otherwise), then the
  // points are looked up and inserted in their order, as one at a time would.
  constexpr size_t kBatch = 32;
  uint64_t vkey[kBatch], vhash[kBatch];
  for (size_t b0 = 0; b0 < points.size(); b0 += kBatch) {
    const size_t nb = std::min(kBatch, points.size() - b0);
    if (dedup_) {
      voxels_.reserve_more(nb);  // insert_hashed needs the room
      for (size_t j = 0; j < nb; ++j) {
        vkey[j] = voxel_keys_.key(points[b0 + j]);
        vhash[j] = VoxelBlockSet::hash_of(vkey[j]);
        voxels_.prefetch(vhash[j]);
      }
    }
    for (size_t j = 0; j < nb; ++j) {
      const Eigen::Vector3d& p = points[b0 + j];
      if (dedup_) {
        if (!voxels_.insert_hashed(vkey[j], vhash[j])) continue;  // the voxel has its first point
      }
      const uint64_t ck = cells_keys_.key(p);
      const uint32_t slot = recent.slot(ck, *this);
      Cell& cell = cells_[slot];
      const Eigen::Vector3f v = (p - *cells_keys_.origin).cast<float>();
      if (cell.n % 4 == 0) cell.blocks.resize(cell.blocks.size() + kBlock, kFar);
      float* b = cell.blocks.data() + cell.blocks.size() - kBlock + cell.n % 4;
      b[0] = v.x(), b[4] = v.y(), b[8] = v.z();
      ++cell.n;
      ++points_;
    }
  }
}

double NnGrid::brute_force_sq(const float q[3]) const {
  float best = std::numeric_limits<float>::infinity();
  for (size_t s = 0; s < used_; ++s) best = scan(cells_[s], q, best);
  return best;
}

double NnGrid::nearest_sq(const Eigen::Vector3d& query) const {
  if (points_ == 0) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d rel = query - *cells_keys_.origin;
  const Eigen::Vector3d u = rel / cell_m_;
  const Eigen::Vector3d c(floor_fast(u.x()), floor_fast(u.y()), floor_fast(u.z()));
  const Eigen::Vector3d f = u - c;  // position inside the query's cell, [0, 1)^3
  const int64_t cx = static_cast<int64_t>(c.x()), cy = static_cast<int64_t>(c.y()), cz = static_cast<int64_t>(c.z());
  const float q[3] = {static_cast<float>(rel.x()), static_cast<float>(rel.y()), static_cast<float>(rel.z())};
  const double h = cell_m_;
  double margin = 1.0;  // distance (cells) from q to its own cell's faces
  for (int a = 0; a < 3; ++a) margin = std::min({margin, f[a], 1.0 - f[a]});
  const auto key_of = [this](uint32_t s) { return cells_[s].key; };
  double best = std::numeric_limits<double>::infinity();
  // The cell at offset (dx, dy, dz) whose box is gap2 (squared) away: opened only when nearer
  // than the best so far.
  const auto visit = [&](int dx, int dy, int dz, double gap2) {
    if (gap2 >= best) return;  // the whole cell is farther than the best
    const uint32_t s = cells_index_.find(KeyPacker::pack(cx + dx, cy + dy, cz + dz), key_of);
    if (s == SlotTable::kNone) return;
    const float b = scan(cells_[s], q, static_cast<float>(std::min(best, 1e30)));
    best = std::min(best, static_cast<double>(b));
  };
  // Ring 0: the query's own cell; done when the best is nearer than the cell's faces.
  visit(0, 0, 0, 0.0);
  const double bound0 = h * margin;
  if (best <= bound0 * bound0) return best;
  // Ring 1 (70% of the evaluation's queries end here): per axis the offsets -1 / +1 whose face
  // alone is nearer than the best; only the cells of those offsets, nearest first (the faces, then
  // the edges, then the corners), each still tested against the best as it shrinks.
  double g2[3][3];  // g2[a][d + 1]: squared distance along axis a to the cells at offset d
  int nd[3];         // per axis, the offsets -1 / +1 within reach: od[a][0, nd[a])
  int od[3][2];
  for (int a = 0; a < 3; ++a) {
    const double gm = f[a] * h, gp = (1.0 - f[a]) * h;
    g2[a][0] = gm * gm, g2[a][1] = 0.0, g2[a][2] = gp * gp;
    // Without branches (each of these tests goes either way about as often).
    const int lo = g2[a][0] < best, hi = g2[a][2] < best;
    od[a][0] = lo ? -1 : 1;
    od[a][1] = 1;
    nd[a] = lo + hi;
  }
  for (int a = 0; a < 3; ++a)  // the faces
    for (int i = 0; i < nd[a]; ++i) {
      int o[3] = {0, 0, 0};
      o[a] = od[a][i];
      visit(o[0], o[1], o[2], g2[a][o[a] + 1]);
    }
  for (int a = 0; a < 3; ++a) {  // the edges: offsets on axes a and b, none on the third
    const int b = (a + 1) % 3;
    for (int i = 0; i < nd[a]; ++i)
      for (int j = 0; j < nd[b]; ++j) {
        int o[3] = {0, 0, 0};
        o[a] = od[a][i], o[b] = od[b][j];
        visit(o[0], o[1], o[2], g2[a][o[a] + 1] + g2[b][o[b] + 1]);
      }
  }
  for (int k = 0; k < nd[2]; ++k)  // the corners
    for (int j = 0; j < nd[1]; ++j)
      for (int i = 0; i < nd[0]; ++i) {
        const int dx = od[0][i], dy = od[1][j], dz = od[2][k];
        visit(dx, dy, dz, g2[0][dx + 1] + g2[1][dy + 1] + g2[2][dz + 1]);
      }
  const double bound1 = h * (1.0 + margin);
  if (best <= bound1 * bound1) return best;
  return nearest_far(q, f, cx, cy, cz, margin, best);
}

// Rings 2..kMaxRings (rare: nothing within a cell of the query), then the brute-force fallback.
double NnGrid::nearest_far(const float q[3], const Eigen::Vector3d& f, int64_t cx, int64_t cy, int64_t cz,
                           double margin, double best) const {
  const double h = cell_m_;
  // gap[a][d + kMaxRings]: distance (m) along axis a from q to the cells at offset d (0 inside).
  double gap[3][2 * kMaxRings + 1];
  for (int a = 0; a < 3; ++a) {
    gap[a][kMaxRings] = 0.0;
    for (int r = 1; r <= kMaxRings; ++r) {
      gap[a][kMaxRings + r] = (r - f[a]) * h;
      gap[a][kMaxRings - r] = (r - 1 + f[a]) * h;  // (-d - 1 + f) at d = -r
    }
  }
  const auto key_of = [this](uint32_t s) { return cells_[s].key; };
  const auto visit = [&](int dx, int dy, int dz) {
    const double gx = gap[0][dx + kMaxRings], gy = gap[1][dy + kMaxRings], gz = gap[2][dz + kMaxRings];
    if (gx * gx + gy * gy + gz * gz >= best) return;  // the whole cell is farther than the best
    const uint32_t s = cells_index_.find(KeyPacker::pack(cx + dx, cy + dy, cz + dz), key_of);
    if (s == SlotTable::kNone) return;
    const float b = scan(cells_[s], q, static_cast<float>(std::min(best, 1e30)));
    best = std::min(best, static_cast<double>(b));
  };
  for (int r = 2; r <= kMaxRings; ++r) {
    // Per axis, the offsets whose gap alone is below the best: a cell outside that box is farther
    // than the best (visit() would skip it), so only the ring's cells inside it are looked at.
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = -r, hi[a] = r;
      while (lo[a] < 0 && gap[a][lo[a] + kMaxRings] * gap[a][lo[a] + kMaxRings] >= best) ++lo[a];
      while (hi[a] > 0 && gap[a][hi[a] + kMaxRings] * gap[a][hi[a] + kMaxRings] >= best) --hi[a];
    }
    for (int dz = lo[2]; dz <= hi[2]; ++dz)
      for (int dy = lo[1]; dy <= hi[1]; ++dy) {
        if (std::abs(dz) == r || std::abs(dy) == r) {
          for (int dx = lo[0]; dx <= hi[0]; ++dx) visit(dx, dy, dz);
        } else {
          if (lo[0] == -r) visit(-r, dy, dz);
          if (hi[0] == r) visit(r, dy, dz);
        }
      }
    // Every cell not visited yet is at least this far from q.
    const double bound = h * (r + margin);
    if (best <= bound * bound) return best;
  }
  return std::min(best, brute_force_sq(q));
}

size_t NnGrid::memory_bytes() const {
  size_t b = cells_index_.memory_bytes() + voxels_.memory_bytes() +
             cells_.capacity() * sizeof(Cell);
  for (const Cell& c : cells_) b += c.blocks.capacity() * sizeof(float);
  b += arena_.capacity() * sizeof(float) + cell_of_.capacity() * sizeof(uint32_t);
  return b;
}

}  // namespace wearmap::detail
