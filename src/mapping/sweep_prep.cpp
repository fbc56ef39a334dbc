#include "wearmap/mapping/sweep_prep.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

namespace wearmap {
namespace {
std::vector<size_t>& scratch_indices() {  // per thread, reused sweep after sweep
  thread_local std::vector<size_t> v;
  return v;
}
}  // namespace

PointCloud prepare_sweep(const PointCloud& in, const Eigen::Isometry3d& T_body_sensor,
                         const SweepPrepSettings& s, SweepPrepStats* stats) {
  SweepPrepStats st;
  st.input = in.size();
  // Two passes: the kept points are selected and moved into the body frame, then each attribute
  // is gathered once (one push_back per attribute per point cost more than the geometry).
  PointCloud out;
  std::vector<size_t>& keep = scratch_indices();
  keep.clear();
  out.xyz.resize(in.size());
  const double min2 = s.min_range_m * s.min_range_m, max2 = s.max_range_m * s.max_range_m;
  for (size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector3d& p = in.xyz[i];
    if (!p.allFinite()) { ++st.dropped_nonfinite; continue; }
    const double r2 = p.squaredNorm();
    if (r2 < min2 || r2 > max2) { ++st.dropped_range; continue; }
    const Eigen::Vector3d q = T_body_sensor * p;
    if (s.body_box.contains(q)) { ++st.dropped_body; continue; }
    out.xyz[keep.size()] = q;
    keep.push_back(i);
  }
  out.xyz.resize(keep.size());
  const auto gather = [&keep](const auto& src, auto& dst) {
    if (src.empty()) return;
    dst.resize(keep.size());
    for (size_t j = 0; j < keep.size(); ++j) dst[j] = src[keep[j]];
  };
  gather(in.intensity, out.intensity);
  gather(in.ring, out.ring);
  gather(in.time, out.time);
  st.kept = out.size();
  if (stats) *stats = st;
  return out;
}

}  // namespace wearmap
