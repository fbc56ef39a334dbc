// ATE (evo_ape-like, optional SE(3) Umeyama alignment without scale) and KITTI-style RPE.
#include "wearmap/eval/trajectory_metrics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "wearmap/core/error.hpp"
#include "wearmap/core/pose.hpp"

namespace wearmap {
namespace {

struct Pair {
  Eigen::Isometry3d gt, est;
};

// Each estimated pose with the ground truth interpolated at its time; outside gt's span: skipped.
std::vector<Pair> associate(const Trajectory& est, const Trajectory& gt) {
  std::vector<Pair> pairs;
  for (const auto& p : est.poses())
    if (gt.covers(p.t)) pairs.push_back({gt.at(p.t), p.T});
  return pairs;
}

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(h), v.end());
  if (v.size() % 2) return v[h];
  const double hi = v[h];
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<long>(h)));
}

constexpr double kDeg = 180.0 / M_PI;

// Rotation angle via the quaternion (atan2): acos of the trace loses ~1e-8 rad near zero, which
// would hide sub-microdegree errors.
double angle_deg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * kDeg; }

}  // namespace

AteResult compute_ate(const Trajectory& estimate, const Trajectory& groundtruth, bool align_se3) {
  const std::vector<Pair> pairs = associate(estimate, groundtruth);
  if (pairs.empty())
    throw Error("ate", "no estimated pose lies within the ground truth's time span [" +
                           std::to_string(groundtruth.start_time()) + ", " +
                           std::to_string(groundtruth.end_time()) + "] s");
  AteResult r;
  r.pairs = pairs.size();
  if (align_se3) {
    if (pairs.size() < 3)
      throw Error("ate", "SE(3) alignment needs at least 3 matched poses, got " + std::to_string(pairs.size()));
    // Umeyama (1991) without scale: least-squares R, t with p_gt ~ R p_est + t, on the positions,
    // centred first so georeferenced coordinates keep their precision.
    Eigen::Matrix3Xd src(3, pairs.size()), dst(3, pairs.size());
    for (size_t i = 0; i < pairs.size(); ++i) {
      src.col(static_cast<Eigen::Index>(i)) = pairs[i].est.translation();
      dst.col(static_cast<Eigen::Index>(i)) = pairs[i].gt.translation();
    }
    r.T_gt_est.matrix() = Eigen::umeyama(src, dst, false);
  }
  std::vector<double> te(pairs.size()), re(pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Eigen::Isometry3d E = pairs[i].gt.inverse() * (r.T_gt_est * pairs[i].est);
    te[i] = E.translation().norm();
    re[i] = angle_deg(E.linear());
  }
  r.rmse_m = rms(te);
  double sum = 0.0;
  for (double x : te) sum += x;
  r.mean_m = sum / static_cast<double>(te.size());
  r.median_m = median(te);
  r.max_m = *std::max_element(te.begin(), te.end());
  r.rot_rmse_deg = rms(re);
  return r;
}

std::vector<RpeResult> compute_rpe(const Trajectory& estimate, const Trajectory& groundtruth,
                                   const std::vector<double>& deltas_m) {
  const std::vector<Pair> pairs = associate(estimate, groundtruth);
  // Distance travelled along the ground-truth path up to each matched pose (KITTI devkit).
  std::vector<double> dist(pairs.size(), 0.0);
  for (size_t i = 1; i < pairs.size(); ++i)
    dist[i] = dist[i - 1] + (pairs[i].gt.translation() - pairs[i - 1].gt.translation()).norm();

  std::vector<RpeResult> out;
  for (double delta : deltas_m) {
    if (!(delta > 0.0)) throw usage_error("rpe-deltas", "distances must be > 0 m, got " + std::to_string(delta));
    RpeResult r;
    r.delta_m = delta;
    double t2 = 0, r2 = 0, t_rel = 0, r_rel = 0;
    size_t last = 0;
    for (size_t first = 0; first < pairs.size(); ++first) {
      // The first pose at least delta metres further along the path (monotone, so 'last' only grows).
      last = std::max(last, first + 1);
      while (last < pairs.size() && dist[last] < dist[first] + delta) ++last;
      if (last >= pairs.size()) break;
      const Eigen::Isometry3d d_gt = pairs[first].gt.inverse() * pairs[last].gt;
      const Eigen::Isometry3d d_est = pairs[first].est.inverse() * pairs[last].est;
      const Eigen::Isometry3d E = d_est.inverse() * d_gt;
      const double te = E.translation().norm(), re = angle_deg(E.linear());
      // Normalize by the requested length, as the KITTI devkit does.
      t2 += te * te, r2 += re * re, t_rel += te / delta, r_rel += re / delta;
      ++r.pairs;
    }
    if (r.pairs > 0) {
      const double n = static_cast<double>(r.pairs);
      r.trans_rmse_m = std::sqrt(t2 / n);
      r.rot_rmse_deg = std::sqrt(r2 / n);
      r.trans_percent = 100.0 * t_rel / n;
      r.rot_deg_per_m = r_rel / n;
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace wearmap
