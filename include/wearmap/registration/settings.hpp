#pragma once
// Settings and results of one registration (NDT or the ICP baselines). Plain structs with units.
// Tangent order of every 6-vector and 6x6 Hessian in wearmap: [rotation (rad), translation (m)].
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <vector>

namespace wearmap {

enum class RegistrationMethod { Ndt, Icp, PointToPlane };
RegistrationMethod method_from_string(const std::string& name);  // "ndt", "icp", "point-to-plane"
std::string to_string(RegistrationMethod method);

// A prior on the rotation of T_target_source (e.g. from the IMU): roll/pitch from gravity are
// trusted, indoor magnetic heading is doubtful, hence separate standard deviations.
struct RotationPrior {
  bool enabled = false;
  Eigen::Matrix3d R_target_source = Eigen::Matrix3d::Identity();
  double roll_pitch_stddev_rad = 0.0035;                             // ~0.2 deg
  double yaw_stddev_rad = std::numeric_limits<double>::infinity();  // inf = no yaw prior
  bool fix_roll_pitch = false;  // 4-DoF solve (x, y, z, yaw) with roll/pitch held at the prior's
};

struct RegistrationSettings {
  RegistrationMethod method = RegistrationMethod::Ndt;
  // NDT target
  double resolution_m = 1.0;      // voxel edge of the Gaussians
  int min_points_per_voxel = 5;   // voxels with fewer points carry no Gaussian
  double eigen_clamp_ratio = 1e-2;  // smallest eigenvalues raised to ratio * largest (Magnusson 2009)
  int neighbors = 7;              // voxels searched per point: 1 (own), 7 (+faces), 27 (+all)
  double outlier_ratio = 0.55;    // Magnusson's c1/c2 mixture, sets d1, d2
  std::vector<double> coarse_resolutions_m;  // multi-resolution: solved first, coarse to fine
  // true: Newton with Magnusson's full Hessian (eq. 6.13, incl. second derivatives), damped by LM;
  // false: its positive semi-definite Gauss-Newton part only (w J^T C J, an IRLS).
  bool ndt_full_hessian = true;
  // Warm-up (NDT with 7 or 27 neighbours): clouds of at least 2 * warmup_points points are first
  // aligned on every k-th point (about warmup_points of them) with warmup_eps_factor times the
  // step thresholds; the full cloud continues from there and its iterations alone decide
  // convergence; when the full solve finds a barely constrained translation (smallest / largest
  // eigenvalue of the Hessian's translation block < warmup_min_conditioning) it is redone from
  // the initial guess without the warm-up (iterations then count all three solves). 0 points: off.
  // The warm-up starts far from the optimum, where the full Hessian is often indefinite and the
  // damping high; lowering lambda more slowly there (x0.3 instead of x0.1 per accepted step) took
  // 15-26% fewer instructions on the hdl32 pair (BENCHMARK.md).
  int warmup_points = 2000;
  double warmup_eps_factor = 10.0;
  double warmup_min_conditioning = 0.07;
  double warmup_lambda_decrease = 0.3;
  // ICP baselines
  double max_correspondence_m = 1.0;
  int normal_neighbors = 10;      // point-to-plane: k for target normals
  // Optimizer and termination: stop when the step is below BOTH thresholds.
  int max_iterations = 40;
  // Levenberg-Marquardt: lambda is multiplied by this after an accepted step (by 10 after a
  // rejected one or a damped matrix that is not positive definite).
  double lambda_decrease = 0.1;
  double translation_eps_m = 1e-3;  // 1 mm: far below LiDAR registration accuracy
  double rotation_eps_rad = 1e-4;   // 0.006 deg
  int num_threads = 1;
  RotationPrior prior;
};

struct RegistrationResult {
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  int iterations = 0;
  bool converged = false;  // true only if the step criteria were met before max_iterations
  double score = 0.0;      // NDT: -sum of the point scores (lower is better); ICP: half the sum of
                           // squared point errors (m^2). Data term only (without the prior).
  double score_per_point = 0.0;    // score / num_points
  size_t num_points = 0;           // source points used
  size_t num_correspondences = 0;  // points with at least one Gaussian / neighbour in range
  // At the solution, incl. the prior; w.r.t. the perturbation R <- exp(w) R, t <- t + v of
  // src/registration/optimizer.hpp (w in the target frame), order [w, v].
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  double min_eigenvalue = 0.0;     // of H (health: degenerate geometry when small)
  double condition_number = 0.0;   // largest / smallest |eigenvalue| of H
  double time_ms = 0.0;            // the alignment alone
};

}  // namespace wearmap
