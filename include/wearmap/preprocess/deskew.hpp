#pragma once
// Motion correction of one sweep (issue 6). A spinning LiDAR takes ~0.1 s per sweep; a walking
// wearer moves ~0.15 m and may turn tens of degrees in that time, so each point is moved into the
// sensor frame at the sweep's first point: p_start = T_start_sensor(time_i) * p_i.
#include <Eigen/Geometry>
#include <functional>
#include <vector>

#include "wearmap/core/point_cloud.hpp"

namespace wearmap {

// Pose of the sensor at t seconds after the sweep's first point, in the frame at t = 0.
using SweepMotion = std::function<Eigen::Isometry3d(double t_s)>;

// The motion is sampled at `samples` instants spread over the sweep's time span and each point takes
// the nearest sample (for a 0.1 s sweep and 1024 samples: <= 0.05 ms, i.e. 0.08 mm at 1.5 m/s and
// 0.9 mm at 10 m range turning 100 deg/s). Needs cloud.time; without times the cloud is unchanged.
PointCloud deskew(const PointCloud& cloud, const SweepMotion& T_start_sensor, int samples = 1024);
void deskew_in_place(PointCloud& cloud, const SweepMotion& T_start_sensor, int samples = 1024);
// The deskewed positions only, into `out` (resized; its memory reused): bit for bit the xyz of
// deskew(cloud, T_start_sensor, samples), without copying the attributes.
void deskew_positions(const PointCloud& cloud, const SweepMotion& T_start_sensor, std::vector<Eigen::Vector3d>& out,
                      int samples = 1024);

// Constant velocity: the sensor moves by T_start_end over sweep_duration_s; the pose at t is
// exp(t / duration * log(T_start_end)) (screw interpolation).
PointCloud deskew(const PointCloud& cloud, const Eigen::Isometry3d& T_start_end, double sweep_duration_s);

// Constant-velocity motion as a SweepMotion (same interpolation as above, any t).
SweepMotion constant_velocity_motion(const Eigen::Isometry3d& T_start_end, double sweep_duration_s);

}  // namespace wearmap
