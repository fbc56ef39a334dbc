// Bad pcap input: truncated files, empty files, captures without Velodyne data, junk between data
// packets. Expected: a one-line wearmap::Error naming the file, or a counted skip, never a crash.
#include <gtest/gtest.h>

#include "helpers.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/io/velodyne.hpp"

using namespace wearmap;
using namespace rectest;

namespace {

// Expects an Error whose one-line message names the file and contains `reason`.
template <typename F>
void expect_file_error(F&& f, const fs::path& file, const std::string& reason) {
  try {
    f();
    ADD_FAILURE() << "no error for " << file;
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(file.string()), std::string::npos) << m;
    EXPECT_NE(m.find(reason), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(PcapBadInput, CutInsideAPacketKeepsTheSweepsBeforeAndCountsTheTruncatedRecord) {
  if (!fs::exists(shared_pcap())) GTEST_SKIP();
  TempDir tmp("cut");
  const auto bytes = read_bytes(shared_pcap());
  const fs::path cut = tmp.path / "cut.pcap";
  // 24-byte header, then records of 16 + 1248 (data) or 16 + 554 (position) bytes: half way is
  // inside a record unless it hits a boundary exactly, which the assertion below would show.
  write_bytes(cut, bytes, bytes.size() / 2);
  Vlp16PcapStream full(shared_pcap(), PcapOptions{}), part(cut, PcapOptions{});
  const auto a = read_all(full), b = read_all(part);
  EXPECT_EQ(part.stats().truncated, 1u);
  EXPECT_NE(part.stats().end_message.find("truncated"), std::string::npos) << part.stats().end_message;
  // About half the rotations, each identical to the full capture's.
  ASSERT_GT(b.size(), 20u);
  ASSERT_LT(b.size(), 26u);
  for (size_t k = 0; k < b.size(); ++k) {
    ASSERT_EQ(b[k].cloud.size(), a[k].cloud.size()) << k;
    EXPECT_EQ(b[k].t, a[k].t);
    EXPECT_EQ(b[k].cloud.xyz.back(), a[k].cloud.xyz.back());
  }
  bool warned = false;
  for (const auto& w : part.stats().warnings()) warned |= w.find("1 truncated record") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(PcapBadInput, CutInsideTheGlobalHeaderIsAnErrorNamingTheFile) {
  if (!fs::exists(shared_pcap())) GTEST_SKIP();
  TempDir tmp("hdr");
  const fs::path cut = tmp.path / "hdr.pcap";
  write_bytes(cut, read_bytes(shared_pcap()), 10);
  expect_file_error([&] { Vlp16PcapStream s(cut, PcapOptions{}); }, cut, "not a readable pcap");
  expect_file_error([&] { (void)open_recording(cut); }, cut, "not a readable pcap");
  std::ostringstream out;
  expect_file_error([&] { (void)describe_recording(cut, out); }, cut, "not a readable pcap");
}

TEST(PcapBadInput, EmptyAndHeaderOnlyFiles) {
  TempDir tmp("empty");
  const fs::path empty = tmp.path / "empty.pcap";
  write_bytes(empty, {}, 0);
  expect_file_error([&] { Vlp16PcapStream s(empty, PcapOptions{}); }, empty, "empty file");
  const fs::path header_only = tmp.path / "header.pcap";
  { PcapWriter w(header_only); }
  expect_file_error([&] { (void)open_recording(header_only); }, header_only, "no VLP-16 data packets");
  expect_file_error([&] { (void)open_recording(tmp.path / "missing.pcap"); }, tmp.path / "missing.pcap", "no such file");
}

TEST(PcapBadInput, RandomUdpIsNoVelodyneData) {
  TempDir tmp("rand");
  const fs::path p = tmp.path / "random.pcap";
  std::mt19937 rng(7);
  {
    PcapWriter w(p);
    for (int i = 0; i < 200; ++i) {
      std::vector<uint8_t> payload(i % 3 == 0 ? 1206 : rng() % 1400);  // a third: right size, random bytes
      for (auto& b : payload) b = static_cast<uint8_t>(rng());
      w.udp(payload, i % 2 ? 2368 : static_cast<uint16_t>(rng() % 65536), 1000.0 + i * 0.001);
    }
    w.raw(std::vector<uint8_t>(60, 0x11), 1001.0);  // not IPv4
  }
  expect_file_error([&] { (void)open_recording(p); }, p, "no VLP-16 data packets");
  Vlp16PcapStream s(p, PcapOptions{});
  Sweep sw;
  EXPECT_THROW(s.next(sw), Error);
  EXPECT_EQ(s.stats().records, 201u);
  EXPECT_EQ(s.stats().data_packets, 0u);
  EXPECT_EQ(s.stats().other_packets, 201u);
}

// Good packets (10 Hz, 3 rotations) mixed with junk: the junk is skipped and counted exactly, the
// sweeps equal those of the clean capture.
TEST(PcapBadInput, JunkBetweenDataPacketsIsCountedAndSkipped) {
  TempDir tmp("junk");
  auto write_capture = [&](const fs::path& path, bool junk) {
    PcapWriter w(path);
    for (int k = 0; k < 230; ++k) {
      PacketSpec s;
      for (int b = 0; b < 12; ++b) {
        s.azimuth[b] = static_cast<uint16_t>((k * 480 + b * 40) % 36000);
        for (int c = 0; c < 32; ++c) s.ret[b][c] = {static_cast<uint16_t>(2000 + 7 * c + b), 40};
      }
      s.toh_us = static_cast<uint32_t>(5000000 + k * 1327);
      w.udp(build_packet(s), 2368, 1600000000.0 + k * 0.001327);
      if (junk && k % 10 == 0) {
        w.udp(std::vector<uint8_t>(700, 1), 2368, 1600000000.0 + k * 0.001327);          // wrong size
        w.udp(build_packet(s), 2369, 1600000000.0 + k * 0.001327);                          // other port
        w.udp(build_packet(s), 2368, 1600000000.0 + k * 0.001327, 42 + 500);                 // snap-length cut
        std::vector<uint8_t> pos(512, 0);
        const std::string nmea = "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A";
        std::copy(nmea.begin(), nmea.end(), pos.begin() + 206);
        w.udp(pos, 8308, 1600000000.0 + k * 0.001327);                                      // position
      }
    }
  };
  write_capture(tmp.path / "clean.pcap", false);
  write_capture(tmp.path / "junk.pcap", true);
  Vlp16PcapStream clean(tmp.path / "clean.pcap", PcapOptions{}), junk(tmp.path / "junk.pcap", PcapOptions{});
  const auto a = read_all(clean), b = read_all(junk);
  ASSERT_EQ(a.size(), 2u);  // 230 packets x 4.8 deg = 1104 deg: crossings at 360, 720, 1080
  ASSERT_EQ(b.size(), a.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].cloud.size(), 28800u);
    EXPECT_EQ(a[k].cloud.xyz, b[k].cloud.xyz);
    EXPECT_EQ(a[k].t, b[k].t);
  }
  const PcapStats& st = junk.stats();
  EXPECT_EQ(st.data_packets, 230u);
  EXPECT_EQ(st.other_packets, 46u);
  EXPECT_EQ(st.truncated, 23u);
  EXPECT_EQ(st.position_packets, 23u);
  EXPECT_EQ(st.nmea_sentences, 23u);
  EXPECT_EQ(st.last_nmea.substr(0, 14), "$GPRMC,123519,");
  // describe shows the counts and the decoded GPS fix (48 deg 07.038' N, 11 deg 31' E)
  std::ostringstream out;
  ASSERT_TRUE(describe_recording(tmp.path / "junk.pcap", out));
  EXPECT_NE(out.str().find("data 230, position 23, other 46, truncated 23"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("lat 48.1173000 lon 11.5166667"), std::string::npos) << out.str();
  // 75 packets of 1327 us per rotation: 10.05 Hz
  EXPECT_NE(out.str().find("10.05 Hz"), std::string::npos) << out.str();
}

}  // namespace
