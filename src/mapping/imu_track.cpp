#include "wearmap/mapping/imu_track.hpp"

#include <algorithm>
#include <cmath>

#include "wearmap/core/pose.hpp"

namespace wearmap {
namespace {

// 3 deg per sample: ~10 sigma of the step between two reports with the simulator's 0.2 deg noise.
constexpr double kMaxStepDisagreementRad = 3.0 * M_PI / 180.0;
// 5 deg per sample (1000 deg/s at 200 Hz): beyond it the mid-point rule is not trusted (the rates
// change within the step: the simulator starts some walks with a near-instant 90 deg turn).
constexpr double kMaxStepRad = 5.0 * M_PI / 180.0;

// Rotation of the IMU over [a.t, b.t] from its rates (IMU frame, mid-point rule): R_a_b.
Eigen::Quaterniond gyro_step(const ImuSample& a, const ImuSample& b) {
  const Eigen::Vector3d w = 0.5 * (a.gyro + b.gyro) * (b.t - a.t);
  return Eigen::Quaterniond(so3_exp(w));
}

// One pass of the complementary filter over [begin, end) in `order` (+1 forward, -1 backward):
// propagate with the gyro, then move a fraction alpha = 1 - exp(-dt / tau) toward the report.
std::vector<Eigen::Quaterniond> filter_pass(const std::vector<ImuSample>& s, const Eigen::Quaterniond& start,
                                            bool forward, double tau_s) {
  const size_t n = s.size();
  std::vector<Eigen::Quaterniond> q(n);
  const size_t first = forward ? 0 : n - 1;
  q[first] = start;
  for (size_t k = 1; k < n; ++k) {
    const size_t i = forward ? k : n - 1 - k;       // this sample
    const size_t j = forward ? i - 1 : i + 1;       // the one before it in the pass
    Eigen::Quaterniond step = forward ? gyro_step(s[j], s[i]) : gyro_step(s[i], s[j]).conjugate();
    // A step the rates cannot resolve (a turn faster than the sampling, a saturated gyro) disagrees
    // with the reports by far more than their noise: the reports' own step is taken there.
    const Eigen::Quaterniond reported = s[j].q_ground_imu.conjugate() * s[i].q_ground_imu;
    const double identity_distance = std::max(step.angularDistance(Eigen::Quaterniond::Identity()),
                                              reported.angularDistance(Eigen::Quaterniond::Identity()));
    if (step.angularDistance(reported) > kMaxStepDisagreementRad || identity_distance > kMaxStepRad) step = reported;
    Eigen::Quaterniond p = (q[j] * step).normalized();
    const double alpha = 1.0 - std::exp(-std::abs(s[i].t - s[j].t) / tau_s);
    q[i] = p.slerp(alpha, s[i].q_ground_imu).normalized();
  }
  return q;
}

}  // namespace

ImuTrack::ImuTrack(std::vector<ImuSample> samples, const Eigen::Isometry3d& T_body_imu, double tau_s)
    : samples_(std::move(samples)), q_imu_body_(Eigen::Quaterniond(T_body_imu.linear()).conjugate()) {
  bool rates = samples_.size() >= 2;
  for (auto& s : samples_) {
    s.q_ground_imu.normalize();
    rates = rates && s.has_rates && s.gyro.allFinite();
  }
  if (!rates || !(tau_s > 0.0)) return;
  // Forward from the first report, backward from where that ended, forward again from where the
  // backward pass ended (both ends converged); the mean of the last two cancels their opposite lags.
  const std::vector<Eigen::Quaterniond> a = filter_pass(samples_, samples_.front().q_ground_imu, true, tau_s);
  const std::vector<Eigen::Quaterniond> b = filter_pass(samples_, a.back(), false, tau_s);
  const std::vector<Eigen::Quaterniond> c = filter_pass(samples_, b.front(), true, tau_s);
  for (size_t i = 0; i < samples_.size(); ++i) samples_[i].q_ground_imu = b[i].slerp(0.5, c[i]).normalized();
  fused_ = true;
}

bool ImuTrack::covers(double t) const {
  return !samples_.empty() && t >= samples_.front().t && t <= samples_.back().t;
}

Eigen::Quaterniond ImuTrack::q_ground_body(double t) const {
  if (samples_.empty()) return Eigen::Quaterniond::Identity();
  auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                             [](double v, const ImuSample& s) { return v < s.t; });
  Eigen::Quaterniond q_ground_imu;
  if (it == samples_.begin()) {
    q_ground_imu = samples_.front().q_ground_imu;
  } else if (it == samples_.end()) {
    q_ground_imu = samples_.back().q_ground_imu;
  } else {
    const ImuSample& a = *(it - 1);
    const ImuSample& b = *it;
    const double s = (t - a.t) / (b.t - a.t);
    q_ground_imu = a.q_ground_imu.slerp(s, b.q_ground_imu);
  }
  return (q_ground_imu * q_imu_body_).normalized();
}

Eigen::Matrix3d ImuTrack::delta(double t0, double t1) const {
  return (q_ground_body(t0).conjugate() * q_ground_body(t1)).toRotationMatrix();
}

}  // namespace wearmap
