#pragma once
// Velodyne VLP-16: UDP data packet -> points, points -> sweeps (one rotation each), and a pcap
// capture -> a stream of sweeps.
//
// Data packet (1206 bytes, little endian, VLP-16 user manual ch. 9): 12 blocks of
//   [uint16 flag 0xFFEE, uint16 azimuth (0.01 deg), 32 x (uint16 distance (2 mm), uint8 reflectivity)]
// then uint32 timestamp (microseconds past the hour), uint8 return mode, uint8 product id.
// A block holds two firing sequences of the 16 lasers (channels 0-15, 16-31). In dual-return mode
// the blocks come in pairs with the same azimuth: even block = last return, odd = strongest (or
// second strongest when the strongest is the last).
//
// Frames: ROS (default) is x forward, y left, z up: x = r cos(el) cos(az), y = -r cos(el) sin(az).
// VeloView (and the Velodyne manual) is x right, y forward: x = r cos(el) sin(az),
// y = r cos(el) cos(az). Both have z = r sin(el); ros = Rz(-90 deg) * veloview.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "wearmap/core/point_cloud.hpp"
#include "wearmap/io/recording.hpp"

namespace wearmap {

inline constexpr size_t kVelodyneDataBytes = 1206;     // UDP payload of a data packet
inline constexpr size_t kVelodynePositionBytes = 512;  // UDP payload of a position (GPS) packet
inline constexpr int kVlp16Lasers = 16;
inline constexpr double kVlp16LaserPeriodUs = 2.304;   // between two lasers of a firing sequence
inline constexpr double kVlp16SequenceUs = 55.296;     // one firing sequence of the 16 lasers

double vlp16_elevation_deg(int laser);  // laser 0..15: -15, 1, -13, 3, ..., -1, 15
uint16_t vlp16_ring(int laser);         // rank by elevation, 0 = lowest (as the ROS driver)

enum class ReturnSelection { Strongest, Last, Dual };
ReturnSelection return_selection_from_string(const std::string& name);  // usage_error if unknown
std::string to_string(ReturnSelection selection);

enum class VelodyneFrame { Ros, VeloView };
VelodyneFrame velodyne_frame_from_string(const std::string& name);  // "ros" | "veloview"

struct VelodyneConfig {
  double split_azimuth_deg = 0.0;  // a sweep starts when a block's azimuth crosses this
  // Used for dual-return packets only (single-return packets carry one return anyway).
  ReturnSelection returns = ReturnSelection::Strongest;
  VelodyneFrame frame = VelodyneFrame::Ros;
  // false (VeloView's VLP-16 rule): all lasers of a sequence share one azimuth, the second
  // sequence is half way to the next block. true: each laser interpolated by its firing time
  // (2.304 us steps, as the Velodyne ROS driver).
  bool per_laser_azimuth = false;
  double min_range_m = 0.0;  // returns closer than this are dropped (distance 0 = no return, always)
};

struct VelodynePoint {
  Eigen::Vector3d xyz;
  float intensity = 0.f;
  uint16_t ring = 0;
  uint8_t laser = 0;
  uint8_t block = 0;     // 0..11, its block (dual mode: the pair's first); sweeps split between blocks
  double offset_us = 0;  // firing time after the packet timestamp
};

struct VelodynePacket {
  uint32_t toh_us = 0;      // timestamp, microseconds past the hour (of the first firing)
  uint8_t return_mode = 0;  // 0x37 strongest, 0x38 last, 0x39 dual
  uint8_t product_id = 0;   // 0x22 VLP-16 (early firmware reports 0x21)
  std::array<uint16_t, 12> azimuth{};  // per block, 0.01 deg, 0..36000
  std::vector<VelodynePoint> points;   // in block order; distance-0 returns already dropped
  size_t no_return = 0;                // returns with distance 0 (or below min_range_m)
};

// Decodes one data packet payload. Throws wearmap::Error("", reason) for a wrong size, a bad
// block flag or an azimuth > 360.00 deg (the caller adds file and packet number).
void decode_vlp16_packet(const uint8_t* data, size_t size, const VelodyneConfig& config, VelodynePacket& out);

// One rotation on the lidar clock.
struct LidarSweep {
  PointCloud cloud;         // time: seconds from the sweep's first point
  double t0_lidar_s = 0.0;  // lidar clock of the first point: seconds past the hour of the first
                            // packet (hour roll-overs unwrapped)
  bool complete = false;    // began and ended at a split crossing (not cut by the capture ends)
  size_t first_packet = 0, last_packet = 0;  // data packet numbers (0-based) it spans
};

// Splits packets into sweeps at config.split_azimuth_deg (block granularity, as VeloView).
class SweepSplitter {
 public:
  explicit SweepSplitter(double split_azimuth_deg);
  // packet_number: position among the data packets, for LidarSweep::first_packet / last_packet.
  void add(const VelodynePacket& packet, size_t packet_number, std::vector<LidarSweep>& done);
  // The sweep in progress at the end of the capture (incomplete); false when there is none.
  bool finish(LidarSweep& out);

