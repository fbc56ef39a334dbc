#pragma once
// The dataset contract of ../shared/DATASET.md: rig.yaml, lidar/ + times.txt, lidar2/, imu.csv,
// groundtruth.tum, reference.yaml. Readers validate (unknown YAML keys are errors naming the key),
// writers are atomic.
#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace wearmap {

struct LidarConfig {
  std::string name = "lidar";
  std::string dir = "lidar";
  std::string model = "VLP-16";
  double rate_hz = 10.0;
  Eigen::Isometry3d T_body_sensor = Eigen::Isometry3d::Identity();
  std::string topic;  // ROS bag input: the lidar's PointCloud2 topic ("" = found by name or the only one)
  int port = 0;       // pcap input: the lidar's UDP data port (0 = --port, 2368)
};

struct ImuConfig {
  Eigen::Isometry3d T_body_sensor = Eigen::Isometry3d::Identity();
  double roll_pitch_stddev_deg = 0.2;
  double heading_stddev_deg = 0.2;
};

struct Rig {
  std::string body_frame = "body";
  std::vector<LidarConfig> lidars;
  std::optional<ImuConfig> imu;
  std::optional<Eigen::Isometry3d> initial_pose;  // T_world_body at the first sweep
};

Rig read_rig(const std::filesystem::path& path);
void write_rig(const std::filesystem::path& path, const Rig& rig);
// A rig with one lidar (dir "lidar", identity extrinsic) for inputs that carry none.
Rig default_rig();

struct ImuSample {
  double t = 0.0;  // seconds, lidar clock
  Eigen::Quaterniond q_ground_imu = Eigen::Quaterniond::Identity();  // orientation of IMU in ground (z up)
  bool has_rates = false;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // rad/s, IMU frame
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // m/s^2, IMU frame
};

// Throws naming file:line for bad rows, NaN quaternions, non-increasing times.
std::vector<ImuSample> read_imu_csv(const std::filesystem::path& path);
void write_imu_csv(const std::filesystem::path& path, const std::vector<ImuSample>& samples);

struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};

struct ReferenceDistance {
  std::string name;
  double value_m = 0.0;
  std::array<Box, 2> between;  // two planar surfaces, each enclosed by an axis-aligned world box
};

std::vector<ReferenceDistance> read_reference(const std::filesystem::path& path);
void write_reference(const std::filesystem::path& path, const std::vector<ReferenceDistance>& refs);

// times.txt: one timestamp (s) per line; must be strictly increasing.
std::vector<double> read_times(const std::filesystem::path& path);
void write_times(const std::filesystem::path& path, const std::vector<double>& times);

// Sweep files of a lidar folder (.pcd/.ply/.bin/.las/.csv), in natural name order (2 before 10).
std::vector<std::filesystem::path> list_sweep_files(const std::filesystem::path& dir);

}  // namespace wearmap
