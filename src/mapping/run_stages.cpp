#include "run_stages.hpp"

#include <algorithm>
#include <chrono>

namespace wearmap {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

SweepPrepSettings prep_settings(const RunConfig& c) {
  SweepPrepSettings s;
  s.min_range_m = c.min_range_m;
  s.max_range_m = c.max_range_m;
  s.body_box = Eigen::AlignedBox3d(Eigen::Vector3d(c.body_box_min_m[0], c.body_box_min_m[1], c.body_box_min_m[2]),
                                   Eigen::Vector3d(c.body_box_max_m[0], c.body_box_max_m[1], c.body_box_max_m[2]));
  return s;
}

double sweep_duration(const PointCloud& c, double rate_hz) {
  if (c.has_time() && !c.empty()) {
    const double d = *std::max_element(c.time.begin(), c.time.end());
    if (d > 0.0) return d;
  }
  return rate_hz > 0.0 ? 1.0 / rate_hz : 0.1;
}

}  // namespace

SweepReader::SweepReader(Recording& rec, const RunConfig& c)
    : rec_(rec), max_sweeps_(c.max_sweeps), prep_(prep_settings(c)), ahead_(rec.lidars.size()),
      ended_(rec.lidars.size(), false) {}

LidarConfig SweepReader::lidar(size_t i) const {
  return i < rec_.rig.lidars.size() ? rec_.rig.lidars[i] : LidarConfig{};
}

PreparedSecondary SweepReader::prepare_secondary(size_t l) {
  Sweep& s = *ahead_[l];
  PreparedSecondary p{prepare_sweep(s.cloud, lidar(l).T_body_sensor, prep_), s.t,
                      sweep_duration(s.cloud, lidar(l).rate_hz)};
  ahead_[l].reset();
  return p;
}

bool SweepReader::next(PreparedSweep& out) {
  if (max_sweeps_ > 0 && k_ >= static_cast<size_t>(max_sweeps_)) return false;
  const auto t0 = Clock::now();
  if (!rec_.lidars[0]->next(sweep_)) return false;
  out = PreparedSweep{};
  out.index = k_++;
  out.body = prepare_sweep(sweep_.cloud, lidar(0).T_body_sensor, prep_);
  out.t_sweep = sweep_.t;
  out.has_time = sweep_.cloud.has_time();
  out.source = sweep_.source;
  out.duration = sweep_duration(sweep_.cloud, lidar(0).rate_hz);
  // The pose of a sweep is at its middle (deskewing references the middle; without deskewing the
  // registered pose is the sweep's average one anyway).
  out.t_ref = sweep_.t + (out.has_time ? 0.5 * out.duration : 0.0);
  for (size_t l = 1; l < rec_.lidars.size(); ++l) {
    while (!ended_[l]) {
      if (!ahead_[l]) {
        Sweep s2;
        if (!rec_.lidars[l]->next(s2)) {
          ended_[l] = true;
          break;
        }
        ahead_[l] = std::move(s2);
      }
      if (ahead_[l]->t > out.t_ref) break;
      out.secondaries.push_back(prepare_secondary(l));
    }
  }
  out.read_ms = ms_since(t0);
  return true;
}

std::vector<PreparedSecondary> SweepReader::remaining(double t_end) {
  std::vector<PreparedSecondary> out;
  for (size_t l = 1; l < rec_.lidars.size(); ++l) {
    while (!ended_[l]) {
      if (!ahead_[l]) {
        Sweep s2;
        if (!rec_.lidars[l]->next(s2)) break;
        ahead_[l] = std::move(s2);
      }
      if (ahead_[l]->t > t_end) break;
      out.push_back(prepare_secondary(l));
    }
  }
  return out;
}

RunBackend::RunBackend(const RunConfig& c, bool use_deskew, int eval_threads, const ImuTrack* imu)
    : evaluate_(c.evaluate), evaluator_(c, eval_threads), builder_(c.map_voxel_m, use_deskew, imu), map_(c.map_voxel_m) {}

void RunBackend::evaluate(const BackendItem& item) {
  if (!item.registered || !evaluate_) return;
  const auto te = Clock::now();
  FrameRecord rec;
  evaluator_.evaluate(item.odometry, rec);
  BackendFrame bf;
  bf.rmse_m = rec.rmse_m;
  bf.rmse_prev_m = rec.rmse_prev_m;
  bf.inlier_rmse_m = rec.inlier_rmse_m;
  bf.fitness = rec.fitness;
  bf.eval_ms = ms_since(te);
  evaluated_.emplace_back(item.frame, bf);
}

void RunBackend::take_batches(size_t frame, bool timed, std::vector<MapBatch>& out) {
  for (auto& b : builder_.batches()) out.push_back({frame, timed, std::move(b)});
  builder_.batches().clear();
}

void RunBackend::place(BackendItem& item, std::vector<MapBatch>& out) {
  const auto tm = Clock::now();
  {
    const std::lock_guard<std::mutex> lock(spare_mutex_);
    for (auto& b : spares_) builder_.give_spare(std::move(b));
    spares_.clear();
  }
  const OdometryFrame& f = item.odometry;
  if (item.registered) {
    trajectory_.push_back(item.t_ref, f.T_world_body);
    pose_sweep_.push_back(item.index);
    // The evaluation has moved the sweep into the world already (the same arithmetic: R p + t).
    const std::vector<Eigen::Vector3d>* world = evaluator_.world_points(f);
    if (f.added_to_map && world) builder_.add_registered(f.deskewed_body, *world, item.t_sweep, item.index);
    else if (f.added_to_map) builder_.add_registered(f.deskewed_body, f.T_world_body, item.t_sweep, item.index);
    else builder_.reject_interval(item.t_sweep, item.t_sweep + item.duration);
  }
  for (auto& s : item.secondaries) builder_.queue_secondary(std::move(s.body), s.t, s.duration);
  item.secondaries.clear();
  if (item.registered) builder_.flush(trajectory_, pose_sweep_, false);
  take_batches(item.frame, item.registered, out);
  if (item.registered) placed_ms_.emplace_back(item.frame, ms_since(tm));
}

void RunBackend::insert(MapBatch& b) {
  const auto tm = Clock::now();
  map_.add(b.batch);
  {
    const std::lock_guard<std::mutex> lock(spare_mutex_);
    if (spares_.size() < MapBuilder::kSpares) spares_.push_back(std::move(b.batch));
  }
  if (b.timed) inserted_ms_.emplace_back(b.frame, ms_since(tm));
}

void RunBackend::insert_pending() {
  for (auto& b : pending_) insert(b);
  pending_.clear();
}

void RunBackend::finish(std::vector<PreparedSecondary> secondaries) {
  for (auto& s : secondaries) builder_.queue_secondary(std::move(s.body), s.t, s.duration);
  builder_.flush(trajectory_, pose_sweep_, true);
  take_batches(0, false, pending_);
  insert_pending();
}

void RunBackend::fill(std::vector<FrameRecord>& frames) const {
  for (const auto& [i, b] : evaluated_) {
    FrameRecord& f = frames.at(i);
    f.rmse_m = b.rmse_m;
    f.rmse_prev_m = b.rmse_prev_m;
    f.inlier_rmse_m = b.inlier_rmse_m;
    f.fitness = b.fitness;
    f.eval_ms = b.eval_ms;
  }
  for (const auto& [i, ms] : placed_ms_) frames.at(i).map_ms += ms;
  for (const auto& [i, ms] : inserted_ms_) frames.at(i).map_ms += ms;
}

}  // namespace wearmap
