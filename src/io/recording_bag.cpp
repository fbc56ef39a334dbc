// A ROS1 bag as a Recording (kind "bag") and its description for `wearmap info`.
#ifdef WEARMAP_WITH_ROS
#include <rosbag/bag.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "bag_ros.hpp"
#include "bag_scan.hpp"
#include "bag_tf.hpp"
#include "recording_internal.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::detail {

namespace {
std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

const BagTopic* find_topic(const std::vector<BagTopic>& topics, const std::string& name) {
  for (const auto& t : topics)
    if (t.name == name) return &t;
  return nullptr;
}

double topic_hz(const BagTopic& t) { return t.messages > 1 && t.end > t.begin ? (t.messages - 1) / (t.end - t.begin) : 0.0; }

// The lidar topic (PointCloud2 or VelodyneScan) of rig lidar i: given (--lidar-topic's i-th entry,
// else the rig's `topic:`), else the one untaken topic whose name holds the lidar's name, else
// (first lidar) the only one.
// "" when a further lidar has none: it is left out, with a warning.
std::string lidar_topic(const std::filesystem::path& path, const std::vector<BagTopic>& topics, const Rig& rig,
                        size_t i, const std::string& given, const std::vector<std::string>& taken) {
  if (!given.empty()) return pick_topic(path, topics, given, kLidarTypes, false);
  std::vector<std::string> free, named;
  for (const auto& t : topics) {
    if (!is_lidar_type(t.type) || std::find(taken.begin(), taken.end(), t.name) != taken.end()) continue;
    free.push_back(t.name);
    if (rig.lidars.size() > 1 && lower(t.name).find(lower(rig.lidars[i].name)) != std::string::npos)
      named.push_back(t.name);
  }
  named = prefer_clouds(named, topics);
  if (named.size() == 1) return named[0];
  if (i > 0) return "";
  if (rig.lidars.size() == 1 || prefer_clouds(free, topics).size() == 1)
    return pick_topic(path, topics, "", kLidarTypes, false);
  throw Error(path.string(), "several lidar topics (" + std::string(kLidarTypes) + ") and none named after rig lidar '" +
                                 rig.lidars[0].name +
                                 "': give each rig lidar a `topic:` in rig.yaml, or choose one with --lidar-topic");
}

// Rotations per second of a stream, from its first two sweeps (0 when it has fewer).
double peek_rotation_hz(SweepStream& s) {
  Sweep a, b;
  return s.next(a) && s.next(b) && b.t > a.t ? 1.0 / (b.t - a.t) : 0.0;
}

// The sweeps of one lidar topic (report: the counted skips on stderr at its end).
std::unique_ptr<SweepStream> lidar_stream(std::shared_ptr<rosbag::Bag> bag, const std::filesystem::path& path,
                                          const BagTopic& t, const RecordingOptions& options, bool report,
                                          size_t sweeps_hint) {
  if (t.type == kVelodyneScanType) {
    VelodyneConfig c;
    c.split_azimuth_deg = options.split_azimuth_deg;
    c.returns = return_selection_from_string(options.return_mode);
    return open_bag_packet_sweeps(std::move(bag), path, t.name, c, report, sweeps_hint);
  }
  BagSweepOptions o;
  o.report_warnings = report;
  o.slices = topic_hz(t) > kSliceTopicHz;
  o.split_azimuth_deg = options.split_azimuth_deg;
  o.sweeps_hint = sweeps_hint;
  return open_bag_sweeps(std::move(bag), path, t.name, o);
}
}  // namespace

