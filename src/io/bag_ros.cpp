// ROS1 bags through rosbag_storage: topics, PointCloud2 sweeps, Imu samples.
#ifdef WEARMAP_WITH_ROS
#include "bag_ros.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>

#include "wearmap/core/error.hpp"
#include "bag_msgs.hpp"
#include "bag_scan.hpp"
#include "slice_assembler.hpp"
#include "wearmap/io/bag.hpp"

namespace wearmap::detail {

namespace {
std::string topic_list(const std::vector<BagTopic>& topics) {
  std::string s;
  for (const auto& t : topics) s += (s.empty() ? "" : ", ") + t.name + " [" + t.type + "]";
  return s.empty() ? "none" : s;
}

double stamp(const ros::Time& t) { return t.toSec(); }
}  // namespace

bool is_lidar_type(const std::string& type) { return type == kPointCloud2Type || type == kVelodyneScanType; }

std::vector<std::string> prefer_clouds(const std::vector<std::string>& names, const std::vector<BagTopic>& topics) {
  std::vector<std::string> clouds;
  for (const auto& n : names)
    for (const auto& t : topics)
      if (t.name == n && t.type == kPointCloud2Type) clouds.push_back(n);
  return clouds.size() == 1 ? clouds : names;
}

void message_bytes(const rosbag::MessageInstance& m, const char* type, const char* md5, const std::string& where,
                   std::vector<uint8_t>& buf) {
  if (m.getDataType() != type) throw Error(where, "holds a " + m.getDataType() + ", expected " + type);
  if (m.getMD5Sum() != md5) throw Error(where, std::string("has a different ") + type + " definition (md5 " + m.getMD5Sum() + ")");
  raw_message_bytes(m, buf);
}

void raw_message_bytes(const rosbag::MessageInstance& m, std::vector<uint8_t>& buf) {
  buf.resize(m.size());
  ros::serialization::OStream s(buf.data(), static_cast<uint32_t>(buf.size()));
  m.write(s);
}

std::shared_ptr<rosbag::Bag> open_bag(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path.string(), "no such bag file");
  // rosbag_storage allocates whatever record length the file declares (a damaged length of 4 GB
  // means a 4 GB allocation, found by fuzz_bag): check every record fits in the file first.
  bool complete = true;
  try {
    const BagChunkSummary scan = scan_bag_chunks(path);
    complete = scan.complete && scan.headers_ok && scan.version == "2.0";  // what the scan checked
  } catch (const Error& e) {  // rosbag must not parse it either ('#ROSBAG#ROSBAG V2.0' overflowed in it)
    throw Error(path.string(), "not a readable ROS1 bag: " + e.reason());
  }
  if (!complete)
    throw Error(path.string(), "not a readable ROS1 bag: damaged or truncated (a record or header field runs past its end)");
  auto bag = std::make_shared<rosbag::Bag>();
  try {
    bag->open(path.string(), rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw Error(path.string(), std::string("not a readable ROS1 bag: ") + e.what());
  }
  return bag;
}

std::vector<BagTopic> bag_topics(const rosbag::Bag& bag) {
  rosbag::View all(bag);
  std::map<std::string, BagTopic> by_name;
  for (const rosbag::ConnectionInfo* c : all.getConnections()) {
    BagTopic& t = by_name[c->topic];
    t.name = c->topic;
    if (t.type.empty()) t.type = c->datatype;
    else if (t.type != c->datatype) t.type += "|" + c->datatype;
  }
  std::vector<BagTopic> out;
  for (auto& [name, t] : by_name) {
    rosbag::View v(bag, rosbag::TopicQuery(name));
    t.messages = v.size();
    if (t.messages > 0) {
      t.begin = stamp(v.getBeginTime());
      t.end = stamp(v.getEndTime());
    }
    out.push_back(t);
  }
  return out;
}

std::string pick_topic(const std::filesystem::path& path, const std::vector<BagTopic>& topics,
                       const std::string& wanted, const std::string& type, bool optional) {
  const auto matches = [&type](const BagTopic& t) { return type == kLidarTypes ? is_lidar_type(t.type) : t.type == type; };
  if (!wanted.empty()) {
    for (const auto& t : topics) {
      if (t.name != wanted) continue;
      if (!matches(t))
        throw Error(path.string(), "topic " + wanted + " has type " + t.type + ", expected " + type);
      return wanted;
    }
    throw Error(path.string(), "no topic " + wanted + " (topics: " + topic_list(topics) + ")");
  }
  std::vector<std::string> found;
  for (const auto& t : topics)
    if (matches(t)) found.push_back(t.name);
  if (type == kLidarTypes) found = prefer_clouds(found, topics);
  if (found.size() == 1) return found[0];
  if (found.empty() && optional) return "";
  const std::string flag = type == kImuType ? "--imu-topic" : "--lidar-topic";
  const bool lidar = type == kLidarTypes;
  const std::string what = lidar ? "lidar topic" : type + " topic";
  const std::string several = "several " + what + "s, choose one with " + flag +
                              (lidar ? " (or give each rig lidar a `topic:` in rig.yaml)" : "");
  throw Error(path.string(), (found.empty() ? "no " + what : several) +
                                 " (" + (lidar ? std::string(kLidarTypes) + "; " : "") + "topics: " + topic_list(topics) + ")");
}

namespace {

class BagSweepStream : public SweepStream {
 public:
  BagSweepStream(std::shared_ptr<rosbag::Bag> bag, std::filesystem::path path, std::string topic,
                 const BagSweepOptions& o)
      : bag_(std::move(bag)), path_(std::move(path)), topic_(std::move(topic)), options_(o),
        view_(*bag_, rosbag::TopicQuery(topic_)), it_(view_.begin()), total_(view_.size()),
        slices_(o.split_azimuth_deg) {}

