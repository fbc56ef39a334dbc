#include "wearmap/preprocess/deskew.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "wearmap/core/pose.hpp"

namespace wearmap {
namespace {
// std::lround without the libm call (it was ~2% of a whole run: once per point of every deskew):
// round half away from zero, exactly, for |x| < 2^62; x - trunc(x) is exact in double.
inline long round_half_away(double x) {
  if (!(std::abs(x) < 4e18)) return std::lround(x);  // NaN and huge values: the library's answer
  const long i = static_cast<long>(x);
  const double d = x - static_cast<double>(i);
  return i + (d >= 0.5) - (d <= -0.5);
}
}  // namespace

void deskew_in_place(PointCloud& cloud, const SweepMotion& T_start_sensor, int samples) {
  if (!cloud.has_time() || cloud.empty()) return;
  const auto [lo_it, hi_it] = std::minmax_element(cloud.time.begin(), cloud.time.end());
  const double t0 = *lo_it, t1 = *hi_it;
  const int n = std::max(2, samples);
  const double step = (t1 - t0) / (n - 1);
  std::vector<Eigen::Matrix3d> R(n);
  std::vector<Eigen::Vector3d> p(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d T = T_start_sensor(t0 + step * i);
    R[i] = T.linear();
    p[i] = T.translation();
  }
  const double inv_step = step > 0.0 ? 1.0 / step : 0.0;
  for (size_t k = 0; k < cloud.size(); ++k) {
    const int i = std::clamp(static_cast<int>(round_half_away((cloud.time[k] - t0) * inv_step)), 0, n - 1);
    cloud.xyz[k] = R[i] * cloud.xyz[k] + p[i];
  }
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
