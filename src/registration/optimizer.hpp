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

// Symmetric 3x3 matrix, upper triangle: xx xy xz yy yz zz.
struct Sym3 {
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
};

struct Linearization {
  Matrix6d H = Matrix6d::Zero();  // only the upper triangle is accumulated; finish() mirrors it
  Vector6d g = Vector6d::Zero();
  double cost = 0.0;
  size_t num_valid = 0;

  // Adds one point's factor output (see the file comment), written out on the upper triangles:
  // with A = [y]x M (rows a_i), H_wv += A, H_ww += A [y]x^T whose row i is (y x a_i)^T.
  void add_point(const Eigen::Vector3d& y, const Sym3& M, const Eigen::Vector3d& b, double cost_i,
                 bool second_order) {
    const double Mf[3][3] = {{M.xx, M.xy, M.xz}, {M.xy, M.yy, M.yz}, {M.xz, M.yz, M.zz}};
    double A[3][3];  // [y]x M: column j is y x M_j
    for (int j = 0; j < 3; ++j) {
      A[0][j] = y.y() * Mf[2][j] - y.z() * Mf[1][j];
      A[1][j] = y.z() * Mf[0][j] - y.x() * Mf[2][j];
      A[2][j] = y.x() * Mf[1][j] - y.y() * Mf[0][j];
    }
    for (int i = 0; i < 3; ++i) {
      // (y x a_i): row i of A [y]x^T; only columns j >= i are needed.
      const double c0 = y.y() * A[i][2] - y.z() * A[i][1];
      const double c1 = y.z() * A[i][0] - y.x() * A[i][2];
      const double c2 = y.x() * A[i][1] - y.y() * A[i][0];
      const double c[3] = {c0, c1, c2};
      for (int j = i; j < 3; ++j) H(i, j) += c[j];
      for (int j = 0; j < 3; ++j) H(i, 3 + j) += A[i][j];
    }
    H(3, 3) += M.xx, H(3, 4) += M.xy, H(3, 5) += M.xz, H(4, 4) += M.yy, H(4, 5) += M.yz, H(5, 5) += M.zz;
    if (second_order) {  // (y b^T + b y^T)/2 - (b.y) I
      const double by = b.dot(y);
      for (int i = 0; i < 3; ++i)
        for (int j = i; j < 3; ++j) H(i, j) += 0.5 * (y(i) * b(j) + b(i) * y(j)) - (i == j ? by : 0.0);
    }
    g.head<3>() += y.cross(b);
    g.tail<3>() += b;
    cost += cost_i;
    ++num_valid;
  }
  void finish() { H.triangularView<Eigen::StrictlyLower>() = H.transpose(); }
  Linearization& operator+=(const Linearization& o) {
    H += o.H, g += o.g, cost += o.cost, num_valid += o.num_valid;
    return *this;
  }
};

// Linearizes the cost of all source points at T_target_source.
using LinearizeFn = std::function<Linearization(const Eigen::Isometry3d& T_target_source)>;

// Levenberg-Marquardt on the linearizations, with settings.prior, fix_roll_pitch and termination:
// converged only when a step is below BOTH translation_eps_m and rotation_eps_rad.
// cost_only (optional) returns a Linearization with only cost and num_valid filled, cheaper than
// linearize: trial steps after a rejected one are judged with it and only an accepted step is then
// linearized (near the optimum most trials are rejected; each costs one pass over the points).
RegistrationResult optimize(const Eigen::Isometry3d& T_init, const RegistrationSettings& settings,
                            size_t num_points, const LinearizeFn& linearize, const LinearizeFn& cost_only = {});

// Pose update of the parametrization above.
Eigen::Isometry3d apply_step(const Eigen::Isometry3d& T, const Vector6d& xi);

}  // namespace wearmap
