// velodyne_msgs/VelodyneScan topics (the raw packets velodyne_driver records) as sweeps.
#ifdef WEARMAP_WITH_ROS
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <iostream>

#include "bag_msgs.hpp"
#include "bag_ros.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::detail {

namespace {

class BagPacketStream : public SweepStream {
 public:
  BagPacketStream(std::shared_ptr<rosbag::Bag> bag, std::filesystem::path path, std::string topic,
                  const VelodyneConfig& config, bool report, size_t sweeps_hint)
      : bag_(std::move(bag)), path_(std::move(path)), topic_(std::move(topic)), config_(config), report_(report),
        sweeps_hint_(sweeps_hint), view_(*bag_, rosbag::TopicQuery(topic_)), it_(view_.begin()),
        sweeps_(config.split_azimuth_deg, false) {}

  size_t size_hint() const override { return sweeps_hint_; }

  bool next(Sweep& out) override {
    for (;;) {
      if (sweeps_.next(out, path_.string() + " " + topic_)) return true;
      if (it_ == view_.end()) {
        if (ended_) break;
        ended_ = true;
        sweeps_.finish();
        continue;
      }
      read_message();
    }
    if (sweeps_.packets() == 0 && !reported_) {
      reported_ = true;
      throw Error(path_.string(), topic_ + ": no VLP-16 data packets in " + std::to_string(message_) + " message(s)");
    }
    if (report_ && !reported_ && malformed_)
      std::cerr << "wearmap: warning: " << path_.string() << " " << topic_ << ": skipped " << malformed_
                << " packet(s) with bad block flags\n";
    reported_ = true;
    return false;
  }

 private:
  void read_message() {
    const std::string where = path_.string() + " " + topic_ + " message " + std::to_string(message_++);
    RosHeader header;
    try {
      message_bytes(*it_, kVelodyneScanType, kVelodyneScanMd5, where, buf_);
      ++it_;
      parse_velodyne_scan(buf_, header, refs_);
    } catch (const Error& e) {
      throw Error(where, e.reason());
    } catch (const std::exception& e) {
      throw Error(where, std::string("cannot read the message: ") + e.what());
    }
    for (const VelodynePacketRef& r : refs_) {
      try {
        decode_vlp16_packet(r.data, kVelodyneScanPacketBytes, config_, packet_);
      } catch (const Error&) {
        ++malformed_;
        continue;
      }
      sweeps_.add(packet_, r.stamp);
    }
  }

  std::shared_ptr<rosbag::Bag> bag_;
  std::filesystem::path path_;
  std::string topic_;
  VelodyneConfig config_;
  bool report_, reported_ = false, ended_ = false;
  size_t sweeps_hint_;
  rosbag::View view_;
  rosbag::View::iterator it_;
  PacketSweeps sweeps_;
  VelodynePacket packet_;
  std::vector<uint8_t> buf_;
  std::vector<VelodynePacketRef> refs_;
  size_t message_ = 0, malformed_ = 0;
};

}  // namespace

std::unique_ptr<SweepStream> open_bag_packet_sweeps(std::shared_ptr<rosbag::Bag> bag, const std::filesystem::path& path,
                                                    const std::string& topic, const VelodyneConfig& config,
                                                    bool report_warnings, size_t sweeps_hint) {
  try {
    return std::make_unique<BagPacketStream>(std::move(bag), path, topic, config, report_warnings, sweeps_hint);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(path.string(), std::string("cannot read topic ") + topic + ": " + e.what());
  }
}

}  // namespace wearmap::detail
#endif  // WEARMAP_WITH_ROS
