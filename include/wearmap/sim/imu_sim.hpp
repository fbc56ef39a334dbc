#pragma once
// The IMU model: an orientation sensor (AHRS) plus gyro and accelerometer, rigidly mounted at
// T_body_imu. Orientation is the IMU frame in the ground frame (= the world frame, z up), with
// white noise on roll, pitch and heading and an optional linear heading drift.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "wearmap/io/dataset.hpp"
#include "wearmap/sim/walk.hpp"

namespace wearmap::sim {

inline constexpr double kGravity_m_s2 = 9.80665;

struct ImuSimConfig {
  double rate_hz = 200.0;
  double orientation_sigma_deg = 0.2;     // white noise on roll, pitch and heading
  double heading_drift_deg_per_min = 0.0; // heading error growing linearly from t_begin
  double gyro_sigma_rad_s = 0.002;        // white noise per axis
  double accel_sigma_m_s2 = 0.02;         // white noise per axis
};

// Samples at t_begin + i / rate_hz for t <= t_end. Gyro: angular velocity of the IMU frame in
// the IMU frame; accel: specific force R_world_imu^T (a_world + g z) in the IMU frame (at rest it
// reads +9.81 m/s^2 up). Derivatives of the walk by central differences (its path is smooth).
std::vector<ImuSample> simulate_imu(const Walk& walk, const Eigen::Isometry3d& T_body_imu,
                                    const ImuSimConfig& config, double t_begin, double t_end, uint64_t seed);

}  // namespace wearmap::sim
