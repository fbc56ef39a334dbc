#pragma once
// Per-sweep preparation: sensor frame -> body frame, minus the wearer's own body (a box around the
// body origin) and points outside [min_range_m, max_range_m] from the sensor.
#include <Eigen/Geometry>

#include "wearmap/core/point_cloud.hpp"

namespace wearmap {

struct SweepPrepSettings {
  double min_range_m = 1.0;
  double max_range_m = 120.0;
  Eigen::AlignedBox3d body_box{Eigen::Vector3d(-0.5, -0.6, -2.0), Eigen::Vector3d(0.5, 0.4, 0.3)};  // body frame
};

struct SweepPrepStats {
  size_t input = 0, kept = 0, dropped_range = 0, dropped_body = 0, dropped_nonfinite = 0;
};

// Keeps xyz (now body frame), intensity, ring and time; extra fields are not carried.
PointCloud prepare_sweep(const PointCloud& sensor_cloud, const Eigen::Isometry3d& T_body_sensor,
                         const SweepPrepSettings& settings, SweepPrepStats* stats = nullptr);

}  // namespace wearmap
