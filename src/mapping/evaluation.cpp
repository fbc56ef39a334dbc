// Whole-run accuracy: ATE / RPE against groundtruth.tum, the paper's Table 5 check against
// reference.yaml on the output map.
#include <algorithm>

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
  PointCloud out;
  for (const auto& p : map.xyz)
    if (std::any_of(boxes.begin(), boxes.end(), [&p](const Eigen::AlignedBox3d& b) { return b.contains(p); }))
      out.xyz.push_back(p);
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
