#include "wearmap/preprocess/deskew.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "wearmap/core/pose.hpp"
#include "wearmap/core/rounding.hpp"

namespace wearmap {

namespace {

// out[k] = T(time_k) * in[k] with T sampled at `samples` instants over the times' span (the nearest
// sample per point). out may alias in.
void deskew_into(const PointCloud& cloud, const SweepMotion& T_start_sensor, int samples, Eigen::Vector3d* out) {
  const auto [lo_it, hi_it] = std::minmax_element(cloud.time.begin(), cloud.time.end());
  const double t0 = *lo_it, t1 = *hi_it;
  const int n = std::max(2, samples);
  const double step = (t1 - t0) / (n - 1);
  // Reused: a sweep is deskewed several times a second. Bound once: every access to a
  // thread_local in this position-independent code is a __tls_get_addr call (once per point before).
  thread_local std::vector<Eigen::Matrix3d> R_tls;
  thread_local std::vector<Eigen::Vector3d> p_tls;
  std::vector<Eigen::Matrix3d>& R = R_tls;
  std::vector<Eigen::Vector3d>& p = p_tls;
  R.resize(n);
  p.resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d T = T_start_sensor(t0 + step * i);
    R[i] = T.linear();
    p[i] = T.translation();
  }
  const double inv_step = step > 0.0 ? 1.0 / step : 0.0;
  const Eigen::Matrix3d* Rs = R.data();
  const Eigen::Vector3d* ps = p.data();
  const double* time = cloud.time.data();
  const Eigen::Vector3d* xyz = cloud.xyz.data();
  for (size_t k = 0, size = cloud.size(); k < size; ++k) {
    // The nearest sample (round_half_away: no libm call, once per point); NaN -> sample 0.
    const double r = round_half_away((time[k] - t0) * inv_step);
    const int i = r >= 0.0 ? (r < n - 1 ? static_cast<int>(r) : n - 1) : 0;
    out[k] = Rs[i] * xyz[k] + ps[i];
  }
}

}  // namespace

void deskew_in_place(PointCloud& cloud, const SweepMotion& T_start_sensor, int samples) {
  if (!cloud.has_time() || cloud.empty()) return;
  deskew_into(cloud, T_start_sensor, samples, cloud.xyz.data());
}

void deskew_positions(const PointCloud& cloud, const SweepMotion& T_start_sensor, std::vector<Eigen::Vector3d>& out,
                      int samples) {
  out.resize(cloud.size());
  if (!cloud.has_time() || cloud.empty()) {
    std::copy(cloud.xyz.begin(), cloud.xyz.end(), out.begin());
    return;
  }
  deskew_into(cloud, T_start_sensor, samples, out.data());
}

PointCloud deskew(const PointCloud& cloud, const SweepMotion& T_start_sensor, int samples) {
  PointCloud out = cloud;
  deskew_in_place(out, T_start_sensor, samples);
  return out;
}

SweepMotion constant_velocity_motion(const Eigen::Isometry3d& T_start_end, double sweep_duration_s) {
  const Eigen::Matrix<double, 6, 1> xi = se3_log(T_start_end);
  const double inv = sweep_duration_s > 0.0 ? 1.0 / sweep_duration_s : 0.0;
  return [xi, inv](double t) { return se3_exp(xi * (t * inv)); };
}

PointCloud deskew(const PointCloud& cloud, const Eigen::Isometry3d& T_start_end, double sweep_duration_s) {
  return deskew(cloud, constant_velocity_motion(T_start_end, sweep_duration_s));
}

}  // namespace wearmap