  size_t size_hint() const override { return options_.slices ? options_.sweeps_hint : total_; }

  bool next(Sweep& out) override {
    while (it_ != view_.end()) {
      const size_t k = message_++;
      const std::string where = path_.string() + " " + topic_ + " message " + std::to_string(k);
      RosHeader header;
      Cloud2View v;
      try {
        message_bytes(*it_, kPointCloud2Type, kPointCloud2Md5, where, buf_);
        ++it_;
        parse_pointcloud2(buf_, header, v);
      } catch (const Error& e) {
        throw Error(where, e.reason());
      } catch (const std::exception& e) {
        throw Error(where, std::string("cannot read the message: ") + e.what());
      }
      Cloud2Result r;
      try {
        r = cloud_from_pointcloud2(v);
      } catch (const Error& e) {
        throw Error(where, e.reason());
      }
      dropped_ += r.dropped_nonfinite;
      if (r.cloud.empty()) {
        ++empty_;
        continue;
      }
      if (options_.slices) {
        if (slices_.add(std::move(r.cloud), header.stamp() + r.first_point_offset_s, where, out)) return true;
        continue;
      }
      out.index = sweeps_++;
      out.t = header.stamp() + r.first_point_offset_s;
      out.cloud = std::move(r.cloud);
      out.source = where;
      return true;
    }
    if (options_.report_warnings && !reported_) {
      reported_ = true;
      const std::string p = "wearmap: warning: " + path_.string() + " " + topic_ + ": ";
      if (dropped_) std::cerr << p << "dropped " << dropped_ << " NaN/Inf point(s) (is_dense false)\n";
      if (empty_ && !options_.slices) std::cerr << p << "skipped " << empty_ << " empty sweep(s)\n";
    }
    return false;
  }

 private:
  std::shared_ptr<rosbag::Bag> bag_;
  std::filesystem::path path_;
  std::string topic_;
  BagSweepOptions options_;
  bool reported_ = false;
  rosbag::View view_;
  rosbag::View::iterator it_;
  size_t total_ = 0, message_ = 0, sweeps_ = 0, dropped_ = 0, empty_ = 0;
  std::vector<uint8_t> buf_;
  SliceAssembler slices_;
};

}  // namespace

std::unique_ptr<SweepStream> open_bag_sweeps(std::shared_ptr<rosbag::Bag> bag, const std::filesystem::path& path,
                                             const std::string& topic, const BagSweepOptions& options) {
  try {
    return std::make_unique<BagSweepStream>(std::move(bag), path, topic, options);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(path.string(), std::string("cannot read topic ") + topic + ": " + e.what());
  }
}

std::vector<std::string> ImuReadStats::warnings(const std::string& topic) const {
  std::vector<std::string> w;
  if (no_orientation)
    w.push_back(topic + ": skipped " + std::to_string(no_orientation) + " Imu message(s) without orientation (orientation_covariance[0] = -1)");
  if (non_finite) w.push_back(topic + ": skipped " + std::to_string(non_finite) + " Imu message(s) with NaN/Inf or zero quaternion or rates");
  if (duplicate_stamps) w.push_back(topic + ": skipped " + std::to_string(duplicate_stamps) + " Imu message(s) repeating a stamp");
  return w;
}

std::vector<ImuSample> read_bag_imu(const rosbag::Bag& bag, const std::string& topic, ImuReadStats& stats) {
  std::vector<ImuSample> out;
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  std::vector<uint8_t> buf;
  ImuMessage msg;
  size_t k = 0;
  for (const rosbag::MessageInstance& m : view) {
    const std::string where = bag.getFileName() + " " + topic + " message " + std::to_string(k++);
    try {
      message_bytes(m, kImuType, kImuMd5, where, buf);
      parse_imu(buf, msg);
    } catch (const Error& e) {
      throw Error(where, e.reason());
    } catch (const std::exception& e) {
      throw Error(where, std::string("cannot read the message: ") + e.what());
    }
    ++stats.messages;
    if (msg.orientation_covariance[0] == -1.0) {
      ++stats.no_orientation;
      continue;
    }
    const Eigen::Vector4d& o = msg.orientation_xyzw;
    Eigen::Quaterniond q(o[3], o[0], o[1], o[2]);
    ImuSample s;
    s.t = msg.header.stamp();
    s.gyro = msg.angular_velocity;
    s.accel = msg.linear_acceleration;
    s.has_rates = msg.angular_velocity_covariance[0] != -1.0 && msg.linear_acceleration_covariance[0] != -1.0;
    if (!q.coeffs().allFinite() || q.norm() < 0.5 || (s.has_rates && !(s.gyro.allFinite() && s.accel.allFinite()))) {
      ++stats.non_finite;
      continue;
    }
    s.q_ground_imu = q.normalized();
    if (!s.has_rates) s.gyro = s.accel = Eigen::Vector3d::Zero();
    out.push_back(s);
  }
  // Bags are ordered by receive time; samples must be ordered by their stamp.
  std::stable_sort(out.begin(), out.end(), [](const ImuSample& a, const ImuSample& b) { return a.t < b.t; });
  std::vector<ImuSample> unique;
  unique.reserve(out.size());
  for (const auto& s : out) {
    if (!unique.empty() && s.t <= unique.back().t) {
      ++stats.duplicate_stamps;
      continue;
    }
    unique.push_back(s);
  }
  return unique;
}

}  // namespace wearmap::detail
#endif  // WEARMAP_WITH_ROS
