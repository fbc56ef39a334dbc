#include "wearmap/mapping/sweep_prep.hpp"

#include <cmath>

namespace wearmap {

PointCloud prepare_sweep(const PointCloud& in, const Eigen::Isometry3d& T_body_sensor,
                         const SweepPrepSettings& s, SweepPrepStats* stats) {
  SweepPrepStats st;
  st.input = in.size();
  PointCloud out;
  out.xyz.reserve(in.size());
  if (in.has_intensity()) out.intensity.reserve(in.size());
  if (in.has_ring()) out.ring.reserve(in.size());
  if (in.has_time()) out.time.reserve(in.size());
  const double min2 = s.min_range_m * s.min_range_m, max2 = s.max_range_m * s.max_range_m;
  for (size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector3d& p = in.xyz[i];
    if (!p.allFinite()) { ++st.dropped_nonfinite; continue; }
    const double r2 = p.squaredNorm();
    if (r2 < min2 || r2 > max2) { ++st.dropped_range; continue; }
    const Eigen::Vector3d q = T_body_sensor * p;
    if (s.body_box.contains(q)) { ++st.dropped_body; continue; }
    out.xyz.push_back(q);
    if (in.has_intensity()) out.intensity.push_back(in.intensity[i]);
    if (in.has_ring()) out.ring.push_back(in.ring[i]);
    if (in.has_time()) out.time.push_back(in.time[i]);
  }
  st.kept = out.size();
  if (stats) *stats = st;
  return out;
}

}  // namespace wearmap
