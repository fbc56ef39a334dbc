#include "wearmap/mapping/odometry.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <exception>
#include <limits>
#include <optional>
#include <thread>

#include "wearmap/core/pose.hpp"
#include "wearmap/mapping/health.hpp"
#include "wearmap/mapping/local_map.hpp"
#include "wearmap/preprocess/deskew.hpp"
#include "wearmap/preprocess/filters.hpp"

namespace wearmap {

struct Odometry::Impl {
  OdometrySetup setup;
  std::optional<LocalMap> map_storage;  // optional: rebuilt once, at the second sweep
  LocalMap& map;
  bool started = false;
  // The first sweep (body frame, raw) until the second one tells the motion to deskew it with.
  std::optional<PointCloud> first_body;
  double first_t = 0.0, first_t_sweep = 0.0;
  double t_prev = 0.0, dt_last = 0.0;
  Eigen::Isometry3d T_prev = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d V_last = Eigen::Isometry3d::Identity();  // T_prev-1_prev (last sweep-to-sweep motion)
  Eigen::Matrix3d R_world_ground = Eigen::Matrix3d::Identity();

  std::deque<double> recent_scores;  // score per point of the last accepted sweeps

  explicit Impl(const OdometrySetup& s) : setup(s), map_storage(std::in_place, s.config), map(*map_storage) {}

  // The first sweep anchored the map without deskewing (no motion known yet): smeared by the walk
  // over its 0.1 s (12 cm at 1.2 m/s), which put every later pose ~3 cm off along the first
  // direction of travel. Once the second sweep is registered, the map is rebuilt from the first
  // sweep deskewed with that motion and the second sweep is registered again to it.
  void redeskew_first(OdometryFrame& f, const PointCloud& body, double t, double t_sweep, double dt,
                      const RotationPrior& prior, std::vector<Eigen::Vector3d>& deskewed) {
    const Eigen::Isometry3d motion = T_prev.inverse() * f.reg.T_target_source;
    std::vector<Eigen::Vector3d> scratch;
    const std::vector<Eigen::Vector3d> first = prepare(*first_body, first_t, first_t_sweep, motion, dt, scratch);
    map_storage.emplace(setup.config);
    map.add(first, T_prev);
    f.points_body = prepare(body, t, t_sweep, motion, dt, deskewed);
    f.reg = map.align(f.points_body, f.reg.T_target_source, prior, false);
  }

  // Median of recent_scores (what a healthy sweep scores here); 0 when unknown.
  double score_reference() const {
    if (recent_scores.empty()) return 0.0;
    std::vector<double> v(recent_scores.begin(), recent_scores.end());
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  }
  void remember_score(double score) {
    constexpr size_t kRecent = 10;
    recent_scores.push_back(score);
    if (recent_scores.size() > kRecent) recent_scores.pop_front();
  }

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
    // track->delta(t_ref, t) = (q(t_ref)^-1 q(t)).toRotationMatrix(): the same product with q(t_ref)
    // looked up once per sweep instead of once per sample (bit for bit the same rotation).
    const Eigen::Quaterniond q_ref_inv =
        track ? track->q_ground_body(t_ref).conjugate() : Eigen::Quaterniond::Identity();
    return [xi, track, q_ref_inv, t_ref, offset](double tau) {
      Eigen::Isometry3d T = se3_exp(xi * (tau + offset));
      if (track) T.linear() = (q_ref_inv * track->q_ground_body(t_ref + tau + offset)).toRotationMatrix();
      return T;
    };
  }

  bool deskews(const PointCloud& body) const { return setup.use_deskew && body.has_time(); }

  // The registered sweep: deskewed (positions only, into `deskewed`; left empty when not
  // deskewing: the body's own positions are used) and downsampled. Only the positions: the
  // attributes of the full sweep go to the back end untouched (moved, not copied).
  std::vector<Eigen::Vector3d> prepare(const PointCloud& body, double t, double t_sweep, const Eigen::Isometry3d& motion,
                                       double dt, std::vector<Eigen::Vector3d>& deskewed) const {
    std::vector<Eigen::Vector3d> points;
    if (deskews(body)) {
      deskew_positions(body, sweep_motion(t, t_sweep, motion, dt), deskewed);
      voxel_downsample_xyz(deskewed, setup.config.reg_voxel_m, points);
    } else {
      deskewed.clear();
      voxel_downsample_xyz(body.xyz, setup.config.reg_voxel_m, points);
    }
    return points;
  }

  struct RetryResult {
    bool accepted = false;
    RegistrationResult fine;
    std::vector<std::string> flags;
    std::vector<Eigen::Vector3d> points_body;  // deskewed with the retry's motion
    std::vector<Eigen::Vector3d> deskewed;     // full resolution, positions (empty: not deskewed)
  };

