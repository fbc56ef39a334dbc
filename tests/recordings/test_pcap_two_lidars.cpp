// Two VLP-16s in one capture, told apart by their UDP data ports (rig.yaml `port:`, or the
// capture's only other data port). Built from the real capture: each data packet also sent to
// port 2369, its record 100 us later, as a second sensor would.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "helpers.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/io/velodyne.hpp"

using namespace wearmap;
using rectest::read_all;
using rectest::TempDir;
namespace fs = std::filesystem;

namespace {
uint32_t get32le(const std::vector<uint8_t>& b, size_t at) {
  return b[at] | (b[at + 1] << 8) | (b[at + 2] << 16) | (uint32_t{b[at + 3]} << 24);
}

// The shared capture (little-endian pcap, Ethernet, IPv4) with a copy of each data packet (UDP
// payload 1206 bytes to port 2368) sent to `port`, 100 us after it. Returns the copies made.
size_t write_doubled_capture(const fs::path& out, uint16_t port) {
  std::ifstream in(rectest::shared_pcap(), std::ios::binary);
  const std::vector<uint8_t> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(get32le(b, 0), 0xa1b2c3d4u) << "little-endian microsecond pcap";
  EXPECT_EQ(get32le(b, 20), 1u) << "Ethernet";
  std::vector<uint8_t> o(b.begin(), b.begin() + 24);
  size_t copies = 0;
  for (size_t at = 24; at + 16 <= b.size();) {
    const uint32_t caplen = get32le(b, at + 8);
    const std::vector<uint8_t> rec(b.begin() + at, b.begin() + at + 16 + caplen);
    at += 16 + caplen;
    o.insert(o.end(), rec.begin(), rec.end());
    const size_t ip = 16 + 14, udp = ip + 4 * (rec[ip] & 0x0f);
    if (caplen < 14 + 20 + 8 || rec[16 + 12] != 0x08 || rec[16 + 13] != 0x00 || rec[ip + 9] != 17) continue;
    const unsigned dst = (rec[udp + 2] << 8) | rec[udp + 3], len = (rec[udp + 4] << 8) | rec[udp + 5];
    if (dst != 2368 || len != 8 + 1206) continue;
    std::vector<uint8_t> copy = rec;
    uint32_t sec = get32le(copy, 0), usec = get32le(copy, 4) + 100;
    if (usec >= 1000000) sec += 1, usec -= 1000000;
    rectest::put32le(copy, 0, sec);
    rectest::put32le(copy, 4, usec);
    copy[udp + 2] = static_cast<uint8_t>(port >> 8), copy[udp + 3] = static_cast<uint8_t>(port & 0xff);
    copy[udp + 6] = copy[udp + 7] = 0;  // no UDP checksum (IPv4 allows it)
    o.insert(o.end(), copy.begin(), copy.end());
    ++copies;
  }
  std::ofstream(out, std::ios::binary).write(reinterpret_cast<const char*>(o.data()), static_cast<std::streamsize>(o.size()));
  return copies;
}

Rig two_lidar_rig(int port0, int port1) {
  Rig rig;
  LidarConfig a, b;
  a.name = "horizontal", a.port = port0, a.rate_hz = 20.0;  // the capture turns at 20 Hz
  b.name = "vertical", b.dir = "lidar2", b.port = port1, b.rate_hz = 20.0;
  b.T_body_sensor.translation() = Eigen::Vector3d(0.0, -0.15, 0.2);
  rig.lidars = {a, b};
  return rig;
}
}  // namespace

// The rig names no port for the second lidar: it takes the capture's other data port (2369), and
// reads the copies: the same points, 100 us later on the capture's clock (to 1 us: the times are seconds since 1970 in a double).
TEST(PcapTwoLidars, TheSecondLidarTakesTheCapturesOtherDataPort) {
  TempDir tmp("pcap2");
  const fs::path pcap = tmp.path / "two.pcap", rig = tmp.path / "rig.yaml";
  ASSERT_GT(write_doubled_capture(pcap, 2369), 1800u);
  write_rig(rig, two_lidar_rig(0, 0));
  RecordingOptions o;
  o.rig_path = rig;
  Recording rec = open_recording(pcap, o);
  ASSERT_EQ(rec.lidars.size(), 2u);
  ASSERT_EQ(rec.rig.lidars.size(), 2u);
  EXPECT_EQ(rec.rig.lidars[0].port, 2368);
  EXPECT_EQ(rec.rig.lidars[1].port, 2369);
  EXPECT_TRUE(rec.warnings.empty()) << rec.warnings.front();
  const auto a = read_all(*rec.lidars[0]), b = read_all(*rec.lidars[1]);
  ASSERT_GE(a.size(), 45u);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].cloud.size(), b[k].cloud.size()) << "sweep " << k;
    EXPECT_NEAR(b[k].t - a[k].t, 100e-6, 1e-6) << "sweep " << k;
    for (size_t i = 0; i < a[k].cloud.size(); ++i) ASSERT_EQ(a[k].cloud.xyz[i], b[k].cloud.xyz[i]) << k << " " << i;
  }
}

