// `wearmap decode` through the real binary: output layout, exit codes, one-line errors, no
// partial output left behind.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <fstream>
#include <sstream>

#include "helpers.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/dataset.hpp"
#include "wearmap/io/velodyne.hpp"

using namespace wearmap;
using namespace rectest;

namespace {

struct CliResult {
  int code = -1;
  std::string out, err;
};

CliResult run_cli(const std::string& args, const fs::path& tmp) {
  const fs::path o = tmp / "stdout.txt", e = tmp / "stderr.txt";
  const std::string cmd = std::string(WEARMAP_CLI) + " " + args + " >'" + o.string() + "' 2>'" + e.string() + "'";
  const int st = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream fo(o), fe(e);
  std::stringstream so, se;
  so << fo.rdbuf();
  se << fe.rdbuf();
  r.out = so.str();
  r.err = se.str();
  return r;
}

size_t count_lines(const std::string& s) { return static_cast<size_t>(std::count(s.begin(), s.end(), '\n')); }

bool leftovers(const fs::path& dir, const std::string& stem) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(stem, 0) == 0) return true;
  return false;
}

TEST(DecodeCli, TruncatedHeaderFailsWithOneLineNamingTheFileAndLeavesNoOutput) {
  if (!fs::exists(shared_pcap())) GTEST_SKIP();
  TempDir tmp("cli-hdr");
  const fs::path cut = tmp.path / "cut.pcap";
  write_bytes(cut, read_bytes(shared_pcap()), 17);
  const auto r = run_cli("decode '" + cut.string() + "' --out '" + (tmp.path / "out").string() + "'", tmp.path);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(count_lines(r.err), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("wearmap: error: " + cut.string() + ": ", 0), 0u) << r.err;
  EXPECT_FALSE(leftovers(tmp.path, "out"));
}

TEST(DecodeCli, NoVelodyneDataFailsAndLeavesNoOutput) {
  TempDir tmp("cli-none");
  const fs::path p = tmp.path / "junk.pcap";
  {
    PcapWriter w(p);
    for (int i = 0; i < 5; ++i) w.udp(std::vector<uint8_t>(100, 3), 2368, 1.0 + i);
  }
  const auto r = run_cli("decode '" + p.string() + "' --out '" + (tmp.path / "out").string() + "'", tmp.path);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(count_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find(p.string() + ": no VLP-16 data packets"), std::string::npos) << r.err;
  EXPECT_FALSE(leftovers(tmp.path, "out"));
}

TEST(DecodeCli, BadParametersAreUsageErrors) {
  if (!fs::exists(shared_pcap())) GTEST_SKIP();
  TempDir tmp("cli-usage");
  const std::string base = "decode '" + shared_pcap().string() + "' --out '" + (tmp.path / "out").string() + "' ";
  for (const std::string extra : {"--return both", "--frame enu", "--port 70000"}) {
    const auto r = run_cli(base + extra, tmp.path);
    EXPECT_EQ(r.code, 2) << extra << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1u) << r.err;
    EXPECT_FALSE(leftovers(tmp.path, "out"));
  }
}

TEST(DecodeCli, RefusesANonEmptyOutputFolderAndKeepsIt) {
  if (!fs::exists(shared_pcap())) GTEST_SKIP();
  TempDir tmp("cli-exists");
  fs::create_directories(tmp.path / "out");
  std::ofstream(tmp.path / "out" / "keep.txt") << "mine";
  const auto r = run_cli("decode '" + shared_pcap().string() + "' --out '" + (tmp.path / "out").string() + "'", tmp.path);
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(fs::exists(tmp.path / "out" / "keep.txt"));
  EXPECT_EQ(std::distance(fs::directory_iterator(tmp.path / "out"), fs::directory_iterator()), 1);
}

// The real capture: a lidar folder whose PCDs equal the decoder's sweeps (PCD stores float xyz).
TEST(DecodeCli, WritesALidarFolderMatchingTheStream) {
  if (!fs::exists(shared_pcap())) GTEST_SKIP();
  TempDir tmp("cli-ok");
  const fs::path out = tmp.path / "lidar";
  const auto r = run_cli("decode '" + shared_pcap().string() + "' --out '" + out.string() + "' --keep-partial", tmp.path);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto files = list_sweep_files(out);
  const auto times = read_times(out / "times.txt");
  ASSERT_EQ(files.size(), 52u);  // VeloView's frame count, partial ends kept
  ASSERT_EQ(times.size(), files.size());
  PcapOptions o;
  o.keep_partial = true;
  Vlp16PcapStream s(shared_pcap(), o);
  Sweep sw;
  for (size_t k = 0; s.next(sw); ++k) {
    ASSERT_LT(k, files.size());
    EXPECT_EQ(files[k].filename().string(), std::to_string(k) + ".pcd");
    EXPECT_NEAR(times[k], sw.t, 1e-6);
    if (k % 10 != 3) continue;
    const PointCloud c = read_cloud(files[k]);
    ASSERT_EQ(c.size(), sw.cloud.size());
    ASSERT_TRUE(c.has_intensity() && c.has_ring() && c.has_time());
    for (size_t i = 0; i < c.size(); ++i) {
      ASSERT_LT((c.xyz[i] - sw.cloud.xyz[i]).norm(), 1e-5);  // float32 storage: < 1e-6 relative
      ASSERT_EQ(c.ring[i], sw.cloud.ring[i]);
      ASSERT_EQ(c.intensity[i], sw.cloud.intensity[i]);
      ASSERT_NEAR(c.time[i], sw.cloud.time[i], 1e-9);
    }
  }
  // Partial ends dropped by default, and said so.
  const auto r2 = run_cli("decode '" + shared_pcap().string() + "' --out '" + (tmp.path / "lidar2").string() + "'", tmp.path);
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_EQ(list_sweep_files(tmp.path / "lidar2").size(), 50u);
  EXPECT_NE(r2.out.find("2 partial rotation(s)"), std::string::npos) << r2.out;
}

TEST(DecodeCli, CutInsideAPacketDecodesTheRestWithAWarning) {
  if (!fs::exists(shared_pcap())) GTEST_SKIP();
  TempDir tmp("cli-cut");
  const fs::path cut = tmp.path / "cut.pcap";
  const auto bytes = read_bytes(shared_pcap());
  write_bytes(cut, bytes, bytes.size() / 3);
  const auto r = run_cli("decode '" + cut.string() + "' --out '" + (tmp.path / "lidar").string() + "'", tmp.path);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("wearmap: warning: " + cut.string() + ": skipped 1 truncated record"), std::string::npos) << r.err;
  EXPECT_GT(list_sweep_files(tmp.path / "lidar").size(), 10u);
}

}  // namespace
