#pragma once
// Internal to the mapping part: exact nearest-neighbour search over a growing point set hashed in
// cubic cells (the evaluation's fixed clouds). Replaces a kd-tree rebuilt from the map near the
// wearer every sweep (O(map) per sweep): adding a sweep is O(its points), a query touches the cells
// around the query point only.
//
// Query: the cells are visited in rings of growing Chebyshev distance around the query's cell; a
// cell is opened only when its box is nearer than the best distance so far, and the search stops
// once the best distance is <= the distance to everything outside the rings visited. Rings 0 and 1
// (where nearly every query of the evaluation ends) are unrolled: the own cell, then only the faces,
// edges and corners on the sides within reach of the best. Exact. A query
// with no point within kMaxRings cells (2 m at the 0.25 m default) falls back to a scan of every
// point (exact too; rare: a point that far from everything earlier seen).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "key_set.hpp"
#include "voxel_hash.hpp"

namespace wearmap::detail {

class NnGrid {
 public:
  // cell_m: hash cell edge; dedup_voxel_m > 0: at most one point (the first) per voxel of that edge.
  explicit NnGrid(double cell_m = 0.25, double dedup_voxel_m = 0.0);

  void add(const std::vector<Eigen::Vector3d>& points);
  // clear() + add(points) for a grid without deduplication, built in bulk: the points' cells are
  // counted first and their blocks laid out one cell after the other in one array (no growing
  // vector per cell; the queries then read one compact array). The same cells, the same float
  // coordinates in each cell, the same answers. The evaluation's previous-sweep grid, every sweep.
  void assign(const std::vector<Eigen::Vector3d>& points);
  // Empties the grid (a new origin is taken from the next point) but keeps the cells' memory: the
  // evaluation refills the previous-sweep grid every sweep.
  void clear();
  // Squared distance from q to the nearest point; +inf when the grid is empty.
  double nearest_sq(const Eigen::Vector3d& q) const;
  size_t size() const { return points_; }
  bool empty() const { return points_ == 0; }
  size_t memory_bytes() const;

  static constexpr int kMaxRings = 8;

 private:
  uint32_t cell_slot(uint64_t cell_key);  // the cell of cell_key, appended when new
  struct RecentCells;
  // A cell's points (float, relative to the origin) in blocks of four, structure of arrays
  // (x0..x3 y0..y3 z0..z3): a query scans four points per step with 4-wide float arithmetic. The
  // unused lanes of the last block hold kFar (their distance never wins).
  static constexpr int kBlock = 12;
  static constexpr float kFar = 1e18f;
  struct Cell {
    uint64_t key = 0;
    uint32_t n = 0;
    uint32_t offset = 0;        // assign(): its first block in arena_
    std::vector<float> blocks;  // add(): its own blocks
  };
  // min(best, squared distance from q to each point of c), q relative to the origin.
  float scan(const Cell& c, const float q[3], float best) const;
  static float scan(const float* blocks, size_t floats, const float q[3], float best);
  double brute_force_sq(const float q[3]) const;
  // nearest_sq() beyond ring 1: best is the distance found in rings 0 and 1.
  double nearest_far(const float q[3], const Eigen::Vector3d& f, int64_t cx, int64_t cy, int64_t cz, double margin,
                     double best) const;

  double cell_m_;
  KeyPacker cells_keys_;
  SlotTable cells_index_;
  std::vector<Cell> cells_;  // cells_[0, used_) are in use; the rest keep their memory for reuse
  size_t used_ = 0;
  bool bulk_ = false;          // built by assign(): the cells' blocks are in arena_
  std::vector<float> arena_;   // assign(): every cell's blocks, cell after cell
  std::vector<uint32_t> cell_of_;  // assign(): the cell of each point
  bool dedup_;
  KeyPacker voxel_keys_;
  VoxelBlockSet voxels_;  // the occupied dedup voxels
  size_t points_ = 0;
};

}  // namespace wearmap::detail
