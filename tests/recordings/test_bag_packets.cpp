// Bags of raw Velodyne packets (velodyne_msgs/VelodyneScan, as velodyne_driver records them): the
// real VLP-16 capture's packets written into a bag by an independent writer
// (scripts/make_packet_bag.py, python3-rosbag) must give exactly the capture's sweeps.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>

#include "bag_fixture.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/io/velodyne.hpp"

using namespace rectest;
using namespace wearmap;

namespace {
int make_packet_bag(const fs::path& bag, const std::string& args) {
  const std::string cmd = "/usr/bin/python3 " + std::string(WEARMAP_SOURCE_DIR) + "/scripts/make_packet_bag.py '" +
                          shared_pcap().string() + "' '" + bag.string() + "' " + args + " >/dev/null 2>&1";
  return std::system(cmd.c_str());
}
}  // namespace

// 38 packets a message (about half a 20 Hz rotation: the messages do not follow the rotations)
// and 7 (lz4-compressed): the same sweeps as the pcap's, point for point, at the same times
// (the packet stamps are the pcap record times; 1 us: seconds since 1970 in a double).
TEST(BagPackets, GiveThePcapsSweepsExactly) {
  if (!python_rosbag_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import rosbag (python3-rosbag missing)";
  TempDir tmp("bagpackets");
  Vlp16PcapStream pcap(shared_pcap(), PcapOptions{});
  const auto want = read_all(pcap);
  ASSERT_GE(want.size(), 45u);
  for (const std::string args : {"--per-message 38", "--per-message 7 --compression lz4"}) {
    SCOPED_TRACE(args);
    const fs::path bag = tmp.path / "packets.bag";
    ASSERT_EQ(make_packet_bag(bag, args), 0);
    Recording rec = open_recording(bag);
    ASSERT_EQ(rec.lidars.size(), 1u);
    EXPECT_NEAR(rec.rig.lidars[0].rate_hz, 20.0, 0.5) << "the rotation rate, not the message rate";
    const auto got = read_all(*rec.lidars[0]);
    ASSERT_EQ(got.size(), want.size());
    for (size_t k = 0; k < got.size(); ++k) {
      EXPECT_NEAR(got[k].t, want[k].t, 1e-6) << "sweep " << k;
      ASSERT_EQ(got[k].cloud.size(), want[k].cloud.size()) << "sweep " << k;
      for (size_t i = 0; i < got[k].cloud.size(); ++i) {
        ASSERT_EQ(got[k].cloud.xyz[i], want[k].cloud.xyz[i]) << k << " " << i;
        ASSERT_EQ(got[k].cloud.time[i], want[k].cloud.time[i]) << k << " " << i;
        ASSERT_EQ(got[k].cloud.intensity[i], want[k].cloud.intensity[i]) << k << " " << i;
        ASSERT_EQ(got[k].cloud.ring[i], want[k].cloud.ring[i]) << k << " " << i;
      }
    }
    fs::remove(bag);
  }
}

// A message declaring more packets than it holds: one line naming the bag, topic and message,
// exit code 1, no output folder.
TEST(BagPackets, APacketCountTheMessageCannotHoldIsAnError) {
  if (!python_rosbag_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import rosbag (python3-rosbag missing)";
  TempDir tmp("bagpacketsbad");
  const fs::path bag = tmp.path / "bad.bag", err = tmp.path / "err.txt", out = tmp.path / "out";
  ASSERT_EQ(make_packet_bag(bag, "--corrupt-count"), 0);
  const int rc = std::system((std::string(WEARMAP_CLI) + " run '" + bag.string() + "' --out '" + out.string() +
                              "' >/dev/null 2>'" + err.string() + "'").c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 1);
  std::ifstream e(err);
  std::string line, rest;
  std::getline(e, line);
  EXPECT_NE(line.find(bag.string() + " /velodyne_packets message 0: VelodyneScan declares 100000 packets"),
            std::string::npos) << line;
  EXPECT_FALSE(std::getline(e, rest)) << "one line: " << rest;
  EXPECT_FALSE(fs::exists(out));
}

// velodyne_driver often records the packets and the points of one sensor: the points are read
// (the one PointCloud2 topic), as before packets were read at all; --lidar-topic takes the packets.
TEST(BagPackets, BesideAPointCloud2TopicThePointsAreRead) {
  if (!python_rosbag_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import rosbag (python3-rosbag missing)";
  TempDir tmp("bagboth");
  const fs::path src = tmp.path / "src", bag = tmp.path / "both.bag";
  SourceOptions so;
  so.sweeps = 4;
  make_source(src, so);
  ASSERT_EQ(run_make_test_bag(src, bag, "--layout velodyne"), 0);
  ASSERT_EQ(make_packet_bag(bag, "--append"), 0);
  Recording rec = open_recording(bag);
  ASSERT_EQ(rec.lidars.size(), 1u);
  EXPECT_EQ(rec.rig.lidars[0].topic, "/velodyne_points");
  EXPECT_EQ(read_all(*rec.lidars[0]).size(), 4u);
  RecordingOptions o;
  o.lidar_topic = "/velodyne_packets";
  Recording packets = open_recording(bag, o);
  EXPECT_GE(read_all(*packets.lidars[0]).size(), 45u);
}
