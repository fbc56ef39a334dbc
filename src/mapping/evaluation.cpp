// Whole-run accuracy: ATE / RPE against groundtruth.tum, the paper's Table 5 check against
// reference.yaml on the output map.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "voxel_hash.hpp"
#include "wearmap/mapping/pipeline.hpp"
#include "wearmap/preprocess/filters.hpp"

namespace wearmap {
namespace {

// The map points that can fall in any reference box once moved by T_dst_map (the boxes are in the
// dst frame), moved into dst: the same points, in the same order, that the boxes select from the
// whole moved map, without copying and moving the whole map (1.5 M points on a 10 s walk).
PointCloud reference_candidates(const PointCloud& map, const std::vector<ReferenceDistance>& refs,
                                const Eigen::Isometry3d& T_dst_map) {
  const Eigen::Isometry3d T_map_dst = T_dst_map.inverse();
  std::vector<Eigen::AlignedBox3d> boxes;  // each box's bounding box in the map frame, padded
  for (const auto& ref : refs)
    for (const Box& b : ref.between) {
      Eigen::AlignedBox3d bb;
      for (int i = 0; i < 8; ++i)
        bb.extend(T_map_dst * Eigen::Vector3d(i & 1 ? b.max.x() : b.min.x(), i & 2 ? b.max.y() : b.min.y(),
                                              i & 4 ? b.max.z() : b.min.z()));
      const Eigen::Vector3d pad = Eigen::Vector3d::Constant(1e-6);
      boxes.emplace_back(bb.min() - pad, bb.max() + pad);
    }
  // A coarse x-y grid over the boxes' union lists the boxes touching each cell: a point tests only
  // its cell's boxes (most cells have none: the boxes are thin slabs at a few walls), with the same
  // exact containment test, so the same points in the same order.
  PointCloud out;
  if (boxes.empty()) return out;
  Eigen::AlignedBox3d all;
  for (const auto& b : boxes) all.extend(b);
  constexpr double kCell_m = 0.5;
  const Eigen::Vector2d lo = all.min().head<2>();
  const int nx = static_cast<int>(std::min(256.0, std::floor((all.max().x() - lo.x()) / kCell_m) + 1));
  const int ny = static_cast<int>(std::min(256.0, std::floor((all.max().y() - lo.y()) / kCell_m) + 1));
  const double inv_x = nx / std::max(all.max().x() - lo.x(), 1e-9), inv_y = ny / std::max(all.max().y() - lo.y(), 1e-9);
  const auto cell = [&](double v, double v0, double inv, int n) {
    return std::clamp(static_cast<int>(std::floor((v - v0) * inv)), 0, n - 1);
  };
  std::vector<std::vector<uint32_t>> in_cell(size_t(nx) * size_t(ny));
  for (size_t k = 0; k < boxes.size(); ++k)
    for (int y = cell(boxes[k].min().y(), lo.y(), inv_y, ny); y <= cell(boxes[k].max().y(), lo.y(), inv_y, ny); ++y)
      for (int x = cell(boxes[k].min().x(), lo.x(), inv_x, nx); x <= cell(boxes[k].max().x(), lo.x(), inv_x, nx); ++x)
        in_cell[size_t(y) * size_t(nx) + size_t(x)].push_back(static_cast<uint32_t>(k));
  const auto selected = [&](const Eigen::Vector3d& p) {
    if (!all.contains(p)) return false;
    const auto& ks = in_cell[size_t(cell(p.y(), lo.y(), inv_y, ny)) * size_t(nx) + size_t(cell(p.x(), lo.x(), inv_x, nx))];
    return std::any_of(ks.begin(), ks.end(), [&](uint32_t k) { return boxes[k].contains(p); });
  };
  // Counted first: the walls' slabs hold a good part of the map (a growing vector copied and
  // faulted in its pages several times over).
  const size_t n = static_cast<size_t>(std::count_if(map.xyz.begin(), map.xyz.end(), selected));
  out.xyz.reserve(n);
  detail::advise_huge_pages(out.xyz.data(), n * sizeof(Eigen::Vector3d));
  for (const auto& p : map.xyz)
    if (selected(p)) out.xyz.push_back(p);
  transform_in_place(out, T_dst_map);
  return out;
}

}  // namespace

void evaluate_run(RunResult& r, const Recording& rec) {
  RunEvaluation& e = r.evaluation;
  if (rec.groundtruth && !rec.groundtruth->empty() && r.trajectory.size() >= 2) {
    e.has_groundtruth = true;
    e.ate_aligned = compute_ate(r.trajectory, *rec.groundtruth, true);
    e.ate_raw = compute_ate(r.trajectory, *rec.groundtruth, false);
    e.rpe = compute_rpe(r.trajectory, *rec.groundtruth, {1.0, 2.0, 5.0, 10.0});
  }
  if (!rec.reference.empty() && !r.map.empty()) {
    e.has_reference = true;
    // Without a control pose the map is in the first sweep's frame: place it with the trajectory
    // alignment (like georeferencing on control points) before measuring the reference distances.
    e.reference_via_groundtruth = !rec.rig.initial_pose && e.has_groundtruth;
    const Eigen::Isometry3d T = e.reference_via_groundtruth ? e.ate_aligned.T_gt_est : Eigen::Isometry3d::Identity();
    e.reference = check_reference(reference_candidates(r.map, rec.reference, T), rec.reference);
  }
}

}  // namespace wearmap
