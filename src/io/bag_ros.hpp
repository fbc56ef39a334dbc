#pragma once
// Internal (WEARMAP_WITH_ROS only): ROS1 bags through Debian's rosbag_storage: topics, the
// PointCloud2 sweep stream and the Imu samples.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "wearmap/io/dataset.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/io/velodyne.hpp"

namespace rosbag {
class Bag;
class MessageInstance;
}

namespace wearmap::detail {

inline constexpr const char* kPointCloud2Type = "sensor_msgs/PointCloud2";
inline constexpr const char* kImuType = "sensor_msgs/Imu";
inline constexpr const char* kVelodyneScanType = "velodyne_msgs/VelodyneScan";  // raw packets (velodyne_driver)
// pick_topic's type for a lidar topic: either of the two above.
inline constexpr const char* kLidarTypes = "sensor_msgs/PointCloud2 or velodyne_msgs/VelodyneScan";
bool is_lidar_type(const std::string& type);
struct BagTopic;
// A driver often records both the packets and the points of one sensor: of several lidar topics,
// the only PointCloud2 one (the driver's own decoding), else all of them.
std::vector<std::string> prefer_clouds(const std::vector<std::string>& names, const std::vector<BagTopic>& topics);

struct BagTopic {
  std::string name, type;
  size_t messages = 0;
  double begin = 0.0, end = 0.0;  // receive times (bag record times), s since epoch
};

// Opens a bag for reading; throws wearmap::Error naming the file (not a bag, truncated, unindexed).
std::shared_ptr<rosbag::Bag> open_bag(const std::filesystem::path& path);
std::vector<BagTopic> bag_topics(const rosbag::Bag& bag);

// The topic to read: `wanted` when given (it must exist with `type`), else the only topic of that
// type (kLidarTypes: of either lidar type). Returns "" when optional and the bag has none. Throws listing the topics otherwise.
std::string pick_topic(const std::filesystem::path& path, const std::vector<BagTopic>& topics,
                       const std::string& wanted, const std::string& type, bool optional);

struct BagSweepOptions {
  bool report_warnings = false;  // NaN points dropped, empty sweeps skipped (stderr, at the end)
  // Each message a slice of a rotation (a driver publishing one PointCloud2 per packet): the
  // slices are joined into whole rotations (SliceAssembler), split at split_azimuth_deg.
  bool slices = false;
  double split_azimuth_deg = 0.0;
  size_t sweeps_hint = 0;  // size_hint() with slices
};

// Sweeps of one PointCloud2 topic, streamed message by message. Sweep::t = header stamp + the
// smallest per-point time (so cloud.time starts at 0); without per-point times, the stamp. With
// slices, a point without a time of its own is at its message's stamp.
std::unique_ptr<SweepStream> open_bag_sweeps(std::shared_ptr<rosbag::Bag> bag, const std::filesystem::path& path,
                                             const std::string& topic, const BagSweepOptions& options);

// A topic faster than this (messages per second) holds slices of rotations: spinning LiDARs turn
// at 5-20 Hz.
inline constexpr double kSliceTopicHz = 30.0;

// Sweeps of one VelodyneScan topic: its packets decoded as VLP-16 data and split into rotations
// as a pcap's are (SweepSplitter; the partial rotations at both ends dropped). Times: the lidar
// clock (the packets' time past the hour) anchored at the first packet's stamp.
std::unique_ptr<SweepStream> open_bag_packet_sweeps(std::shared_ptr<rosbag::Bag> bag, const std::filesystem::path& path,
                                                    const std::string& topic, const VelodyneConfig& config,
                                                    bool report_warnings, size_t sweeps_hint);

// The serialized message, after checking its type and definition (md5) are the expected ones;
// throws wearmap::Error(where, ...) otherwise.
void message_bytes(const rosbag::MessageInstance& m, const char* type, const char* md5, const std::string& where,
                   std::vector<uint8_t>& buf);
// The serialized message of any type, unchecked.
void raw_message_bytes(const rosbag::MessageInstance& m, std::vector<uint8_t>& buf);

struct ImuReadStats {
  size_t messages = 0, no_orientation = 0, non_finite = 0, duplicate_stamps = 0;
  std::vector<std::string> warnings(const std::string& topic) const;
};
// Imu messages ordered by header stamp; messages without orientation (orientation_covariance[0]
// == -1), with NaN / zero quaternions or a repeated stamp are skipped and counted.
std::vector<ImuSample> read_bag_imu(const rosbag::Bag& bag, const std::string& topic, ImuReadStats& stats);

}  // namespace wearmap::detail