Recording open_bag_recording(const std::filesystem::path& path, const RecordingOptions& options) {
  Recording rec;
  rec.kind = "bag";
  rec.source = path;
  auto bag = open_bag(path);
  const auto topics = bag_topics(*bag);
  // An imu.csv given on the command line replaces the bag's Imu topic.
  const std::string imu = options.imu_path ? "" : pick_topic(path, topics, options.imu_topic, kImuType, true);
  const std::vector<std::string> given = split_commas(options.lidar_topic);
  if (options.rig_path) {
    rec.rig = read_rig(*options.rig_path);
    if (rec.rig.lidars.empty()) throw Error(options.rig_path->string(), "the rig has no lidar");
  } else if (auto tf = rig_from_static_tf(*bag, path, topics, given, imu)) {
    rec.rig = *tf;
    std::string names;
    for (const auto& l : rec.rig.lidars) names += (names.empty() ? "" : ", ") + l.name + " (" + l.topic + ")";
    rec.warnings.push_back(path.string() + ": no --rig: the rig from the bag's /tf_static: body frame '" +
                           rec.rig.body_frame + "', lidar(s) " + names + (rec.rig.imu ? ", imu" : ", no imu frame"));
  } else {
    rec.rig = default_rig();
  }
  if (given.size() > rec.rig.lidars.size())
    throw usage_error("--lidar-topic", std::to_string(given.size()) + " topics for " +
                                           std::to_string(rec.rig.lidars.size()) + " rig lidar(s)");
  std::vector<std::string> chosen;
  std::vector<LidarConfig> kept;
  for (size_t i = 0; i < rec.rig.lidars.size(); ++i) {
    LidarConfig lidar = rec.rig.lidars[i];
    const std::string topic = lidar_topic(path, topics, rec.rig, i, i < given.size() ? given[i] : lidar.topic, chosen);
    if (topic.empty()) {
      rec.warnings.push_back(path.string() + ": rig lidar '" + lidar.name +
                             "' has no lidar topic (give it a `topic:` in rig.yaml); reading " +
                             std::to_string(chosen.size()) + " lidar topic(s): " + chosen[0] +
                             (chosen.size() > 1 ? ", ..." : ""));
      continue;
    }
    chosen.push_back(topic);
    lidar.topic = topic;
    const BagTopic& t = *find_topic(topics, topic);
    // Packets and slices: the rate of the rotations they make up; whole sweeps: the message rate.
    const bool joined = t.type == kVelodyneScanType || topic_hz(t) > kSliceTopicHz;
    // (The peek reads the shared Bag: opening another one scans every record header of the file.)
    const double rate = joined ? peek_rotation_hz(*lidar_stream(bag, path, t, options, false, 0)) : topic_hz(t);
    const size_t hint = joined && rate > 0 ? static_cast<size_t>(std::floor((t.end - t.begin) * rate)) : 0;
    if (!options.rig_path && rate > 0) {
      lidar.rate_hz = std::round(10.0 * rate) / 10.0;
    } else if (rate > 0 && std::abs(rate - lidar.rate_hz) > 0.2 * lidar.rate_hz) {
      rec.warnings.push_back(path.string() + ": " + topic + " turns at " + fixed(rate, 1) + " Hz, the rig says " +
                             fixed(lidar.rate_hz, 1) + " Hz");
    }
    // Each lidar on a Bag of its own: a Bag caches one decompressed chunk, which two topics read
    // in turn would take from each other.
    rec.lidars.push_back(lidar_stream(i == 0 ? bag : open_bag(path), path, t, options, true, hint));
    kept.push_back(lidar);
  }
  rec.rig.lidars = kept;
  if (options.imu_path) {
    rec.imu = read_imu_csv(*options.imu_path);
  } else if (!imu.empty()) {
    ImuReadStats st;
    rec.imu = read_bag_imu(*bag, imu, st);
    for (auto& w : st.warnings(imu)) rec.warnings.push_back(path.string() + ": " + w);
  }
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
      if (t.type == kPointCloud2Type && topic_hz(t) > kSliceTopicHz) out << ", slices of rotations (joined into sweeps)";
      if (t.type == kVelodyneScanType) out << ", raw packets (decoded as VLP-16)";
    }
    out << "\n";
  }
  for (const auto* type : {kLidarTypes, kImuType}) {
    try {
      const std::string picked = pick_topic(path, topics, "", type, true);
      out << "  " << (type == kImuType ? "imu:   " : "lidar: ") << "     " << (picked.empty() ? "(none)" : picked) << "\n";
    } catch (const Error& e) {
      out << "  " << (type == kImuType ? "imu:   " : "lidar: ") << "     ambiguous: " << e.reason() << "\n";
    }
  }
  std::string imu;
  try {
    imu = pick_topic(path, topics, "", kImuType, true);
  } catch (const Error&) {
  }
  if (const auto rig = rig_from_static_tf(*bag, path, topics, {}, imu)) {
    out << "  rig (tf_static): body frame '" << rig->body_frame << "'\n";
    for (const auto& l : rig->lidars) {
      const Eigen::Vector3d t = l.T_body_sensor.translation();
      out << "    lidar " << l.name << " (" << l.topic << ") at " << fixed(t.x(), 3) << " " << fixed(t.y(), 3) << " "
          << fixed(t.z(), 3) << " m, spin axis tilted "
          << fixed(std::acos(std::clamp(std::abs(l.T_body_sensor.linear()(2, 2)), 0.0, 1.0)) * 180.0 / M_PI, 1)
          << " deg\n";
    }
    out << "    imu " << (rig->imu ? "in the tree" : "(its frame is not in the tree)") << "\n";
  }
}

}  // namespace wearmap::detail
#endif  // WEARMAP_WITH_ROS
