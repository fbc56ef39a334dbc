# Example settings of `wearmap run --config data/run.yaml` (every key is a field of RunConfig,
# include/wearmap/mapping/config.hpp; unknown keys are errors). These are the defaults.
# Strategy (the paper, Section 3.2)
mode: scan-to-map            # scan-to-map (suggested) | scan-to-scan (traditional)
registration: ndt            # ndt | icp | point-to-plane
imu: auto                    # auto (on when imu.csv exists) | on | off
imu_mode: both               # prealign (IMU rotation as the initial guess) | prior | both
imu_heading_prior: false     # prior/both: false = roll/pitch only (gravity); indoor heading is doubtful
imu_fusion_time_constant_s: 1.0  # with gyro rates: gyro integral pulled to the reports over this (0 = reports as is)
deskew: auto                 # auto (on when points carry a time) | on | off
deskew_iterations: 0         # re-deskew with the registered motion + re-register passes
deskew_redo_deg: 0.5         # also when the registered rotation differs by more (up to 2 passes; 0 = off)
# Sweep preparation (body frame)
min_range_m: 1.0
max_range_m: 120.0
body_box_min_m: [-0.5, -0.6, -2.0]   # the wearer
body_box_max_m: [0.5, 0.4, 0.3]
min_points: 200              # sweeps with fewer points are skipped (counted warning)
reg_voxel_m: 0.15            # downsampling of the registered sweep
# NDT
ndt_resolution_m: 1.0
ndt_min_points_per_voxel: 5
ndt_neighbors: 27            # 1, 7 or 27 voxels per point
max_iterations: 30
recovery_resolution_m: 2.0   # coarser map for the retry of a suspicious sweep
local_map_radius_m: 0.0      # > 0: bounded NDT map around the wearer (very long walks)
ndt_fine_resolution_m: 0.5   # second, finer NDT stage after the 1 m one (0 = off)
ndt_fine_neighbors: 1        # 1, 7 or 27 voxels per point in the fine stage
ndt_fine_guess_check_m: 0.05 # fine stage also from the guess when the 1 m stage moved more (0 = off)
ndt_fine_guess_margin: 0.06  # the guess's solution kept unless the other scores this much better
ndt_first_stage_stride: 3    # with the fine stage: the 1 m stage aligns every k-th point (1 = all)
# ICP baselines
icp_max_correspondence_m: 0.5
icp_map_voxel_m: 0.2
icp_target_radius_m: 40.0
# Output map
map_voxel_m: 0.02
map_formats: las,ply
map_memory_mb: 256        # output map budget; past it the map is spilled to disk (0 = none)
map_spill_dir: ""         # "" = the --out folder
crs: ""                   # the world frame's CRS for map.las / map.ply, e.g. EPSG:25832 ("" = a local frame)
# Evaluation (excluded from the registration timing)
evaluate: true
eval_voxel_m: 0.05
eval_radius_m: 40.0                 # cap of a nearest-neighbour distance (m), exact below it
eval_max_correspondence_m: 0.1
# Health
health_min_fitness: 0.5
health_jump_m: 0.3
health_jump_deg: 5.0
health_imu_disagree_deg: 3.0
health_min_eigenvalue: 0.0
# Run control
max_sweeps: 0
num_threads: 2
