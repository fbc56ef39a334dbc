// Packets -> sweeps: a new sweep begins with the first block whose azimuth has crossed the split
// azimuth (block granularity, as VeloView splits frames), times on the unwrapped lidar clock.
#include <cmath>

#include "wearmap/io/velodyne.hpp"

namespace wearmap {

namespace {
constexpr double kHourUs = 3600e6;
}

SweepSplitter::SweepSplitter(double split_azimuth_deg) {
  double a = std::fmod(split_azimuth_deg, 360.0);
  if (a < 0) a += 360.0;
  split_cdeg_ = static_cast<int>(std::lround(a * 100.0)) % 36000;
}

void SweepSplitter::start_sweep(size_t packet_number, bool at_split) {
  current_.emplace();
  current_->first_packet = current_->last_packet = packet_number;
  const size_t n = 29000;  // returns of one VLP-16 rotation at 10 Hz: 75.4 packets x 384
  PointCloud& c = current_->cloud;
  c.xyz.reserve(n);
  c.intensity.reserve(n);
  c.ring.reserve(n);
  c.time.reserve(n);
  current_at_split_ = at_split;
}

void SweepSplitter::add(const VelodynePacket& packet, size_t packet_number, std::vector<LidarSweep>& done) {
  // The timestamp counts microseconds past the hour: a drop by more than half an hour is the
  // roll-over, smaller steps back are left alone (they are clock corrections, not wraps).
  if (have_packet_ && packet.toh_us < last_toh_ && last_toh_ - packet.toh_us > kHourUs / 2) ++hours_;
  have_packet_ = true;
  last_toh_ = packet.toh_us;
  const double base_us = static_cast<double>(hours_) * kHourUs + packet.toh_us;
  if (!current_) start_sweep(packet_number, false);

  size_t next_point = 0;
  const auto& pts = packet.points;
  for (int b = 0; b < 12; ++b) {
    // In [0, 36000]: a raw 36000 stays above the blocks before it, as in VeloView's framing.
    int shifted = packet.azimuth[b] - split_cdeg_;
    if (shifted < 0) shifted += 36000;
    // Crossing the split = the shifted azimuth wraps (drops by more than half a turn).
    if (last_shifted_ >= 0 && shifted < last_shifted_ - 18000) {
      if (!current_->cloud.empty()) {
        current_->complete = current_at_split_;
        done.push_back(std::move(*current_));
      }
      start_sweep(packet_number, true);
    }
    last_shifted_ = shifted;
    LidarSweep& sw = *current_;
    sw.last_packet = packet_number;
    for (; next_point < pts.size() && pts[next_point].block == b; ++next_point) {
      const VelodynePoint& p = pts[next_point];
      const double t_us = base_us + p.offset_us;
      if (sw.cloud.empty()) {
        first_point_us_ = t_us;
        sw.t0_lidar_s = t_us * 1e-6;
      }
      sw.cloud.xyz.push_back(p.xyz);
      sw.cloud.intensity.push_back(p.intensity);
      sw.cloud.ring.push_back(p.ring);
      sw.cloud.time.push_back((t_us - first_point_us_) * 1e-6);
    }
  }
}

bool SweepSplitter::finish(LidarSweep& out) {
  if (!current_ || current_->cloud.empty()) return false;
  current_->complete = false;
  out = std::move(*current_);
  current_.reset();
  return true;
}

void PacketSweeps::add(const VelodynePacket& packet, double time_s) {
  if (packets_ == 0) first_time_ = time_s, anchor_toh_us_ = packet.toh_us;
  splitter_.add(packet, packets_++, ready_);
}

void PacketSweeps::finish() {
  LidarSweep last;
  if (splitter_.finish(last)) ready_.push_back(std::move(last));
}

bool PacketSweeps::next(Sweep& out, const std::string& prefix) {
  while (!ready_.empty()) {
    LidarSweep sw = std::move(ready_.front());
    ready_.erase(ready_.begin());
    if (!sw.complete && !keep_partial_) {
      ++partial_dropped_;
      continue;
    }
    out.index = sweeps_++;
    out.t = first_time_ + (sw.t0_lidar_s - anchor_toh_us_ * 1e-6);
    out.cloud = std::move(sw.cloud);
    out.source = prefix + " packets " + std::to_string(sw.first_packet) + "-" + std::to_string(sw.last_packet);
    return true;
  }
  return false;
}

}  // namespace wearmap
