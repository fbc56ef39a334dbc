// Levenberg-Marquardt with honest termination, the rotation prior and the 4-DoF mode.
#include "optimizer.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "wearmap/core/error.hpp"
#include "wearmap/core/pose.hpp"

namespace wearmap {

Eigen::Isometry3d apply_step(const Eigen::Isometry3d& T, const Vector6d& xi) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = so3_exp(xi.head<3>()) * T.linear();
  out.translation() = T.translation() + xi.tail<3>();
  return orthonormalized(out.matrix());  // products of many rotations drift off SO(3)
}

namespace {

// Quadratic prior on the rotation: r = log(R R_prior^T) (a target-frame rotation vector: x, y are
// tilt = roll/pitch errors, z is yaw), cost r^T W r / 2 with W = diag(1/s_rp^2, 1/s_rp^2, 1/s_yaw^2).
// Its Jacobian w.r.t. w is the left Jacobian inverse of SO(3), ~I for the small r a prior implies.
void add_prior(const RotationPrior& prior, const Eigen::Isometry3d& T, Linearization* lin) {
  if (!prior.enabled) return;
  auto weight = [](double s) { return std::isinf(s) ? 0.0 : 1.0 / std::max(s * s, 1e-24); };
  const Eigen::Vector3d W(weight(prior.roll_pitch_stddev_rad), weight(prior.roll_pitch_stddev_rad),
                          weight(prior.yaw_stddev_rad));
  const Eigen::Vector3d r = so3_log(T.linear() * prior.R_target_source.transpose());
  lin->H.block<3, 3>(0, 0).diagonal() += W;
  lin->g.head<3>() += W.cwiseProduct(r);
  lin->cost += 0.5 * r.dot(W.cwiseProduct(r));
}

// With roll/pitch fixed, the initial rotation takes the prior's roll and pitch and keeps its yaw.
Eigen::Isometry3d with_prior_roll_pitch(const Eigen::Isometry3d& T, const RotationPrior& prior) {
  const Eigen::Vector3d rpy = rpy_from_rotation(T.linear());
  const Eigen::Vector3d rpy_prior = rpy_from_rotation(prior.R_target_source);
  Eigen::Isometry3d out = T;
  out.linear() = rotation_from_rpy(rpy_prior.x(), rpy_prior.y(), rpy.z());
  return out;
}

// Solves (H + lambda D) xi = -g on the free coordinates; false if the damped matrix is not
// positive definite (the full NDT Hessian can be indefinite far from the optimum).
bool solve_step(const Linearization& lin, double lambda, bool four_dof, Vector6d* xi) {
  const int idx6[6] = {0, 1, 2, 3, 4, 5}, idx4[4] = {2, 3, 4, 5};
  const int* idx = four_dof ? idx4 : idx6;
  const int n = four_dof ? 4 : 6;
  Eigen::MatrixXd A(n, n);
  Eigen::VectorXd b(n);
  double max_diag = 0.0;
  for (int i = 0; i < n; ++i) max_diag = std::max(max_diag, std::abs(lin.H(idx[i], idx[i])));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) A(i, j) = lin.H(idx[i], idx[j]);
    // Marquardt scaling, floored so that a zero diagonal (no constraint) is still damped.
    A(i, i) += lambda * std::max(std::abs(lin.H(idx[i], idx[i])), 1e-6 * max_diag + 1e-12);
    b(i) = -lin.g(idx[i]);
  }
  Eigen::LLT<Eigen::MatrixXd> llt(A);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::VectorXd x = llt.solve(b);
  if (!x.allFinite()) return false;
  xi->setZero();
  for (int i = 0; i < n; ++i) (*xi)(idx[i]) = x(i);
  return true;
}

}  // namespace

