// The VLP-16 decoder and sweep splitter on crafted packets whose geometry is known by construction.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/velodyne.hpp"

using namespace wearmap;
using namespace rectest;

namespace {

constexpr double kDeg = M_PI / 180.0;
const double kElev[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};

// Blocks 0.4 deg apart starting at az0 (10 Hz), every return at 2 mm * (1000 + channel).
PacketSpec steady_packet(uint16_t az0, uint16_t step = 40) {
  PacketSpec s;
  for (int b = 0; b < 12; ++b) {
    s.azimuth[b] = static_cast<uint16_t>((az0 + b * step) % 36000);
    for (int c = 0; c < 32; ++c) s.ret[b][c] = {static_cast<uint16_t>(1000 + c), static_cast<uint8_t>(c + b)};
  }
  s.toh_us = 1000000;
  return s;
}

// Expected point in the ROS frame for a return: x = r cos(el) cos(az), y = -r cos(el) sin(az).
Eigen::Vector3d ros_point(double raw, int laser, double az_cdeg) {
  const double r = raw * 0.002, el = kElev[laser] * kDeg, az = az_cdeg / 100.0 * kDeg;
  return {r * std::cos(el) * std::cos(az), -r * std::cos(el) * std::sin(az), r * std::sin(el)};
}

TEST(Vlp16Packet, GeometryTimesRingsOfASingleReturnPacket) {
  const auto bytes = build_packet(steady_packet(1000));
  VelodynePacket p;
  decode_vlp16_packet(bytes.data(), bytes.size(), VelodyneConfig{}, p);
  ASSERT_EQ(p.points.size(), 12u * 32u);
  EXPECT_EQ(p.toh_us, 1000000u);
  EXPECT_EQ(p.return_mode, 0x37);
  for (int b = 0; b < 12; ++b)
    for (int c = 0; c < 32; ++c) {
      const VelodynePoint& q = p.points[b * 32 + c];
      const int laser = c % 16, seq = c / 16;
      // VeloView: the second sequence sits half way (20 centi-degrees) to the next block.
      const Eigen::Vector3d want = ros_point(1000 + c, laser, 1000 + 40 * b + 20 * seq);
      ASSERT_LT((q.xyz - want).norm(), 1e-12) << "block " << b << " channel " << c;
      EXPECT_EQ(q.laser, laser);
      EXPECT_DOUBLE_EQ(q.offset_us, b * 110.592 + seq * 55.296 + laser * 2.304);
      EXPECT_EQ(q.intensity, c + b);
    }
  // rings sort the lasers by elevation
  for (int l = 0; l < 16; ++l) EXPECT_EQ(vlp16_elevation_deg(l), -15.0 + 2.0 * vlp16_ring(l));
}

TEST(Vlp16Packet, PerLaserAzimuthInterpolatesByFiringTime) {
  const auto bytes = build_packet(steady_packet(500));
  VelodyneConfig cfg;
  cfg.per_laser_azimuth = true;
  cfg.frame = VelodyneFrame::VeloView;
  VelodynePacket p;
  decode_vlp16_packet(bytes.data(), bytes.size(), cfg, p);
  const auto& q = p.points[3 * 32 + 16 + 9];  // block 3, second sequence, laser 9
  const double az = (500 + 3 * 40 + 40 * (55.296 + 9 * 2.304) / 110.592) / 100.0 * kDeg;
  const double r = (1000 + 25) * 0.002, el = kElev[9] * kDeg;
  EXPECT_LT((q.xyz - Eigen::Vector3d(r * std::cos(el) * std::sin(az), r * std::cos(el) * std::cos(az), r * std::sin(el))).norm(), 1e-12);
}

TEST(Vlp16Packet, ZeroDistanceAndMinRangeAreDroppedAndCounted) {
  PacketSpec s = steady_packet(0);
  s.ret[2][5].first = 0;
  s.ret[7][30].first = 0;
  s.ret[4][1].first = 100;  // 0.2 m
  const auto bytes = build_packet(s);
  VelodyneConfig cfg;
  cfg.min_range_m = 0.5;
  VelodynePacket p;
  decode_vlp16_packet(bytes.data(), bytes.size(), cfg, p);
  EXPECT_EQ(p.no_return, 3u);
  EXPECT_EQ(p.points.size(), 384u - 3u);
}

TEST(Vlp16Packet, DualReturnSelection) {
  PacketSpec s = steady_packet(0);
  s.mode = 0x39;
  for (int b = 0; b < 12; b += 2) {
    s.azimuth[b + 1] = s.azimuth[b];
    for (int c = 0; c < 32; ++c) {
      s.ret[b][c] = {2000, 10};       // last return
      s.ret[b + 1][c] = {1500, 50};   // strongest, nearer
    }
  }
  s.ret[0][3] = {2000, 90};  // last is also the strongest: block 1 then holds the second strongest
  s.ret[1][3] = {1500, 20};
  s.ret[2][4] = {1800, 30};  // identical in both blocks: one return
  s.ret[3][4] = {1800, 30};
  const auto bytes = build_packet(s);
  VelodynePacket p;
  for (auto [sel, n] : {std::pair{ReturnSelection::Last, 192u}, {ReturnSelection::Strongest, 192u}, {ReturnSelection::Dual, 383u}}) {
    VelodyneConfig cfg;
    cfg.returns = sel;
    decode_vlp16_packet(bytes.data(), bytes.size(), cfg, p);
    ASSERT_EQ(p.points.size(), n) << to_string(sel);
    auto find = [&](int block, int ch, double raw) {
      for (const auto& q : p.points)
        if (q.block == block && q.laser == ch % 16 && std::abs(q.xyz.norm() - raw * 0.002) < 1e-9) return true;
      return false;
    };
    if (sel == ReturnSelection::Last) { EXPECT_TRUE(find(0, 3, 2000) && find(0, 5, 2000) && !find(0, 5, 1500)); }
    if (sel == ReturnSelection::Strongest) { EXPECT_TRUE(find(0, 3, 2000) && find(0, 5, 1500) && !find(0, 5, 2000)); }
    if (sel == ReturnSelection::Dual) { EXPECT_TRUE(find(0, 5, 2000) && find(0, 5, 1500)); }
  }
  // Dual timing: a pair of blocks is one firing group (110.592 us).
  EXPECT_DOUBLE_EQ(p.points.back().offset_us, 5 * 110.592 + 55.296 + 15 * 2.304);
}

TEST(Vlp16Packet, MalformedPacketsThrow) {
  VelodynePacket p;
  auto bytes = build_packet(steady_packet(0));
  EXPECT_THROW(decode_vlp16_packet(bytes.data(), 1000, VelodyneConfig{}, p), Error);
  bytes[5 * 100 + 1] = 0xDD;
  EXPECT_THROW(decode_vlp16_packet(bytes.data(), bytes.size(), VelodyneConfig{}, p), Error);
  bytes = build_packet(steady_packet(0));
  put16le(bytes, 3 * 100 + 2, 40000);
  EXPECT_THROW(decode_vlp16_packet(bytes.data(), bytes.size(), VelodyneConfig{}, p), Error);
}

// 2.5 rotations of packets at 10 Hz (0.4 deg per block): sweeps split where the azimuth crosses
// the split, point times restart at 0, the hour roll-over is unwrapped.
TEST(SweepSplitter, SplitsAtTheConfiguredAzimuthAndUnwrapsTheHour) {
  // 902.4 deg from azimuth 0: the crossings of 0 are at 360 and 720 (the start is no crossing),
  // of 90 at 90, 450, 810, of 271.3 at 271.3 and 631.3.
  for (auto [split, crossings] : {std::pair{0.0, 2u}, {90.0, 3u}, {271.3, 2u}}) {
    SweepSplitter sp(split);
    std::vector<LidarSweep> done;
    VelodynePacket p;
    const int packets = 188;  // 188 * 12 * 0.4 deg = 902 deg
    uint32_t toh = 3600u * 1000000u - 100000u;  // 0.1 s before the hour
    for (int k = 0; k < packets; ++k) {
      const auto bytes = build_packet([&] {
        PacketSpec s = steady_packet(static_cast<uint16_t>((k * 12 * 40) % 36000));
        s.toh_us = toh;
        return s;
      }());
      decode_vlp16_packet(bytes.data(), bytes.size(), VelodyneConfig{}, p);
      sp.add(p, static_cast<size_t>(k), done);
      toh = (toh + 1327) % (3600u * 1000000u);  // 12 blocks x 110.592 us, rounded
    }
    LidarSweep last;
    ASSERT_TRUE(sp.finish(last));
    ASSERT_EQ(done.size(), crossings) << split;
    EXPECT_FALSE(done[0].complete);
    for (size_t i = 1; i < done.size(); ++i) {
      EXPECT_TRUE(done[i].complete);
      EXPECT_EQ(done[i].cloud.size(), 900u * 32u) << split;  // 360 deg / 0.4 deg blocks x 32 returns
      // 900 blocks = 75 packets later, same block within its packet: 75 x 1327 us
      if (i >= 2) { EXPECT_NEAR(done[i].t0_lidar_s - done[i - 1].t0_lidar_s, 75 * 1327e-6, 1e-9) << split; }
      EXPECT_EQ(done[i].cloud.time.front(), 0.0);
      EXPECT_NEAR(done[i].cloud.time.back(), 899 * 110.592e-6 + 55.296e-6 + 15 * 2.304e-6, 2e-5);
      // the first point of a complete sweep is the first block at or past the split azimuth
      const Eigen::Vector3d& f = done[i].cloud.xyz.front();
      double az = -std::atan2(f.y(), f.x()) / kDeg;
      if (az < 0) az += 360;
      EXPECT_GE(std::fmod(az - split + 360.0, 360.0), 0.0);
      EXPECT_LT(std::fmod(az - split + 360.0, 360.0), 0.4 + 1e-9) << split;
    }
    EXPECT_FALSE(last.complete);
    // toh rolled over the hour after 0.1 s: the lidar clock keeps increasing
    EXPECT_GT(last.t0_lidar_s, 3600.0);
    for (size_t i = 1; i < done.size(); ++i) EXPECT_GT(done[i].t0_lidar_s, done[i - 1].t0_lidar_s);
  }
}

}  // namespace