  // The retry of a suspicious sweep: coarse alignments from several starts, the best (lowest cost)
  // refined at the fine resolution. The starts are the motion-model guess, no motion since the last
  // sweep, and the guess turned about the body's vertical by +-kTurnStepDeg and twice that: the
  // constant-velocity model cannot foresee a sudden turn, and without the IMU a wearer turning
  // 90 deg in 0.3 s is ~30 deg off the guess, outside NDT's basin even at the coarse resolution.
  // Each start's sweep is deskewed with the motion that start implies (a sweep taken in such a turn
  // is smeared by the turn itself), the refined one with the motion of the best coarse result.
  // Accepted when healthy, when it lands where the first attempt did (two resolutions, two starts),
  // or when its only complaint is the jump from the guess.
  RetryResult retry(const OdometryFrame& f, const std::vector<Eigen::Vector3d>& f_deskewed, const PointCloud& body,
                    double t, double t_sweep, double dt, const RotationPrior& prior,
                    const std::optional<Eigen::Matrix3d>& R_imu) const {
    constexpr double kTurnStepDeg = 25.0;
    std::vector<Eigen::Isometry3d> starts = {f.T_guess, T_prev};
    for (double k : {1.0, -1.0, 2.0, -2.0}) {
      Eigen::Isometry3d T = f.T_guess;
      T.linear() = T.linear() * Eigen::AngleAxisd(k * kTurnStepDeg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).matrix();
      starts.push_back(T);
    }
    const bool redeskew = deskews(body);
    std::vector<RegistrationResult> coarse(starts.size());
    // The starts are independent (each alignment is deterministic and serial): with retry_threads
    // >= 2 the odd ones run on a second thread, the same results (a retry is ~6 coarse alignments,
    // ~245 ms without the IMU, while the other stages wait for its sweep).
    const auto run_starts = [&](size_t first, size_t step) {
      std::vector<Eigen::Vector3d> scratch;
      for (size_t i = first; i < starts.size(); i += step) {
        const std::vector<Eigen::Vector3d> pts =
            i > 0 && redeskew ? prepare(body, t, t_sweep, T_prev.inverse() * starts[i], dt, scratch) : f.points_body;
        coarse[i] = map.align(pts, starts[i], prior, true);
      }
    };
    if (setup.retry_threads >= 2) {
      std::exception_ptr error;
      std::thread odd([&] {
        try {
          run_starts(1, 2);
        } catch (...) {
          error = std::current_exception();
        }
      });
      run_starts(0, 2);
      odd.join();
      if (error) std::rethrow_exception(error);
    } else {
      run_starts(0, 1);
    }
    size_t best = 0;
    for (size_t i = 0; i < starts.size(); ++i)
      if (coarse[i].num_correspondences > 0 && coarse[i].score < coarse[best].score) best = i;
    RetryResult out;
    if (redeskew) {
      out.points_body = prepare(body, t, t_sweep, T_prev.inverse() * coarse[best].T_target_source, dt, out.deskewed);
    } else {
      out.points_body = f.points_body;
      out.deskewed = f_deskewed;
    }
    out.fine = map.align(out.points_body, coarse[best].T_target_source, prior, false);
    const Eigen::Isometry3d& T = out.fine.T_target_source;
    HealthInput h{&out.fine, f.T_guess, T, T_prev, R_imu, score_reference()};
    out.flags = judge_registration(h, setup.config);
    auto near = [&T](const Eigen::Isometry3d& A, double m, double deg) { return poses_within(A, T, m, deg); };
    // Two resolutions from two starting points (the first attempt) agreeing: accepted as before.
    const bool agrees_with_first = out.fine.converged && near(f.reg.T_target_source, 0.03, 0.5);
    // The fine step may stop at the iteration cap oscillating around an NDT kink: it has settled
    // when it stayed within 5 cm / 0.5 deg of the converged coarse result it started from.
    const bool settled = out.fine.converged || (coarse[best].converged && near(coarse[best].T_target_source, 0.05, 0.5));
    // A jump from the guess alone does not reject a retry that matches the map as well as recent
    // sweeps do (score, fitness, conditioning, IMU): then the guess was the poor one, not the sweep.
    auto only_jump = [&](const std::vector<std::string>& flags, bool ok_unconverged) {
      std::vector<std::string> rest;
      for (const auto& flag : flags)
        if (flag != "jump" && !(flag == "not_converged" && ok_unconverged)) rest.push_back(flag);
      return !needs_retry(rest);
    };
    out.accepted = !needs_retry(out.flags) || agrees_with_first || (settled && only_jump(out.flags, true));
    // The first attempt, when its only complaint was the jump and it scores better, is kept.
    if (only_jump(f.flags, false) && f.reg.score_per_point < out.fine.score_per_point) {
      out.accepted = true;
      out.fine = f.reg;
      out.flags = f.flags;
      out.points_body = f.points_body;
      out.deskewed = f_deskewed;
    }
    return out;
  }

  RotationPrior rotation_prior(double t) const {
    RotationPrior p;
    if (!prior()) return p;
    p.enabled = true;
    p.R_target_source = R_world_ground * setup.imu->q_ground_body(t).toRotationMatrix();
    p.roll_pitch_stddev_rad = setup.imu_roll_pitch_stddev_rad;
    p.yaw_stddev_rad = setup.config.imu_heading_prior ? setup.imu_heading_stddev_rad
                                                      : std::numeric_limits<double>::infinity();
    return p;
  }
};

