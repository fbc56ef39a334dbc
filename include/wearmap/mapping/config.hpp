#pragma once
// Settings of `wearmap run`: one plain struct, mirrored 1:1 in YAML (data/run.yaml) and printed back
// into summary.json so a run can be reproduced. Keys are the field names; unknown keys are errors.
#include <array>
#include <filesystem>
#include <string>

namespace wearmap {

struct RunConfig {
  // Strategy (the paper, Section 3.2).
  std::string mode = "scan-to-map";    // scan-to-map (suggested) | scan-to-scan (traditional)
  std::string registration = "ndt";    // ndt | icp | point-to-plane
  std::string imu = "auto";            // auto (on when the recording has IMU data) | on | off
  // prealign (IMU rotation as the initial guess) | prior (a rotation prior in the solve) | both.
  // both + roll/pitch-only prior: ATE 0.47-0.55 cm vs prealign 0.56-0.65 cm (85 s walks, 3 seeds).
  std::string imu_mode = "both";
  bool imu_heading_prior = false;      // prior/both: also pull the heading; off: roll/pitch only (gravity),
                                       // a magnetometer heading is doubtful indoors (2 deg/min drift: 0.54 -> 1.0 cm)
  // With gyro rates in imu.csv: the time constant (s) pulling the gyro integral toward the reported
  // orientation (ImuTrack's complementary filter); 0 = the reported orientations as they are. Longer
  // trusts the gyro more (a noisy AHRS), shorter the reports (a drifting gyro).
  double imu_fusion_time_constant_s = 1.0;
  std::string deskew = "auto";         // auto (on when points carry times) | on | off
  int deskew_iterations = 0;           // re-deskew with the registered motion + re-register passes
  // Re-deskew + re-register (up to two passes in all) while the registered rotation differs from
  // the one the sweep was deskewed with by more than this (deg; 0 = off). Matters without the IMU.
  double deskew_redo_deg = 0.5;
  // Sweep preparation (body frame = rig.body_frame).
  double min_range_m = 1.0;            // drops points closer to the LiDAR than this
  double max_range_m = 120.0;
  std::array<double, 3> body_box_min_m = {-0.5, -0.6, -2.0};  // the wearer, body frame
  std::array<double, 3> body_box_max_m = {0.5, 0.4, 0.3};
  int min_points = 200;                // sweeps with fewer prepared points are skipped
  // Downsampling of the registered sweep. 0.15 (was 0.2, with stride 2 below): one fast turn 1.75 m
  // from two lab walls, where a solution 14 cm off scored better from 0.2 m points, went from ATE
  // 1.45 / 1.86 to 0.50 / 0.82 cm (two map frames; 40 frames <= 0.83 cm), for +7% registration CPU
  // and no change end to end (BENCHMARK.md, session 12).
  double reg_voxel_m = 0.15;
  // NDT.
  double ndt_resolution_m = 1.0;
  int ndt_min_points_per_voxel = 5;
  // 1, 7 or 27 voxels per point. 27: with 7, single sweeps slid 5-20 cm along the corridor near its
  // end on every revisit after the second round (650 s walk, with the stride below: ATE 1.59 ->
  // 0.59 cm, reference RMSE 0.75 -> 0.27 cm; BENCHMARK.md "Long walks, session 5").
  int ndt_neighbors = 27;
  int max_iterations = 30;
  double recovery_resolution_m = 2.0;  // coarser NDT map used to retry a suspicious sweep
  double local_map_radius_m = 0.0;     // > 0: NDT voxels farther than this from the wearer are dropped
  // > 0: a second NDT stage at this finer resolution, from the result of the first (scan-to-map;
  // 0 = off). 0.5 m: ATE 1.8 -> 0.55 cm on the 85 s walk; 0.4 m diverged (basin too narrow).
  double ndt_fine_resolution_m = 0.5;
  int ndt_fine_neighbors = 1;          // 1, 7 or 27 voxels per point in the fine stage
  // The fine stage also starts from the motion-model guess when the first stage moved more than
  // this (m; 10x it in deg) or its refinement failed; that solution is kept unless the other scores
  // better by more than the margin (fraction of the score). 0 m = off. 40 placements of the map
  // frame on the 65 s walk, with 0.2 m points: ATE 0.41-5.85 cm (13 above 1 cm) -> 0.41-1.86 cm (2);
  // without initial_pose, 4 walks: 1.81-2.19 -> 0.42-0.45 cm (BENCHMARK.md, session 12).
  double ndt_fine_guess_check_m = 0.05;
  double ndt_fine_guess_margin = 0.06;
  // With the fine stage, the first stage only has to find its basin: it aligns every k-th point
  // (1 = all). 2 with 27 neighbours: registration thread 3.3-3.6 ms per sweep vs 3.2 with 7 on all
  // points (65 s walk, idle); 27 on all points cost +21-28% CPU end to end. 3 since the 0.15 m
  // downsampling (about as many points as 2 had at 0.2 m).
  int ndt_first_stage_stride = 3;
  // ICP baselines (scan-to-map target = map points near the wearer).
  double icp_max_correspondence_m = 0.5;
  double icp_map_voxel_m = 0.2;
  double icp_target_radius_m = 40.0;
  // Output map.
  double map_voxel_m = 0.02;
  std::string map_formats = "las,ply"; // comma list of las, ply, pcd
  // Memory budget of the output map (MiB; 0 = none). Past it the map's voxels are written to disk
  // and merged there after the walk: a 2 cm map of a site grows with every pass over it (1.7x the
  // voxels for a 10x longer walk), the budget holds the memory. The 65 s simulated walk's map
  // takes ~240 MiB.
  double map_memory_mb = 256.0;
  // Where the spilled map goes: "" = the run's --out folder (the system's temp folder for library
  // callers without one). Unnamed files: nothing is left there, even after a crash.
  std::string map_spill_dir;
  // The CRS of the world frame (initial_pose in, e.g., UTM): "EPSG:25832", a PROJ string or WKT.
  // map.las then carries it (OGC WKT VLR), map.ply names it. "" = none (a local frame).
  std::string crs;
  // Evaluation (the paper's Table 4 measures; excluded from the registration timing).
  bool evaluate = true;
  double eval_voxel_m = 0.05;          // voxel map of raw registered points used as the fixed cloud
  double eval_radius_m = 40.0;         // cap of a point's NN distance (exact below it; the fixed cloud is
                                       // the whole map, searched in a hashed grid, not a cut-out near the wearer)
  double eval_max_correspondence_m = 0.1;  // inlier RMSE and fitness
  // Health (issue 7).
  double health_min_fitness = 0.5;     // fraction of points with a Gaussian / neighbour
  double health_jump_m = 0.3;          // vs the motion-model (+IMU) guess
  double health_jump_deg = 5.0;
  double health_imu_disagree_deg = 3.0;  // sweep-to-sweep rotation vs the IMU's
  // Extra absolute check of the Hessian per point (0 = off); the degenerate flag is always on
  // through the translation conditioning (health.hpp).
  double health_min_eigenvalue = 0.0;
  // Run control.
  int max_sweeps = 0;                  // 0 = all
  int num_threads = 2;                 // >= 2: reading, evaluation and map merging run on their own threads
                                       // beside the (then serial) registration, the outputs on N threads
                                       // (same results as 1); 1: all serial
};

// Reads a YAML config over `base`. Throws wearmap::Error naming the file, line and key.
RunConfig load_run_config(const std::filesystem::path& path, const RunConfig& base = {});
// Sets one field from its text form (YAML scalar or [x, y, z]), e.g. ("ndt_resolution_m", "0.8"):
// command-line overrides. Throws usage_error for an unknown key or a bad value.
void apply_setting(RunConfig& config, const std::string& key, const std::string& value);
// Throws usage_error naming the setting when a value is out of range or not a known choice.
void validate(const RunConfig& config);
// The config as YAML (same keys as load_run_config accepts) and as JSON (summary.json).
std::string to_yaml(const RunConfig& config);
std::string to_json(const RunConfig& config);

}  // namespace wearmap
