#include "wearmap/mapping/odometry.hpp"

#include <chrono>
#include <cmath>

#include "wearmap/core/pose.hpp"
#include "wearmap/mapping/health.hpp"
#include "wearmap/mapping/local_map.hpp"
#include "wearmap/preprocess/deskew.hpp"
#include "wearmap/preprocess/filters.hpp"

namespace wearmap {

struct Odometry::Impl {
  OdometrySetup setup;
  LocalMap map;
  bool started = false;
  double t_prev = 0.0, dt_last = 0.0;
  Eigen::Isometry3d T_prev = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d V_last = Eigen::Isometry3d::Identity();  // T_prev-1_prev (last sweep-to-sweep motion)
  Eigen::Matrix3d R_world_ground = Eigen::Matrix3d::Identity();

  explicit Impl(const OdometrySetup& s) : setup(s), map(s.config) {}

  bool imu() const { return setup.use_imu && setup.imu && !setup.imu->empty(); }
  bool prealign() const { return imu() && setup.config.imu_mode != "prior"; }
  bool prior() const { return imu() && setup.config.imu_mode != "prealign"; }

  // Constant-velocity motion over dt, scaled from the last sweep-to-sweep motion.
  Eigen::Isometry3d predicted_motion(double dt) const {
    if (dt_last <= 0.0) return Eigen::Isometry3d::Identity();
    return se3_exp(se3_log(V_last) * (dt / dt_last));
  }

  // Motion within the sweep, as T_ref_body(tau) for a point tau seconds after the sweep's first
  // point (t_sweep), the reference being the sweep's middle t_ref: translation (and rotation without
  // IMU) from the velocity of `motion` over dt; rotation from the IMU orientation track when
  // available. Deskewing to the middle, not the start, matters: a velocity error then distorts the
  // sweep symmetrically instead of shifting it, so it does not feed back into the next velocity
  // (with the start as reference the estimate oscillates and diverges on a walk).
  SweepMotion sweep_motion(double t_ref, double t_sweep, const Eigen::Isometry3d& motion, double dt) const {
    const Eigen::Matrix<double, 6, 1> xi = dt > 0.0 ? Eigen::Matrix<double, 6, 1>(se3_log(motion) / dt)
                                                    : Eigen::Matrix<double, 6, 1>::Zero();
    const ImuTrack* track = imu() ? setup.imu : nullptr;
    const double offset = t_sweep - t_ref;
    return [xi, track, t_ref, offset](double tau) {
      Eigen::Isometry3d T = se3_exp(xi * (tau + offset));
      if (track) T.linear() = track->delta(t_ref, t_ref + tau + offset);
      return T;
    };
  }

  std::vector<Eigen::Vector3d> prepare(const PointCloud& body, double t, double t_sweep,
                                       const Eigen::Isometry3d& motion, double dt, PointCloud* deskewed) const {
    *deskewed = setup.use_deskew && body.has_time() ? deskew(body, sweep_motion(t, t_sweep, motion, dt)) : body;
    return voxel_downsample(*deskewed, setup.config.reg_voxel_m, setup.config.num_threads).xyz;
  }

  RotationPrior rotation_prior(double t) const {
    RotationPrior p;
    if (!prior()) return p;
    p.enabled = true;
    p.R_target_source = R_world_ground * setup.imu->q_ground_body(t).toRotationMatrix();
    p.roll_pitch_stddev_rad = setup.imu_roll_pitch_stddev_rad;
    p.yaw_stddev_rad = setup.imu_heading_stddev_rad;
    return p;
  }
};

Odometry::Odometry(const OdometrySetup& setup) : impl_(std::make_unique<Impl>(setup)) {}
Odometry::~Odometry() = default;
size_t Odometry::map_voxels() const { return impl_->map.size(); }
size_t Odometry::map_memory_bytes() const { return impl_->map.memory_bytes(); }

OdometryFrame Odometry::process(double t, double t_sweep, const PointCloud& body) {
  Impl& m = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  OdometryFrame f;
  if (!m.started) {
    // The first sweep defines the map frame; the IMU's heading is tied to it (world <- ground).
    f.first = true;
    f.T_world_body = f.T_guess = m.setup.T_world_body0;
    if (m.imu())
      m.R_world_ground = f.T_world_body.linear() * m.setup.imu->q_ground_body(t).toRotationMatrix().transpose();
    f.points_body = m.prepare(body, t, t_sweep, Eigen::Isometry3d::Identity(), 0.0, &f.deskewed_body);
    m.map.add(f.points_body, f.T_world_body);
    m.started = true;
    m.T_prev = f.T_world_body;
    m.t_prev = t;
    f.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return f;
  }
  const double dt = t - m.t_prev;
  Eigen::Isometry3d motion = m.predicted_motion(dt);
  std::optional<Eigen::Matrix3d> R_imu;
  if (m.imu()) R_imu = m.setup.imu->delta(m.t_prev, t);
  if (m.prealign()) motion.linear() = *R_imu;
  f.T_guess = m.T_prev * motion;
  const RotationPrior prior = m.rotation_prior(t);

  f.points_body = m.prepare(body, t, t_sweep, motion, dt, &f.deskewed_body);
  f.reg = m.map.align(f.points_body, f.T_guess, prior, false);
  // Optional re-deskew with the registered sweep-to-sweep motion, then re-register once more.
  for (int it = 0; it < m.setup.config.deskew_iterations && m.setup.use_deskew; ++it) {
    const Eigen::Isometry3d motion_est = m.T_prev.inverse() * f.reg.T_target_source;
    f.points_body = m.prepare(body, t, t_sweep, motion_est, dt, &f.deskewed_body);
    f.reg = m.map.align(f.points_body, f.reg.T_target_source, prior, false);
  }
  HealthInput h{&f.reg, f.T_guess, f.reg.T_target_source, m.T_prev, R_imu};
  f.flags = judge_registration(h, m.setup.config);
  f.T_world_body = f.reg.T_target_source;
  if (needs_retry(f.flags)) {
    // Retry from the motion-model guess at the coarse resolution, then refine at the fine one.
    RegistrationResult coarse = m.map.align(f.points_body, f.T_guess, prior, true);
    RegistrationResult fine = m.map.align(f.points_body, coarse.T_target_source, prior, false);
    HealthInput h2{&fine, f.T_guess, fine.T_target_source, m.T_prev, R_imu};
    std::vector<std::string> flags2 = judge_registration(h2, m.setup.config);
    // Accepted when healthy, or when both attempts (two resolutions, two starting points) land on
    // the same pose: then the guess was the poor one (e.g. a sudden turn without IMU).
    const bool agree = translation_error_m(f.reg.T_target_source, fine.T_target_source) < 0.03 &&
                       rotation_error_deg(f.reg.T_target_source, fine.T_target_source) < 0.5 && fine.converged;
    if (!needs_retry(flags2) || agree) {
      f.reg = fine;
      f.T_world_body = fine.T_target_source;
      flags2.push_back("recovered");
      f.flags = flags2;
    } else {
      f.T_world_body = f.T_guess;  // IMU + motion model; not added to the map
      f.added_to_map = false;
      f.flags.push_back("fallback");
    }
  }
  // Scan-to-scan: the next target is this sweep even after a fallback (placed at the guess), or the
  // target would age and every later sweep fail too.
  if (f.added_to_map || m.setup.config.mode == "scan-to-scan") m.map.add(f.points_body, f.T_world_body);
  m.V_last = m.T_prev.inverse() * f.T_world_body;
  m.dt_last = dt;
  m.T_prev = f.T_world_body;
  m.t_prev = t;
  f.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return f;
}

}  // namespace wearmap
