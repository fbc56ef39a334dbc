#include "map_builder.hpp"

#include <algorithm>

#include "wearmap/preprocess/deskew.hpp"

namespace wearmap {

ImuAidedPoses::ImuAidedPoses(const Trajectory& trajectory, const ImuTrack& imu) : traj_(trajectory), imu_(imu) {}

Eigen::Isometry3d ImuAidedPoses::operator()(double t) {
  const auto& poses = traj_.poses();
  if (poses.size() < 2 || !imu_.covers(t)) return traj_.at(t, true);
  const size_t i1 = traj_.segment(t);
  const StampedPose &a = poses[i1 - 1], &b = poses[i1];
  if (i1 != interval_) {  // the interval's ends, once per interval (a sweep spans one to three)
    interval_ = i1;
    covered_ = imu_.covers(a.t) && imu_.covers(b.t);
    if (covered_) {
      qa_ = Eigen::Quaterniond(a.T.linear());
      imu_a_inv_ = imu_.q_ground_body(a.t).conjugate();
      mismatch_ = (qa_ * (imu_a_inv_ * imu_.q_ground_body(b.t))).conjugate() * Eigen::Quaterniond(b.T.linear());
    }
  }
  if (!covered_) return traj_.at(t, true);
  const double s = (t - a.t) / (b.t - a.t);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // The translation exactly as Trajectory::at gives it (lerp; beyond the ends its extrapolation).
  T.translation() = s >= 0.0 && s <= 1.0 ? Eigen::Vector3d((1.0 - s) * a.T.translation() + s * b.T.translation())
                                         : traj_.at(t, true).translation();
  const Eigen::Quaterniond d_at = imu_a_inv_ * imu_.q_ground_body(t);
  T.linear() = (qa_ * d_at * Eigen::Quaterniond::Identity().slerp(std::clamp(s, 0.0, 1.0), mismatch_))
                   .normalized()
                   .toRotationMatrix();
  return T;
}

Eigen::Isometry3d imu_aided_pose(const Trajectory& trajectory, const ImuTrack& imu, double t) {
  return ImuAidedPoses(trajectory, imu)(t);
}

MapBuilder::Batch& MapBuilder::new_batch() {
  if (spares_.empty()) return out_.emplace_back();
  out_.push_back(std::move(spares_.back()));
  spares_.pop_back();
  return out_.back();
}

void MapBuilder::emit(Batch& b, const std::vector<Eigen::Vector3d>& world, const std::vector<float>& intensity,
                      uint32_t sweep_index) {
  batcher_.prepare(world, b);
  b.intensity.assign(intensity.begin(), intensity.end());
  b.sweep = sweep_index;
}

void MapBuilder::add_registered(const PointCloud& body, const Eigen::Isometry3d& T, double t_sweep,
                                uint32_t sweep_index) {
  buf_.resize(body.size());
  for (size_t i = 0; i < body.size(); ++i) buf_[i] = T * body.xyz[i];
  add_registered(body, buf_, t_sweep, sweep_index);
}

void MapBuilder::add_registered(const PointCloud& body, const std::vector<Eigen::Vector3d>& world, double t_sweep,
                                uint32_t sweep_index) {
  if (body.empty()) return;
  Batch& b = new_batch();
  b.time_s.resize(body.size());
  for (size_t i = 0; i < body.size(); ++i) b.time_s[i] = t_sweep + (body.has_time() ? body.time[i] : 0.0);
  emit(b, world, body.intensity, sweep_index);
}

void MapBuilder::queue_secondary(PointCloud body, double t_sweep, double duration_s) {
  queue_.push_back({std::move(body), t_sweep, duration_s});
}

void MapBuilder::flush(const Trajectory& traj, const std::vector<uint32_t>& pose_sweep, bool final) {
  constexpr double kMaxExtrapolation_s = 0.1;
  while (!queue_.empty() && !traj.empty()) {
    Pending& p = queue_.front();
    const double t_end = p.t + p.duration;
    if (!final && t_end > traj.end_time()) break;
    bool drop = t_end > traj.end_time() + kMaxExtrapolation_s || p.t < traj.start_time() - kMaxExtrapolation_s;
    for (const auto& [a, b] : rejected_)
      if (p.t < b && t_end > a) drop = true;
    if (drop) {
      ++dropped_;
      queue_.pop_front();
      continue;
    }
    // Sweep index of a secondary point: the primary sweep whose pose precedes the sweep's start.
    const auto& poses = traj.poses();
    auto it = std::upper_bound(poses.begin(), poses.end(), p.t, [](double v, const StampedPose& s) { return v < s.t; });
    const size_t k = it == poses.begin() ? 0 : static_cast<size_t>(it - poses.begin()) - 1;
    const uint32_t sweep_index = pose_sweep.empty() ? 0 : pose_sweep[std::min(k, pose_sweep.size() - 1)];
    PointCloud& c = p.body;
    if (per_point_time_ && c.has_time()) {
      // deskew_in_place with the world pose as the "motion": maps each point by T_world_body(t_i).
      const double t0 = p.t;
      if (imu_) {
        ImuAidedPoses pose(traj, *imu_);
        deskew_in_place(c, [&pose, t0](double tau) { return pose(t0 + tau); });
      }
      else deskew_in_place(c, [&traj, t0](double tau) { return traj.at(t0 + tau, true); });
    } else {
      const double tm = p.t + 0.5 * p.duration;
      const Eigen::Isometry3d T = imu_ ? imu_aided_pose(traj, *imu_, tm) : traj.at(tm, true);
      for (auto& q : c.xyz) q = T * q;
    }
    if (!c.empty()) {
      Batch& b = new_batch();
      b.time_s.resize(c.size());
      for (size_t i = 0; i < c.size(); ++i) b.time_s[i] = p.t + (c.has_time() ? c.time[i] : 0.0);
      emit(b, c.xyz, c.intensity, sweep_index);
    }
    queue_.pop_front();
  }
}

}  // namespace wearmap
