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
  std::vector<size_t>& keep = scratch_indices();  // bound once (thread_local: __tls_get_addr per access)
  const size_t n = in.size();
  if (keep.size() < n) keep.resize(n);  // grows only: no fill per sweep
  out.xyz.resize(n);
  size_t* kept = keep.data();
  Eigen::Vector3d* dst = out.xyz.data();
  const Eigen::Vector3d* src = in.xyz.data();
  const double min2 = s.min_range_m * s.min_range_m, max2 = s.max_range_m * s.max_range_m;
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = src[i];
    const double r2 = p.squaredNorm();
    const bool out_of_range = !(r2 >= min2 && r2 <= max2);
    // A non-finite coordinate makes r2 NaN or inf: the finiteness test runs only on that branch.
    if (out_of_range || !std::isfinite(r2)) {
      if (!p.allFinite()) { ++st.dropped_nonfinite; continue; }
      if (out_of_range) { ++st.dropped_range; continue; }
    }
    const Eigen::Vector3d q = T_body_sensor * p;
    if (s.body_box.contains(q)) { ++st.dropped_body; continue; }
    dst[k] = q;
    kept[k++] = i;
  }
  out.xyz.resize(k);
  const auto gather = [kept, k](const auto& from, auto& to) {
    if (from.empty()) return;
    to.resize(k);
    for (size_t j = 0; j < k; ++j) to[j] = from[kept[j]];
  };
  gather(in.intensity, out.intensity);
  gather(in.ring, out.ring);
  gather(in.time, out.time);
  st.kept = out.size();
  if (stats) *stats = st;
  return out;
}

}  // namespace wearmap
