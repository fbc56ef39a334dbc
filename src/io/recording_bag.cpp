// A ROS1 bag as a Recording (kind "bag") and its description for `wearmap info`.
#ifdef WEARMAP_WITH_ROS
#include <rosbag/bag.h>

#include <iomanip>
#include <ostream>
#include <sstream>

#include "bag_ros.hpp"
#include "bag_scan.hpp"
#include "recording_internal.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::detail {

namespace {
std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}
}  // namespace

Recording open_bag_recording(const std::filesystem::path& path, const RecordingOptions& options) {
  Recording rec;
  rec.kind = "bag";
  rec.source = path;
  auto bag = open_bag(path);
  const auto topics = bag_topics(*bag);
  const std::string lidar = pick_topic(path, topics, options.lidar_topic, kPointCloud2Type, false);
  // An imu.csv given on the command line replaces the bag's Imu topic.
  const std::string imu = options.imu_path ? "" : pick_topic(path, topics, options.imu_topic, kImuType, true);
  rec.rig = options.rig_path ? read_rig(*options.rig_path) : default_rig();
  if (rec.rig.lidars.empty()) throw Error(options.rig_path->string(), "the rig has no lidar");
  if (rec.rig.lidars.size() > 1) {
    rec.warnings.push_back(path.string() + ": reading one lidar topic (" + lidar + ") as rig lidar '" +
                           rec.rig.lidars[0].name + "'; the other rig lidars are ignored");
    rec.rig.lidars.resize(1);
  }
  if (!options.rig_path) {
    for (const auto& t : topics)
      if (t.name == lidar && t.messages > 1 && t.end > t.begin)
        rec.rig.lidars[0].rate_hz = std::round(10.0 * (t.messages - 1) / (t.end - t.begin)) / 10.0;
  }
  if (options.imu_path) {
    rec.imu = read_imu_csv(*options.imu_path);
  } else if (!imu.empty()) {
    ImuReadStats st;
    rec.imu = read_bag_imu(*bag, imu, st);
    for (auto& w : st.warnings(imu)) rec.warnings.push_back(path.string() + ": " + w);
  }
  rec.lidars.push_back(open_bag_sweeps(bag, path, lidar, true));
  return rec;
}

void describe_bag(const std::filesystem::path& path, std::ostream& out) {
  const BagChunkSummary chunks = scan_bag_chunks(path);
  auto bag = open_bag(path);
  const auto topics = bag_topics(*bag);
  double begin = 0, end = 0;
  size_t total = 0;
  for (const auto& t : topics) {
    if (t.messages == 0) continue;
    if (total == 0 || t.begin < begin) begin = t.begin;
    if (total == 0 || t.end > end) end = t.end;
    total += t.messages;
  }
  out << path.string() << ": ROS bag v" << chunks.version << ", " << total << " messages on " << topics.size()
      << " topic(s)\n"
      << "  time:        " << fixed(begin, 6) << " .. " << fixed(end, 6) << " (" << fixed(end - begin, 3) << " s)\n"
      << "  compression:";
  if (chunks.chunks.empty()) out << " no chunks";
  for (const auto& [kind, n] : chunks.chunks) out << " " << kind << " x" << n;
  if (chunks.uncompressed_bytes > 0)
    out << " (" << chunks.compressed_bytes << " / " << chunks.uncompressed_bytes << " bytes)";
  out << (chunks.complete ? "" : " [file ends inside a record]") << "\n";
  for (const auto& t : topics) {
    out << "  topic " << t.name << " [" << t.type << "]: " << t.messages << " messages";
    if (t.messages > 1) {
      const double span = t.end - t.begin;
      out << " over " << fixed(span, 3) << " s";
      if (span > 0) out << " (" << fixed((t.messages - 1) / span, 2) << " Hz)";
    }
    out << "\n";
  }
  for (const auto* type : {kPointCloud2Type, kImuType}) {
    try {
      const std::string picked = pick_topic(path, topics, "", type, true);
      out << "  " << (type == kImuType ? "imu:   " : "lidar: ") << "     " << (picked.empty() ? "(none)" : picked) << "\n";
    } catch (const Error& e) {
      out << "  " << (type == kImuType ? "imu:   " : "lidar: ") << "     ambiguous: " << e.reason() << "\n";
    }
  }
}

}  // namespace wearmap::detail
#endif  // WEARMAP_WITH_ROS
