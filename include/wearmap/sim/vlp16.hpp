#pragma once
// The Velodyne VLP-16 sensor model (the paper's Tables 2-3; VLP-16 user manual, firing timing).
//
// 16 lasers fire one after another every 2.304 us, then the sensor idles until the 55.296 us firing
// cycle ends (two cycles make a data block). The head turns clockwise (seen from above) at
// rate_hz, so the azimuth step between cycles is rate * 360 deg * 55.296 us (0.2 deg at 10 Hz).
// Every return is measured from the sensor pose at its own firing time: the sweep is skewed by the
// wearer's motion exactly like a real one. Points are in the sensor frame at their firing time,
// with `time` since the sweep start and `ring` = elevation rank (0 = -15 deg), as the ROS driver.
// Sweep k holds the firing cycles that start in [k / rate, (k + 1) / rate) on one global clock.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

#include "wearmap/core/point_cloud.hpp"
#include "wearmap/sim/raycast.hpp"
#include "wearmap/sim/walk.hpp"

namespace wearmap::sim {

namespace vlp16 {
inline constexpr int kLasers = 16;
inline constexpr double kFiring_s = 2.304e-6;  // between two lasers of a cycle
inline constexpr double kCycle_s = 55.296e-6;  // one firing cycle (16 firings + idle)
// Elevation of a laser id (firing order): -15, 1, -13, 3, ..., -1, 15 deg.
inline double elevation_deg(int laser) { return laser % 2 == 0 ? -15.0 + laser : laser; }
// ring = elevation rank, 0 = lowest.
inline int ring(int laser) { return laser % 2 == 0 ? laser / 2 : 8 + laser / 2; }
}  // namespace vlp16

struct LidarSimConfig {
  double rate_hz = 10.0;        // 5, 10 or 20
  double min_range_m = 0.4;
  double max_range_m = 100.0;
  double range_sigma_m = 0.015;  // Gaussian range noise: the datasheet's +-3 cm is ~2 sigma
  double dropout = 0.02;         // probability that a return is lost
  double azimuth_offset_deg = 0.0;  // azimuth of the head at t = 0
};

// The wearer as the sensors see him: a vertical cylinder around the body origin, from the floor to
// head_top_m above the body origin. Rays that hit it return from the body (a real backpack sees its
// wearer); mapping has to crop them (all lie within radius_m of the body's vertical axis).
struct BodyModel {
  bool enabled = true;
  double radius_m = 0.25;
  double head_top_m = 0.35;
  double floor_z = 0.0;
  double reflectivity = 0.3;
};

// Firing cycles of sweep k: [first, end). Sweep k starts at first * kCycle_s.
void sweep_cycles(uint64_t k, double rate_hz, uint64_t& first, uint64_t& end);
inline double sweep_start_time(uint64_t k, double rate_hz) {
  uint64_t a, b;
  sweep_cycles(k, rate_hz, a, b);
  return static_cast<double>(a) * vlp16::kCycle_s;
}

// Simulates sweep k of a VLP-16 mounted at T_body_lidar on the walking body. Noise is drawn from
// an engine seeded by (seed, stream, k) only, so sweeps can be generated in any order.
// With stride > 1 only every stride-th firing cycle is simulated (coarser azimuth, for tests).
PointCloud simulate_sweep(const RayCaster& caster, const std::vector<SiteBox>& boxes, const Walk& walk,
                          const Eigen::Isometry3d& T_body_lidar, const LidarSimConfig& config,
                          const BodyModel& body, uint64_t k, uint64_t seed, uint64_t stream, int stride = 1);

// Sensor-frame unit direction of a firing at azimuth az (rad, clockwise from +x) and elevation el.
inline Eigen::Vector3d vlp16_direction(double az, double el) {
  return {std::cos(el) * std::cos(az), -std::cos(el) * std::sin(az), std::sin(el)};
}

}  // namespace wearmap::sim
