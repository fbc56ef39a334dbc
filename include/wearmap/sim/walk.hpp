#pragma once
// The true, continuous trajectory T_world_body(t) of a person walking the site's route.
//
// The route (a closed loop of waypoints) is walked at constant speed; that polyline position is
// smoothed by a Gaussian in time (sigma turn_smoothing_s), which makes the path infinitely
// differentiable: a 90 deg corner becomes a turn of about 2.8 sigma (0.7 s at the default), the
// person slows a little in it and cuts the corner by ~0.15 m. The heading follows the smoothed
// walking direction. The gait adds a vertical bob at the step frequency and roll/pitch/yaw sway.
// Durations longer than one round loop the route (it is closed); shorter ones stop part-way.
#include <Eigen/Geometry>
#include <vector>

namespace wearmap::sim {

struct WalkConfig {
  double speed_mps = 1.2;
  double turn_smoothing_s = 0.25;   // Gaussian sigma of the path in time (s)
  double body_height_m = 1.35;      // body origin above the floor (the backpack frame)
  double step_frequency_hz = 1.9;   // steps per second (a stride is two steps)
  double bob_amplitude_m = 0.012;   // vertical bob amplitude (2.4 cm peak to peak)
  double sway_roll_deg = 1.5;       // lateral sway at the stride frequency
  double sway_pitch_deg = 1.0;      // forward nod at the step frequency
  double sway_yaw_deg = 1.5;        // shoulder turn at the stride frequency
  double gait_phase_rad = 0.0;
};

class Walk {
 public:
  // route: closed loop (x, y) in metres, walked from route[0] towards route[1] from t = 0.
  Walk(std::vector<Eigen::Vector2d> route, double floor_z, const WalkConfig& config);

  Eigen::Isometry3d T_world_body(double t) const;
  // The smoothed horizontal position and velocity (m, m/s) at t.
  void smoothed_xy(double t, Eigen::Vector2d& p, Eigen::Vector2d& v) const;
  // Heading of the walking direction (rad, from +x towards +y), without the gait's yaw sway.
  double heading(double t) const;

  double route_length_m() const { return length_; }
  double loop_duration_s() const { return length_ / config_.speed_mps; }
  const WalkConfig& config() const { return config_; }

 private:
  std::vector<Eigen::Vector2d> route_;
  std::vector<double> cumulative_;  // arc length at each waypoint; back() = length_
  double length_ = 0.0;
  double floor_z_ = 0.0;
  WalkConfig config_;
};

}  // namespace wearmap::sim
