#pragma once
// Any input wearmap can georeference, opened as one sweep stream per LiDAR plus IMU and truth:
// a dataset folder (DATASET.md), a plain folder of PCD sweeps, a VLP-16 pcap, or a ROS1 bag.
#include <filesystem>
#include <memory>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "wearmap/core/point_cloud.hpp"
#include "wearmap/core/trajectory.hpp"
#include "wearmap/io/dataset.hpp"

namespace wearmap {

struct Sweep {
  size_t index = 0;    // 0-based sweep number within its stream
  double t = 0.0;      // timestamp of the sweep's first point, seconds
  PointCloud cloud;    // sensor frame; cloud.time = seconds from t (when the source has times)
  std::string source;  // file (and packet / message) it came from, for error messages
};

class SweepStream {
 public:
  virtual ~SweepStream() = default;
  // Reads the next sweep; false at the end. Throws wearmap::Error on bad data.
  virtual bool next(Sweep& out) = 0;
  virtual size_t size_hint() const { return 0; }  // number of sweeps when known, else 0
};

struct RecordingOptions {
  std::optional<std::filesystem::path> rig_path;  // overrides / supplies rig.yaml
  std::optional<std::filesystem::path> imu_path;  // imu.csv for a pcap
  std::string lidar_topic, imu_topic;             // bag topics (auto when unique)
  int pcap_port = 2368;
  double split_azimuth_deg = 0.0;  // pcap: a sweep starts when the azimuth crosses this
  std::string return_mode = "strongest";  // pcap dual-return data: strongest | last | dual
  int num_threads = 1;  // >= 2: a dataset's ground truth and reference are read beside its IMU file
};

struct Recording {
  std::string kind;  // "dataset", "pcd-folder", "pcap", "bag"
  std::filesystem::path source;
  Rig rig;
  std::vector<std::unique_ptr<SweepStream>> lidars;  // same order as rig.lidars (missing dirs skipped)
  std::vector<ImuSample> imu;                        // empty when none
  std::optional<Trajectory> groundtruth;             // T_world_body
  std::vector<ReferenceDistance> reference;
  std::vector<std::string> warnings;  // counted skips and fallbacks the caller should print
};

Recording open_recording(const std::filesystem::path& input, const RecordingOptions& options = {});

}  // namespace wearmap

namespace wearmap {
// `wearmap info` for recordings: describes a .pcap (packets, sweeps, rate, return mode) or a .bag
// (topics, types, counts, durations). Returns false when the path is not such a recording.
bool describe_recording(const std::filesystem::path& input, std::ostream& out);
}  // namespace wearmap