Odometry::Odometry(const OdometrySetup& setup) : impl_(std::make_unique<Impl>(setup)) {}
Odometry::~Odometry() = default;
size_t Odometry::map_voxels() const { return impl_->map.size(); }
size_t Odometry::map_memory_bytes() const { return impl_->map.memory_bytes(); }

OdometryFrame Odometry::process(double t, double t_sweep, PointCloud body) {
  Impl& m = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  OdometryFrame f;
  std::vector<Eigen::Vector3d> deskewed;  // the accepted attempt's deskewed positions
  // The body cloud with the deskewed positions becomes the frame's deskewed_body (no copy).
  const auto finish = [&] {
    if (!deskewed.empty()) body.xyz = std::move(deskewed);
    f.deskewed_body = std::move(body);
    f.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  if (!m.started) {
    // The first sweep defines the map frame; the IMU's heading is tied to it (world <- ground).
    f.first = true;
    f.T_world_body = f.T_guess = m.setup.T_world_body0;
    if (m.imu())
      m.R_world_ground = f.T_world_body.linear() * m.setup.imu->q_ground_body(t).toRotationMatrix().transpose();
    f.points_body = m.prepare(body, t, t_sweep, Eigen::Isometry3d::Identity(), 0.0, deskewed);
    m.map.add(f.points_body, f.T_world_body);
    if (m.setup.use_deskew && body.has_time() && m.setup.config.mode == "scan-to-map") {
      m.first_body = body;
      m.first_t = t;
      m.first_t_sweep = t_sweep;
    }
    m.started = true;
    m.T_prev = f.T_world_body;
    m.t_prev = t;
    finish();
    return f;
  }
  const double dt = t - m.t_prev;
  Eigen::Isometry3d motion = m.predicted_motion(dt);
  std::optional<Eigen::Matrix3d> R_imu;
  if (m.imu()) R_imu = m.setup.imu->delta(m.t_prev, t);
  if (m.prealign()) motion.linear() = *R_imu;
  f.T_guess = m.T_prev * motion;
  const RotationPrior prior = m.rotation_prior(t);

  f.points_body = m.prepare(body, t, t_sweep, motion, dt, deskewed);
  f.reg = m.map.align(f.points_body, f.T_guess, prior, false);
  // Re-deskew with the registered sweep-to-sweep motion and re-register: deskew_iterations passes
  // always, and up to two in all while the registered rotation is not the one the sweep was deskewed
  // with (deskew_redo_deg; without the IMU the constant-velocity guess misses a turn by degrees).
  // Without the IMU: ATE 4.65 -> 2.21 cm (65 s walk), 7.64 -> 2.43 cm without initial_pose; with
  // the IMU it fired on 0-1 of 650 sweeps (BENCHMARK.md, session 12).
  const int forced = m.setup.config.deskew_iterations;
  const double redo_deg = m.setup.config.deskew_redo_deg;
  for (int it = 0; it < std::max(forced, 2) && m.deskews(body); ++it) {
    const Eigen::Isometry3d motion_est = m.T_prev.inverse() * f.reg.T_target_source;
    if (it >= forced && !(redo_deg > 0.0 && rotation_error_deg(motion_est, motion) >= redo_deg)) break;
    motion = motion_est;  // the motion the sweep is deskewed with
    f.points_body = m.prepare(body, t, t_sweep, motion, dt, deskewed);
    f.reg = m.map.align(f.points_body, f.reg.T_target_source, prior, false);
  }
  if (m.first_body) {
    m.redeskew_first(f, body, t, t_sweep, dt, prior, deskewed);
    m.first_body.reset();
  }
  HealthInput h{&f.reg, f.T_guess, f.reg.T_target_source, m.T_prev, R_imu, m.score_reference()};
  f.flags = judge_registration(h, m.setup.config);
  f.T_world_body = f.reg.T_target_source;
  if (needs_retry(f.flags)) {
    Impl::RetryResult retry = m.retry(f, deskewed, body, t, t_sweep, dt, prior, R_imu);
    if (retry.accepted) {
      f.reg = retry.fine;
      f.points_body = std::move(retry.points_body);
      deskewed = std::move(retry.deskewed);
      f.T_world_body = retry.fine.T_target_source;
      f.flags = retry.flags;
      f.flags.push_back("recovered");
    } else {
      f.T_world_body = f.T_guess;  // IMU + motion model; not added to the map
      f.added_to_map = false;
      f.flags.push_back("fallback");
    }
  }
  // Scan-to-scan: the next target is this sweep even after a fallback (placed at the guess), or the
  // target would age and every later sweep fail too.
  if (f.added_to_map || m.setup.config.mode == "scan-to-scan") m.map.add(f.points_body, f.T_world_body);
  if (f.added_to_map) m.remember_score(f.reg.score_per_point);
  m.V_last = m.T_prev.inverse() * f.T_world_body;
  m.dt_last = dt;
  m.T_prev = f.T_world_body;
  m.t_prev = t;
  finish();
  return f;
}

}  // namespace wearmap
