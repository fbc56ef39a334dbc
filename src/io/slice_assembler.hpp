#pragma once
// Internal: whole rotations from the slices of a spinning LiDAR. Some ROS drivers publish one
// PointCloud2 per UDP packet (Cartographer's 3D backpack bags: ~1,500 messages a second per VLP-16,
// a few degrees of azimuth each); registration needs the whole rotation.
#include <cstddef>
#include <string>

#include "wearmap/io/recording.hpp"

namespace wearmap::detail {

class SliceAssembler {
 public:
  // A sweep ends where the slices' azimuth (atan2(y, x) in the sensor frame, degrees) passes
  // split_azimuth_deg. The slices before the first such crossing and after the last are partial
  // rotations and are dropped, as a pcap's are.
  explicit SliceAssembler(double split_azimuth_deg) : split_deg_(split_azimuth_deg) {}

  // Adds one slice whose point i was measured at t0 + slice.time[i] (slice.time empty: all at t0),
  // absolute seconds. Returns true when the slice closed a sweep, then in `out` (index, t = its
  // first point's time, cloud.time from t); the slice itself begins the next sweep.
  bool add(PointCloud&& slice, double t0, const std::string& source, Sweep& out);

  size_t slices_in_sweeps() const { return slices_in_sweeps_; }  // the slices of the returned sweeps

 private:
  double split_deg_;
  bool have_prev_ = false, started_ = false;
  double prev_deg_ = 0.0;
  double covered_deg_ = 360.0;  // since the last crossing (none yet: the first counts)
  PointCloud pending_;
  double base_t_ = 0.0;  // pending_.time is from base_t_
  size_t pending_slices_ = 0, sweeps_ = 0, slices_in_sweeps_ = 0, last_size_ = 0;
  std::string pending_source_;
};

// The mean azimuth (degrees, atan2(y, x)) of a slice's points; false when it has none or they
// surround the sensor (no mean direction).
bool slice_azimuth_deg(const PointCloud& slice, double& deg);

}  // namespace wearmap::detail
