#pragma once
// Poses are Eigen::Isometry3d in doubles, named T_a_b: maps coordinates in frame b into frame a,
// so chains read right to left: T_world_lidar = T_world_body * T_body_lidar.
// rpy convention everywhere (DATASET.md): R = Rz(yaw) * Ry(pitch) * Rx(roll).
#include <Eigen/Geometry>

namespace wearmap {

Eigen::Matrix3d rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad);
// Returns (roll, pitch, yaw) in radians for R = Rz(yaw) Ry(pitch) Rx(roll); pitch in [-pi/2, pi/2].
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R);
Eigen::Isometry3d pose_from_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy_rad);
Eigen::Isometry3d pose_from_xyz_rpy_deg(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy_deg);

// SO(3)/SE(3) exponential and logarithm. Tangent order is [rotation (rad), translation (m)]
// everywhere in wearmap (registration Hessians included).
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& omega);
Eigen::Vector3d so3_log(const Eigen::Matrix3d& R);
Eigen::Isometry3d se3_exp(const Eigen::Matrix<double, 6, 1>& xi);  // [omega, v] -> pose
Eigen::Matrix<double, 6, 1> se3_log(const Eigen::Isometry3d& T);
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

// Interpolation between two poses at fraction s in [0,1]: slerp of rotation, lerp of translation.
Eigen::Isometry3d interpolate(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1, double s);

// Error measures for tests and evaluation.
double rotation_angle_rad(const Eigen::Matrix3d& R);  // angle of a rotation
double translation_error_m(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B);  // |t(A^-1 B)|
double rotation_error_deg(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B);   // angle(A^-1 B)
// Both errors below the limits (m, deg): B is A, up to a tolerance.
bool poses_within(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B, double max_m, double max_deg);

// Re-orthonormalizes the rotation part (after reading a 4x4 from text, say).
Eigen::Isometry3d orthonormalized(const Eigen::Matrix4d& M);

}  // namespace wearmap
