// Whole-run accuracy: ATE / RPE against groundtruth.tum, the paper's Table 5 check against
// reference.yaml on the output map.
#include "wearmap/mapping/pipeline.hpp"
#include "wearmap/preprocess/filters.hpp"

namespace wearmap {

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
    if (!rec.rig.initial_pose && e.has_groundtruth) {
      // Without a control pose the map is in the first sweep's frame: place it with the trajectory
      // alignment (like georeferencing on control points) before measuring the reference distances.
      e.reference_via_groundtruth = true;
      e.reference = check_reference(transformed(r.map, e.ate_aligned.T_gt_est), rec.reference);
    } else {
      e.reference = check_reference(r.map, rec.reference);
    }
  }
}

}  // namespace wearmap