// Ports given in the rig, swapped: each lidar reads its own. The other lidar's packets are not
// counted as skipped records.
TEST(PcapTwoLidars, PortsFromTheRigAndTheSiblingsPacketsAreNotCountedAsSkipped) {
  TempDir tmp("pcap2r");
  const fs::path pcap = tmp.path / "two.pcap", rig = tmp.path / "rig.yaml";
  const size_t copies = write_doubled_capture(pcap, 2369);
  write_rig(rig, two_lidar_rig(2369, 2368));
  RecordingOptions o;
  o.rig_path = rig;
  Recording rec = open_recording(pcap, o);
  ASSERT_EQ(rec.lidars.size(), 2u);
  EXPECT_EQ(rec.rig.lidars[0].port, 2369);
  EXPECT_EQ(rec.rig.lidars[1].port, 2368);
  const auto a = read_all(*rec.lidars[0]), b = read_all(*rec.lidars[1]);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 45u);
  EXPECT_NEAR(a[3].t - b[3].t, 100e-6, 1e-6) << "lidar 0 reads the copies (port 2369)";

  PcapOptions alone, with_sibling;
  with_sibling.sibling_ports = {2369};
  Vlp16PcapStream s1(pcap, alone), s2(pcap, with_sibling), s0(rectest::shared_pcap(), alone);
  read_all(s1), read_all(s2), read_all(s0);
  EXPECT_EQ(s1.stats().other_packets, s0.stats().other_packets + copies);
  EXPECT_EQ(s2.stats().other_packets, s0.stats().other_packets);
}

// A two-lidar rig on a one-sensor capture: the second lidar is left out, with a warning naming it.
TEST(PcapTwoLidars, ALidarWithoutDataInTheCaptureIsLeftOutWithAWarning) {
  TempDir tmp("pcap1");
  const fs::path rig = tmp.path / "rig.yaml";
  write_rig(rig, two_lidar_rig(0, 0));
  RecordingOptions o;
  o.rig_path = rig;
  Recording rec = open_recording(rectest::shared_pcap(), o);
  ASSERT_EQ(rec.lidars.size(), 1u);
  ASSERT_EQ(rec.rig.lidars.size(), 1u);
  EXPECT_EQ(rec.rig.lidars[0].name, "horizontal");
  ASSERT_EQ(rec.warnings.size(), 1u);
  EXPECT_NE(rec.warnings[0].find("rig lidar 'vertical' has no data port"), std::string::npos) << rec.warnings[0];
}

// `wearmap run` on the two-sensor capture: with a two-lidar rig both are mapped; --port picks the
// first lidar's port, and a port without data is a one-line error naming the file and the port,
// with no output folder left behind.
TEST(PcapTwoLidars, RunMapsBothLidarsAndPortWithoutDataIsAnError) {
  TempDir tmp("pcap2run");
  const fs::path pcap = tmp.path / "two.pcap", rig = tmp.path / "rig.yaml";
  write_doubled_capture(pcap, 2369);
  write_rig(rig, two_lidar_rig(0, 0));
  const std::string cli = std::string(WEARMAP_CLI) + " run '" + pcap.string() + "' ";
  ASSERT_EQ(std::system((cli + "--rig '" + rig.string() + "' --out '" + (tmp.path / "both").string() +
                         "' --evaluate false >/dev/null 2>&1").c_str()), 0);
  const auto summary = nlohmann::json::parse(std::ifstream(tmp.path / "both" / "summary.json"));
  const int read = summary["sweeps"]["read"], merged = summary["sweeps"]["secondary_merged"];
  EXPECT_GE(read, 45);
  EXPECT_GE(merged, read - 1) << "the second lidar's sweeps are in the map";
  ASSERT_EQ(std::system((cli + "--port 2369 --out '" + (tmp.path / "p2369").string() + "' >/dev/null 2>&1").c_str()), 0);
  const fs::path err = tmp.path / "err.txt", none = tmp.path / "p2370";
  const int rc = std::system((cli + "--port 2370 --out '" + none.string() + "' >/dev/null 2>'" + err.string() + "'").c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 1);
  std::ifstream e(err);
  std::string line;
  std::getline(e, line);
  EXPECT_NE(line.find(pcap.string() + ": no VLP-16 data packets (1206-byte UDP payloads to port 2370)"), std::string::npos) << line;
  EXPECT_FALSE(fs::exists(none));
}
