// rig.yaml (DATASET.md): sensors and their extrinsics. Strict: unknown keys are errors naming the key.
#include <cmath>
#include <iomanip>
#include <sstream>

#include "wearmap/core/atomic_file.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/io/dataset.hpp"
#include "yaml_util.hpp"

namespace wearmap {
using detail::check_keys;
using detail::get_double;
using detail::get_pose;
using detail::yaml_where;

Rig default_rig() {
  Rig rig;
  rig.lidars.push_back(LidarConfig{});
  return rig;
}

Rig read_rig(const std::filesystem::path& path) {
  const std::string file = path.string();
  YAML::Node root = detail::load_yaml_file(file);
  if (!root || root.IsNull()) throw Error(file, "empty rig file");
  check_keys(file, root, {"body_frame", "lidars", "imu", "initial_pose"}, "rig");
  Rig rig;
  try {
    if (root["body_frame"]) rig.body_frame = root["body_frame"].as<std::string>();
    const YAML::Node lidars = root["lidars"];
    if (!lidars || !lidars.IsSequence() || lidars.size() == 0)
      throw Error(file, "rig needs a non-empty list 'lidars'");
    for (const auto& l : lidars) {
      check_keys(file, l, {"name", "dir", "model", "rate_hz", "T_body_sensor", "topic", "port"}, "lidars entry");
      LidarConfig c;
      c.name = l["name"] ? l["name"].as<std::string>() : "lidar" + std::to_string(rig.lidars.size() + 1);
      c.dir = l["dir"] ? l["dir"].as<std::string>() : (rig.lidars.empty() ? "lidar" : "lidar" + std::to_string(rig.lidars.size() + 1));
      if (l["model"]) c.model = l["model"].as<std::string>();
      if (l["rate_hz"]) c.rate_hz = get_double(file, l["rate_hz"], "rate_hz");
      if (!(c.rate_hz > 0)) throw Error(yaml_where(file, l), "rate_hz must be > 0");
      if (l["topic"]) c.topic = l["topic"].as<std::string>();
      if (l["port"]) {
        const double port = get_double(file, l["port"], "port");
        if (!(port >= 1 && port <= 65535) || port != std::floor(port))
          throw Error(yaml_where(file, l["port"]), "port must be a UDP port 1..65535");
        c.port = static_cast<int>(port);
      }
      if (!l["T_body_sensor"]) throw Error(yaml_where(file, l), "lidar '" + c.name + "' has no T_body_sensor (missing extrinsic)");
      c.T_body_sensor = get_pose(file, l["T_body_sensor"], "T_body_sensor");
      rig.lidars.push_back(c);
    }
    if (const YAML::Node imu = root["imu"]) {
      check_keys(file, imu, {"T_body_sensor", "roll_pitch_stddev_deg", "heading_stddev_deg"}, "imu");
      ImuConfig c;
      if (!imu["T_body_sensor"]) throw Error(yaml_where(file, imu), "imu has no T_body_sensor (missing extrinsic)");
      c.T_body_sensor = get_pose(file, imu["T_body_sensor"], "imu.T_body_sensor");
      if (imu["roll_pitch_stddev_deg"]) c.roll_pitch_stddev_deg = get_double(file, imu["roll_pitch_stddev_deg"], "roll_pitch_stddev_deg");
      if (imu["heading_stddev_deg"]) c.heading_stddev_deg = get_double(file, imu["heading_stddev_deg"], "heading_stddev_deg");
      rig.imu = c;
    }
    if (const YAML::Node ip = root["initial_pose"]) rig.initial_pose = get_pose(file, ip, "initial_pose");
  } catch (const YAML::Exception& e) {
    throw Error(file + ":" + std::to_string(e.mark.line + 1), e.msg);
  }
  return rig;
}

namespace {
std::string pose_yaml(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d t = T.translation();
  const Eigen::Vector3d rpy = rpy_from_rotation(T.linear()) * (180.0 / M_PI);
  std::ostringstream s;
  s << std::setprecision(12) << "{xyz: [" << t.x() << ", " << t.y() << ", " << t.z() << "], rpy_deg: [" << rpy.x()
    << ", " << rpy.y() << ", " << rpy.z() << "]}";
  return s.str();
}
}  // namespace

void write_rig(const std::filesystem::path& path, const Rig& rig) {
  std::ostringstream s;
  s << std::setprecision(12);
  s << "body_frame: " << rig.body_frame << "\nlidars:\n";
  for (const auto& l : rig.lidars) {
    s << "  - name: " << l.name << "\n    dir: " << l.dir << "\n    model: " << l.model << "\n    rate_hz: " << l.rate_hz
      << "\n    T_body_sensor: " << pose_yaml(l.T_body_sensor) << "\n";
    if (!l.topic.empty()) s << "    topic: " << l.topic << "\n";
    if (l.port) s << "    port: " << l.port << "\n";
  }
  if (rig.imu) {
    s << "imu:\n  T_body_sensor: " << pose_yaml(rig.imu->T_body_sensor) << "\n  roll_pitch_stddev_deg: "
      << rig.imu->roll_pitch_stddev_deg << "\n  heading_stddev_deg: " << rig.imu->heading_stddev_deg << "\n";
  }
  if (rig.initial_pose) {
    const Eigen::Vector3d t = rig.initial_pose->translation();
    const Eigen::Vector3d rpy = rpy_from_rotation(rig.initial_pose->linear()) * (180.0 / M_PI);
    s << "initial_pose:\n  xyz: [" << t.x() << ", " << t.y() << ", " << t.z() << "]\n  rpy_deg: [" << rpy.x() << ", "
      << rpy.y() << ", " << rpy.z() << "]\n";
  }
  write_file_atomic(path, s.str());
}

}  // namespace wearmap
