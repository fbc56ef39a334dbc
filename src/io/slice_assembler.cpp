#include "slice_assembler.hpp"

#include <algorithm>
#include <cmath>

namespace wearmap::detail {

namespace {
double wrap_deg(double d) {  // into (-180, 180]
  d = std::fmod(d, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}
}  // namespace

bool slice_azimuth_deg(const PointCloud& slice, double& deg) {
  double sx = 0.0, sy = 0.0;
  size_t n = 0;
  // At most ~64 of the points: the direction needs no more (a slice holds a few hundred).
  const size_t step = std::max<size_t>(1, slice.size() / 64);
  for (size_t i = 0; i < slice.size(); i += step) {
    const Eigen::Vector3d& p = slice.xyz[i];
    const double r = std::sqrt(p.x() * p.x() + p.y() * p.y());
    if (!(r > 0.0)) continue;
    sx += p.x() / r, sy += p.y() / r, ++n;
  }
  // Unit vectors of a slice a few degrees wide sum to ~n; of a whole rotation, to ~0.
  if (n == 0 || std::hypot(sx, sy) < 0.5 * static_cast<double>(n)) return false;
  deg = std::atan2(sy, sx) * (180.0 / M_PI);
  return true;
}

bool SliceAssembler::add(PointCloud&& slice, double t0, const std::string& source, Sweep& out) {
  double deg = 0.0;
  if (slice.empty() || !slice_azimuth_deg(slice, deg)) return false;
  bool closed = false;
  if (have_prev_) {
    covered_deg_ += std::abs(wrap_deg(deg - prev_deg_));
    const double a = wrap_deg(prev_deg_ - split_deg_), b = wrap_deg(deg - split_deg_);
    // Passing the split azimuth, not its opposite (a and b then differ by ~360), and not twice
    // within half a turn (the mean azimuth of a sparse slice jitters).
    if ((a < 0.0) != (b < 0.0) && std::abs(a - b) < 180.0 && covered_deg_ > 180.0) {
      if (started_ && !pending_.empty()) {
        const double tmin = pending_.time.empty() ? 0.0 : *std::min_element(pending_.time.begin(), pending_.time.end());
        for (double& t : pending_.time) t -= tmin;
        out.index = sweeps_++;
        out.t = base_t_ + tmin;
        out.cloud = std::move(pending_);
        out.source = pending_source_;
        slices_in_sweeps_ += pending_slices_;
        last_size_ = out.cloud.size();
        closed = true;
      }
      started_ = true;
      pending_ = PointCloud{};
      pending_slices_ = 0;
      covered_deg_ = 0.0;
    }
  }
  prev_deg_ = deg;
  have_prev_ = true;
  if (pending_.empty()) base_t_ = t0, pending_source_ = source;
  // The points' times from base_t_ (those of the slice are from t0, or absent: all at t0).
  if (slice.time.empty()) slice.time.assign(slice.size(), 0.0);
  const double shift = t0 - base_t_;
  if (shift != 0.0)
    for (double& t : slice.time) t += shift;
  if (pending_.empty()) {
    pending_ = std::move(slice);
    pending_.reserve(last_size_ + last_size_ / 8);  // about the previous sweep's points, in one allocation
  } else {
    pending_.append(slice);
  }
  ++pending_slices_;
  return closed;
}

}  // namespace wearmap::detail
