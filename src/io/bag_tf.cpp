// A rig from a bag's static transforms (/tf_static) when no rig.yaml is given.
#ifdef WEARMAP_WITH_ROS
#include "bag_tf.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "bag_msgs.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::detail {

namespace {
std::string frame_name(std::string f) {  // tf1 wrote "/base_link"
  while (!f.empty() && f.front() == '/') f.erase(f.begin());
  return f;
}

// child -> (parent, T_parent_child)
using TfTree = std::map<std::string, std::pair<std::string, Eigen::Isometry3d>>;

TfTree read_static_tf(const rosbag::Bag& bag, const std::filesystem::path& path) {
  TfTree tree;
  rosbag::View view(bag, rosbag::TopicQuery(std::string("/tf_static")));
  std::vector<uint8_t> buf;
  std::vector<TfTransform> transforms;
  size_t k = 0;
  for (const rosbag::MessageInstance& m : view) {
    const std::string where = path.string() + " /tf_static message " + std::to_string(k++);
    try {
      message_bytes(m, kTfMessageType, kTfMessageMd5, where, buf);
      transforms.clear();
      parse_tf_message(buf, transforms);
    } catch (const Error& e) {
      throw Error(where, e.reason());
    }
    for (const auto& t : transforms) {
      Eigen::Quaterniond q(t.rotation_xyzw[3], t.rotation_xyzw[0], t.rotation_xyzw[1], t.rotation_xyzw[2]);
      if (!t.translation.allFinite() || !q.coeffs().allFinite() || q.norm() < 0.5)
        throw Error(where, "transform " + t.parent + " -> " + t.child + " is not finite or has a zero quaternion");
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = q.normalized().toRotationMatrix();
      T.translation() = t.translation;
      tree[frame_name(t.child)] = {frame_name(t.parent), T};
    }
  }
  return tree;
}

// (root, T_root_frame): up the tree from frame (the root itself: identity); nullopt when the
// frame is not in the tree or the tree has a cycle.
std::optional<std::pair<std::string, Eigen::Isometry3d>> to_root(const TfTree& tree, const std::string& frame) {
  if (!tree.count(frame)) {  // the root itself (a parent, no child), or not in the tree
    for (const auto& [child, link] : tree)
      if (link.first == frame) return std::make_pair(frame, Eigen::Isometry3d(Eigen::Isometry3d::Identity()));
    return std::nullopt;
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  std::string f = frame;
  for (size_t depth = 0; depth <= tree.size(); ++depth) {
    const auto it = tree.find(f);
    if (it == tree.end()) return std::make_pair(f, T);
    T = it->second.second * T;
    f = it->second.first;
  }
  return std::nullopt;
}

// The frame_id of a topic's first message (its header), "" when it has none.
std::string topic_frame(const rosbag::Bag& bag, const BagTopic& t) {
  rosbag::View view(bag, rosbag::TopicQuery(t.name));
  for (const rosbag::MessageInstance& m : view) {
    std::vector<uint8_t> buf;
    raw_message_bytes(m, buf);
    try {
      return frame_name(parse_header(buf).frame_id);
    } catch (const Error&) {
      return "";
    }
  }
  return "";
}
}  // namespace

std::optional<Rig> rig_from_static_tf(const rosbag::Bag& bag, const std::filesystem::path& path,
                                      const std::vector<BagTopic>& topics, const std::vector<std::string>& lidar_topics,
                                      const std::string& imu_topic) {
  const TfTree tree = read_static_tf(bag, path);
  if (tree.empty()) return std::nullopt;
  // The candidate lidar topics: those given, else all, one per frame (a sensor's points before its packets).
  std::vector<std::pair<std::string, std::string>> lidars;  // (frame, topic)
  for (const auto& t : topics) {
    const bool given = std::find(lidar_topics.begin(), lidar_topics.end(), t.name) != lidar_topics.end();
    if (!(lidar_topics.empty() ? is_lidar_type(t.type) : given)) continue;
    const std::string frame = topic_frame(bag, t);
    auto same = std::find_if(lidars.begin(), lidars.end(), [&](const auto& l) { return l.first == frame; });
    if (same == lidars.end()) lidars.emplace_back(frame, t.name);
    else if (t.type == kPointCloud2Type) same->second = t.name;
  }
  Rig rig;
  std::string root;
  for (const auto& [frame, topic] : lidars) {
    const auto chain = to_root(tree, frame);
    if (!chain || (!root.empty() && chain->first != root)) continue;
    root = chain->first;
    LidarConfig l;
    l.name = frame;
    l.dir = rig.lidars.empty() ? "lidar" : "lidar" + std::to_string(rig.lidars.size() + 1);
    l.topic = topic;
    l.T_body_sensor = chain->second;
    rig.lidars.push_back(l);
  }
  if (rig.lidars.empty()) return std::nullopt;
  if (!lidar_topics.empty()) {  // in the order given
    std::vector<LidarConfig> ordered;
    for (const auto& name : lidar_topics)
      for (const auto& l : rig.lidars)
        if (l.topic == name) ordered.push_back(l);
    rig.lidars = ordered;
  } else {
    // The registering lidar first: the one whose spin axis is the most upright in the body frame
    // (a backpack's horizontal VLP-16, not the inclined one).
    std::stable_sort(rig.lidars.begin(), rig.lidars.end(), [](const LidarConfig& a, const LidarConfig& b) {
      return std::abs(a.T_body_sensor.linear()(2, 2)) > std::abs(b.T_body_sensor.linear()(2, 2));
    });
  }
  rig.body_frame = root;
  if (!imu_topic.empty()) {
    for (const auto& t : topics)
      if (t.name == imu_topic)
        if (const auto chain = to_root(tree, topic_frame(bag, t)); chain && chain->first == root) {
          ImuConfig imu;
          imu.T_body_sensor = chain->second;
          rig.imu = imu;
        }

  }
  return rig;
}

}  // namespace wearmap::detail
#endif  // WEARMAP_WITH_ROS
