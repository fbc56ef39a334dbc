#pragma once
// Internal (WEARMAP_WITH_ROS only): a rig from a bag's /tf_static (tf2_msgs/TFMessage).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bag_ros.hpp"
#include "wearmap/io/dataset.hpp"

namespace wearmap::detail {

inline constexpr const char* kTfMessageType = "tf2_msgs/TFMessage";

// The rig the static transforms describe: one lidar per lidar topic (lidar_topics when given, in
// that order, else every one, a sensor's PointCloud2 before its packets) whose frame_id is in the
// transform tree, named after the frame, T_body_sensor up to the tree's root (the body frame);
// unless given, the lidar with the most upright spin axis first (it registers). The IMU (its
// topic's frame) when in the same tree. nullopt when the bag has no /tf_static or none of its
// lidar frames is in it. Throws wearmap::Error naming the message for a damaged or non-finite one.
std::optional<Rig> rig_from_static_tf(const rosbag::Bag& bag, const std::filesystem::path& path,
                                      const std::vector<BagTopic>& topics, const std::vector<std::string>& lidar_topics,
                                      const std::string& imu_topic);

}  // namespace wearmap::detail