RegistrationResult optimize(const Eigen::Isometry3d& T_init, const RegistrationSettings& s, size_t num_points,
                            const LinearizeFn& linearize, const LinearizeFn& cost_only) {
  if (s.max_iterations < 1) throw usage_error("max_iterations", "must be >= 1");
  if (!(s.translation_eps_m > 0) || !(s.rotation_eps_rad > 0))
    throw usage_error("translation_eps_m/rotation_eps_rad", "must be positive");
  if (!(s.lambda_decrease > 0.0 && s.lambda_decrease < 1.0)) throw usage_error("lambda_decrease", "must be in (0, 1)");
  const auto t0 = std::chrono::steady_clock::now();
  const bool four_dof = s.prior.enabled && s.prior.fix_roll_pitch;
  RegistrationResult res;
  res.num_points = num_points;
  Eigen::Isometry3d T = four_dof ? with_prior_roll_pitch(T_init, s.prior) : T_init;
  // A prior that fixes roll/pitch must not also pull on them (they are not free): keep only yaw.
  RotationPrior prior = s.prior;
  if (four_dof) prior.roll_pitch_stddev_rad = std::numeric_limits<double>::infinity();

  Linearization lin = linearize(T);
  double data_cost = lin.cost;
  add_prior(prior, T, &lin);
  double lambda = 1e-4;
  int iterations = 0;
  bool converged = false, last_rejected = false;
  double max_length = std::numeric_limits<double>::infinity();
  while (iterations < s.max_iterations && lin.num_valid > 0) {
    Vector6d xi;
    if (!solve_step(lin, lambda, four_dof, &xi)) {
      lambda *= 10.0;
      if (lambda > 1e12) break;
      continue;
    }
    // After a rejection the trial is also capped at half the rejected step (in units of the
    // thresholds): the trial length then falls at least geometrically, so a rejected direction
    // reaches the termination test in a few cheap cost-only trials instead of waiting for the
    // damping to shorten it (with lambda alone, steps near the thresholds shrank by ~10% per trial).
    const double length = std::max(xi.tail<3>().norm() / s.translation_eps_m, xi.head<3>().norm() / s.rotation_eps_rad);
    if (length > max_length) xi *= max_length / length;
    const Eigen::Isometry3d T_new = apply_step(T, xi);
    // Termination: the step is below BOTH thresholds. An accepted step counts only if it is nearly
    // undamped (lambda <= 1 at most doubles the diagonal): a tiny step forced by heavy damping says
    // nothing about being at the minimum, and the next iterations would lower lambda and move on.
    // A rejected step below the thresholds counts at any lambda: the cost rises even along a step
    // that small, so the estimate is stuck within eps (NDT's cost is only piecewise smooth: points
    // crossing voxel faces change their neighbour sets, so its minimum often sits at such a kink).
    const bool small = xi.tail<3>().norm() < s.translation_eps_m && xi.head<3>().norm() < s.rotation_eps_rad;
    const bool final_if_accepted = small && lambda <= 1.5;
    // After a rejected trial the next one is likely rejected too, and a trial that ends the
    // iterations when accepted needs no new linearization: judge both by their cost alone.
    const bool judge_by_cost = cost_only && (last_rejected || final_if_accepted);
    Linearization lin_new = judge_by_cost ? cost_only(T_new) : linearize(T_new);
    double data_cost_new = lin_new.cost;
    add_prior(prior, T_new, &lin_new);
    ++iterations;
    last_rejected = !(lin_new.num_valid > 0 && lin_new.cost <= lin.cost);
    max_length = last_rejected ? 0.5 * std::min(length, max_length) : std::numeric_limits<double>::infinity();
    if (!last_rejected) {
      if (judge_by_cost && final_if_accepted) {
        // Converged: the reported H (health) stays that of the previous point, within eps of T.
        T = T_new, data_cost = data_cost_new;
        lin.cost = lin_new.cost, lin.num_valid = lin_new.num_valid;
        converged = true;
        break;
      }
      if (judge_by_cost) {
        lin_new = linearize(T_new);
        data_cost_new = lin_new.cost;
        add_prior(prior, T_new, &lin_new);
      }
      T = T_new, lin = std::move(lin_new), data_cost = data_cost_new;
      if (final_if_accepted) converged = true;
      lambda = std::max(lambda * s.lambda_decrease, 1e-8);
    } else {
      lambda *= 10.0;
      if (small) converged = true;
    }
    if (converged || lambda > 1e12) break;
  }
  res.T_target_source = T;
  res.iterations = iterations;
  res.converged = converged;
  res.score = data_cost;
  res.score_per_point = num_points ? data_cost / double(num_points) : 0.0;
  res.num_correspondences = lin.num_valid;
  res.H = lin.H;
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(lin.H, Eigen::EigenvaluesOnly);
  const auto& ev = es.eigenvalues();
  res.min_eigenvalue = ev(0);
  const double amax = ev.cwiseAbs().maxCoeff(), amin = ev.cwiseAbs().minCoeff();
  res.condition_number = amin > 0 ? amax / amin : std::numeric_limits<double>::infinity();
  res.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace wearmap