 private:
  void start_sweep(size_t packet_number, bool at_split);
  int split_cdeg_;
  int last_shifted_ = -1;
  uint32_t last_toh_ = 0;
  int64_t hours_ = 0;
  bool have_packet_ = false;
  std::optional<LidarSweep> current_;
  bool current_at_split_ = false;
  double first_point_us_ = 0.0;
};

// Decoded packets -> sweeps on the recording's clock, for a pcap and a bag of packets alike:
// split by SweepSplitter, the lidar clock (time past the hour) anchored once at the first
// packet's time (its pcap record time or bag stamp), the partial rotations at the ends dropped
// unless keep_partial.
class PacketSweeps {
 public:
  PacketSweeps(double split_azimuth_deg, bool keep_partial) : splitter_(split_azimuth_deg), keep_partial_(keep_partial) {}
  void add(const VelodynePacket& packet, double time_s);  // in packet order
  void finish();                                           // no more packets
  // The next sweep (index, t, cloud, source = prefix + " packets A-B"); false when none is ready.
  bool next(Sweep& out, const std::string& prefix);
  bool ready() const { return !ready_.empty(); }
  size_t packets() const { return packets_; }
  size_t sweeps() const { return sweeps_; }
  size_t partial_dropped() const { return partial_dropped_; }
  double first_time() const { return first_time_; }
  uint32_t anchor_toh_us() const { return anchor_toh_us_; }

 private:
  SweepSplitter splitter_;
  bool keep_partial_;
  std::vector<LidarSweep> ready_;  // at most a few: one packet completes at most one sweep
  size_t packets_ = 0, sweeps_ = 0, partial_dropped_ = 0;
  double first_time_ = 0.0;
  uint32_t anchor_toh_us_ = 0;
};

// ---- pcap captures ----------------------------------------------------------------------------

struct PcapOptions {
  int port = 2368;           // UDP destination port of the data packets (position: 8308)
  int position_port = 8308;
  VelodyneConfig velodyne;
  bool keep_partial = false;  // also return the first / last rotation the capture cut
  bool report_warnings = false;  // print the skip counts to stderr once the stream ends
  std::vector<int> sibling_ports;  // data ports of the other lidars in the capture: skipped, not counted
};

struct PcapStats {
  size_t records = 0;           // pcap records read
  size_t data_packets = 0;      // decoded Velodyne data packets
  size_t position_packets = 0;  // 512-byte packets on the position port
  size_t nmea_sentences = 0;    // position packets carrying an NMEA sentence
  size_t other_packets = 0;     // not UDP/IPv4, other ports, wrong sizes, bad block flags: skipped
  size_t truncated = 0;         // records cut short (snap length, or the file ends inside one)
  size_t no_return = 0;         // returns with distance 0
  size_t points = 0;            // points decoded
  size_t sweeps = 0;            // sweeps returned so far
  size_t partial_sweeps_dropped = 0;
  uint8_t return_mode = 0, product_id = 0;  // of the last data packet
  bool mixed_return_modes = false;
  std::string last_nmea;        // last NMEA sentence seen ("" if none)
  size_t malformed = 0;         // right port and size but a bad block flag / azimuth (counted in other)
  double first_time = 0.0, last_time = 0.0;  // pcap record times of the first / last data packet
  double lidar_span_s = 0.0;    // lidar clock from the first to the last data packet
  std::string end_message;      // libpcap's message when the file ends inside a record
  std::vector<std::string> warnings() const;  // one line per kind of skip, empty when clean
};

// Streams the sweeps of a VLP-16 pcap (or pcapng) without holding the capture in memory.
// Sweep::t = pcap record time (s since epoch) of the first data packet + the lidar clock elapsed
// since that packet: the sensor's own clock, anchored once to the capture's epoch time, so host
// jitter does not enter. An IMU CSV for a pcap must use this clock.
class Vlp16PcapStream : public SweepStream {
 public:
  Vlp16PcapStream(const std::filesystem::path& pcap, const PcapOptions& options);
  ~Vlp16PcapStream() override;
  bool next(Sweep& out) override;
  const PcapStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads the whole capture (for `wearmap info`): packet counts, rotation rate, modes, time span.
struct PcapSummary {
  PcapStats stats;
  size_t complete_sweeps = 0, partial_sweeps = 0;
  double rotation_hz = 0.0;  // from the lidar clock between the first and last split crossing
  size_t min_points = 0, max_points = 0;  // per complete sweep
};
PcapSummary summarize_vlp16_pcap(const std::filesystem::path& pcap, const PcapOptions& options);

std::string return_mode_name(uint8_t mode);  // "strongest", "last", "dual", "unknown (0x..)"
std::string product_name(uint8_t id);        // "VLP-16", "HDL-32E", ...

}  // namespace wearmap
