#pragma once
// Internal: ROS1 serialized sensor_msgs/PointCloud2, sensor_msgs/Imu, velodyne_msgs/VelodyneScan
// and tf2_msgs/TFMessage, decoded directly from the message bytes a bag stores (ROS
// serialization: little endian, uint32-length-prefixed strings and arrays). Decoding them here, rather than through the generated sensor_msgs headers, keeps the
// ROS message headers (which do not compile as C++20) out of wearmap.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "wearmap/io/bag.hpp"

namespace wearmap::detail {

// md5sums of the message definitions (as rosbag records them per connection).
inline constexpr const char* kPointCloud2Md5 = "1158d486dd51d683ce2f1be655c3c181";
inline constexpr const char* kImuMd5 = "6a62c6daae103f4ff57a132d6f95cec2";
inline constexpr const char* kVelodyneScanMd5 = "50804fc9533a0e579e6322c04ae70566";
inline constexpr const char* kTfMessageMd5 = "94810edda583a504dfda3829e70d7eec";

struct RosHeader {
  uint32_t seq = 0, sec = 0, nsec = 0;
  std::string frame_id;
  double stamp() const { return sec + nsec * 1e-9; }
};

// Fills header and view (view.data points into bytes). Throws wearmap::Error("", reason) when the
// bytes end early or hold more than the message.
void parse_pointcloud2(const std::vector<uint8_t>& bytes, RosHeader& header, Cloud2View& view);

struct ImuMessage {
  RosHeader header;
  Eigen::Vector4d orientation_xyzw = Eigen::Vector4d::Zero();
  std::array<double, 9> orientation_covariance{}, angular_velocity_covariance{}, linear_acceleration_covariance{};
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero(), linear_acceleration = Eigen::Vector3d::Zero();
};
void parse_imu(const std::vector<uint8_t>& bytes, ImuMessage& out);

// velodyne_msgs/VelodyneScan: the header, then VelodynePacket[] (time stamp, uint8[1206] data).
struct VelodynePacketRef {
  double stamp = 0.0;
  const uint8_t* data = nullptr;  // 1206 bytes, in the message buffer
};
inline constexpr size_t kVelodyneScanPacketBytes = 1206;
// tf2_msgs/TFMessage: geometry_msgs/TransformStamped[] (header, child_frame_id, translation,
// rotation x y z w): T_parent_child, parent = header.frame_id.
struct TfTransform {
  std::string parent, child;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector4d rotation_xyzw = Eigen::Vector4d(0, 0, 0, 1);
};
void parse_tf_message(const std::vector<uint8_t>& bytes, std::vector<TfTransform>& out);

// The header of any message that begins with one (all stamped messages do).
RosHeader parse_header(const std::vector<uint8_t>& bytes);

void parse_velodyne_scan(const std::vector<uint8_t>& bytes, RosHeader& header, std::vector<VelodynePacketRef>& packets);

}  // namespace wearmap::detail
