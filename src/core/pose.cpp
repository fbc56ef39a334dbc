#include "wearmap/core/pose.hpp"

#include <cmath>

namespace wearmap {

Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  double roll, yaw;
  if (std::abs(R(2, 0)) < 1.0 - 1e-12) {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  } else {  // gimbal lock: put everything into yaw
    roll = 0.0;
    yaw = std::atan2(-R(0, 1), R(1, 1));
  }
  return {roll, pitch, yaw};
}

Eigen::Isometry3d pose_from_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_rpy(rpy.x(), rpy.y(), rpy.z());
  T.translation() = xyz;
  return T;
}

Eigen::Isometry3d pose_from_xyz_rpy_deg(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy_deg) {
  return pose_from_xyz_rpy(xyz, rpy_deg * (M_PI / 180.0));
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w) {
  const double th = w.norm();
  if (th < 1e-12) return Eigen::Matrix3d::Identity() + skew(w);
  return Eigen::AngleAxisd(th, w / th).toRotationMatrix();
}

Eigen::Vector3d so3_log(const Eigen::Matrix3d& R) {
  Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// Left Jacobian V of SO(3): t = V v for the SE(3) exponential.
static Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& w) {
  const double th = w.norm();
  const Eigen::Matrix3d W = skew(w);
  if (th < 1e-8) return Eigen::Matrix3d::Identity() + 0.5 * W;
  return Eigen::Matrix3d::Identity() + (1 - std::cos(th)) / (th * th) * W +
         (th - std::sin(th)) / (th * th * th) * W * W;
}

Eigen::Isometry3d se3_exp(const Eigen::Matrix<double, 6, 1>& xi) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = xi.head<3>();
  T.linear() = so3_exp(w);
  T.translation() = so3_left_jacobian(w) * xi.tail<3>();
  return T;
}

Eigen::Matrix<double, 6, 1> se3_log(const Eigen::Isometry3d& T) {
  Eigen::Matrix<double, 6, 1> xi;
  const Eigen::Vector3d w = so3_log(T.linear());
  xi.head<3>() = w;
  xi.tail<3>() = so3_left_jacobian(w).inverse() * T.translation();
  return xi;
}

Eigen::Isometry3d interpolate(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1, double s) {
  const Eigen::Quaterniond q0(T0.linear()), q1(T1.linear());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q0.slerp(s, q1).normalized().toRotationMatrix();
  T.translation() = (1.0 - s) * T0.translation() + s * T1.translation();
  return T;
}

double rotation_angle_rad(const Eigen::Matrix3d& R) {
  return std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0));
}

double translation_error_m(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B) {
  return (A.inverse() * B).translation().norm();
}

double rotation_error_deg(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B) {
  return rotation_angle_rad((A.inverse() * B).linear()) * 180.0 / M_PI;
}

bool poses_within(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B, double max_m, double max_deg) {
  return translation_error_m(A, B) < max_m && rotation_error_deg(A, B) < max_deg;
}

Eigen::Isometry3d orthonormalized(const Eigen::Matrix4d& M) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond q(Eigen::Matrix3d(M.block<3, 3>(0, 0)));
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = M.block<3, 1>(0, 3);
  return T;
}

}  // namespace wearmap
