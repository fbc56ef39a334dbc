#pragma once
// The parts every registration here is composed of (small_gicp's design, STYLE.md):
//  - a per-point factor (NDT, point-to-point, point-to-plane) that returns, for one source point,
//    a 3x3 weight M, a 3-vector b and its cost, all in terms of the transformed point q;
//  - a reduction over the points (serial or TBB, deterministic for any thread count);
//  - the optimizer (Levenberg-Marquardt around Newton / Gauss-Newton steps) with honest termination.
//
// Parametrization (the one place it is defined): the pose T_target_source = (R, t) is perturbed as
//   R <- exp([w]x) R,  t <- t + v,   tangent xi = [w (rad), v (m)]  (order [rotation, translation]).
// w is a rotation vector in the TARGET frame about the source origin, so its z component is yaw
// about the target's vertical and a left exp(w_z e_z) keeps roll and pitch exactly (4-DoF solve).
// A source point p maps to q = exp([w]x) y + t + v with y = R p, hence
//   dq/dxi = J = [ -[y]x | I ],   d2q/dw_i dw_j = (e_i x (e_j x y) + e_j x (e_i x y)) / 2.
// For a point whose cost has gradient b = dcost/dq and (Gauss-)Newton weight M = d2cost/dq2:
//   g += [ y x b ; b ],  H += [ [y]x M [y]x^T , [y]x M ; M [y]x^T , M ]
//   plus, for a full Newton Hessian, H_ww += (y b^T + b y^T)/2 - (b.y) I.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>

#include "wearmap/registration/settings.hpp"

namespace wearmap {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

struct Linearization {
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  double cost = 0.0;
  size_t num_valid = 0;

  // Adds one point's factor output (see the file comment). Only the needed blocks are formed.
  void add_point(const Eigen::Vector3d& y, const Eigen::Matrix3d& M, const Eigen::Vector3d& b, double cost_i,
                 bool second_order) {
    Eigen::Matrix3d Y;  // [y]x
    Y << 0, -y.z(), y.y(), y.z(), 0, -y.x(), -y.y(), y.x(), 0;
    const Eigen::Matrix3d YM = Y * M;
    H.block<3, 3>(0, 0).noalias() -= YM * Y;  // [y]x M [y]x^T = -[y]x M [y]x
    H.block<3, 3>(0, 3) += YM;
    H.block<3, 3>(3, 3) += M;
    if (second_order) {
      H.block<3, 3>(0, 0).noalias() += 0.5 * (y * b.transpose() + b * y.transpose());
      H.block<3, 3>(0, 0).diagonal().array() -= b.dot(y);
    }
    g.head<3>() += y.cross(b);
    g.tail<3>() += b;
    cost += cost_i;
    ++num_valid;
  }
  void finish() { H.block<3, 3>(3, 0) = H.block<3, 3>(0, 3).transpose(); }
  Linearization& operator+=(const Linearization& o) {
    H += o.H, g += o.g, cost += o.cost, num_valid += o.num_valid;
    return *this;
  }
};

// Linearizes the cost of all source points at T_target_source.
using LinearizeFn = std::function<Linearization(const Eigen::Isometry3d& T_target_source)>;

// Levenberg-Marquardt on the linearizations, with settings.prior, fix_roll_pitch and termination:
// converged only when a step is below BOTH translation_eps_m and rotation_eps_rad.
RegistrationResult optimize(const Eigen::Isometry3d& T_init, const RegistrationSettings& settings,
                            size_t num_points, const LinearizeFn& linearize);

// Pose update of the parametrization above.
Eigen::Isometry3d apply_step(const Eigen::Isometry3d& T, const Vector6d& xi);

}  // namespace wearmap
