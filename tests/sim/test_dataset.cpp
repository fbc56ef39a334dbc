// The dataset writer and the CLI: layout, consistency of the files, determinism, atomic output.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "wearmap/core/atomic_file.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/dataset.hpp"
#include "wearmap/io/tum.hpp"
#include "wearmap/sim/simulator.hpp"

using namespace wearmap;
using namespace wearmap::sim;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("wearmap_sim_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

// FNV-1a of every file's relative name and bytes.
std::map<std::string, uint64_t> hash_tree(const fs::path& root) {
  std::map<std::string, uint64_t> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    uint64_t h = 1469598103934665603ull;
    for (unsigned char ch : read_file(e.path())) h = (h ^ ch) * 1099511628211ull;
    out[fs::relative(e.path(), root).string()] = h;
  }
  return out;
}

SimConfig short_config(uint64_t seed, int threads = 2) {
  SimConfig c;
  c.duration_s = 1.5;
  c.seed = seed;
  c.num_threads = threads;
  c.azimuth_stride = 4;
  return c;
}

int run(const std::string& args, std::string* output = nullptr) {
  const fs::path log = scratch("cli_log");
  const int rc = std::system((std::string(WEARMAP_CLI) + " " + args + " > " + log.string() + " 2>&1").c_str());
  if (output) *output = read_file(log);
  fs::remove(log);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST(SimDataset, LayoutAndConsistentFiles) {
  const fs::path out = scratch("layout");
  const Site site = builtin_site("university-floor");
  const SimSummary s = simulate_dataset(site, short_config(3), out);
  EXPECT_EQ(s.sweeps, 15u);
  for (const char* f : {"rig.yaml", "imu.csv", "groundtruth.tum", "reference.yaml", "lidar/times.txt",
                        "lidar2/times.txt", "lidar/0.pcd", "lidar/14.pcd", "lidar2/14.pcd"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "lidar/15.pcd"));
  const Rig rig = read_rig(out / "rig.yaml");
  ASSERT_EQ(rig.lidars.size(), 2u);
  EXPECT_EQ(rig.lidars[1].dir, "lidar2");
  EXPECT_LT(rotation_error_deg(rig.lidars[1].T_body_sensor, SimConfig::default_T_body_lidar2()), 1e-6);
  const Trajectory gt = read_tum(out / "groundtruth.tum");
  const std::vector<double> times = read_times(out / "lidar/times.txt");
  ASSERT_EQ(times.size(), 15u);
  // The truth at 100 Hz from the first sweep's start to the last one's end (15 sweeps of 0.1 s here).
  ASSERT_GE(gt.size(), 150u);
  EXPECT_NEAR(gt[0].t, times.front(), 1e-9);
  for (size_t j = 1; j < gt.size(); ++j) EXPECT_NEAR(gt[j].t - gt[j - 1].t, 0.01, 1e-9);
  EXPECT_GE(gt[gt.size() - 1].t + 0.01, times.back() + 0.1 - 1e-6);
  ASSERT_TRUE(rig.initial_pose.has_value());
  EXPECT_LT(translation_error_m(*rig.initial_pose, gt[0].T), 1e-6);
  const auto imu = read_imu_csv(out / "imu.csv");
  EXPECT_NEAR(imu.front().t, times.front(), 1e-9);
  EXPECT_NEAR(imu[1].t - imu[0].t, 1.0 / 200.0, 1e-9);
  EXPECT_GE(imu.back().t, times.back());
  EXPECT_TRUE(imu.front().has_rates);
  EXPECT_EQ(read_reference(out / "reference.yaml").size(), site.references.size());
  ReadStats st;
  const PointCloud c = read_cloud(out / "lidar/3.pcd", &st);
  std::vector<std::string> names;
  for (const auto& f : st.fields) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "intensity", "ring", "time"}));
  EXPECT_EQ(st.encoding, "binary");
  EXPECT_GT(c.size(), 16u * 1809u / 4u * 8u / 10u);
  fs::remove_all(out);
}

TEST(SimDataset, SameSeedSameBytesAnyThreadCountOtherSeedDiffers) {
  const Site site = builtin_site("lab-corridor");
  const fs::path a = scratch("seed_a"), b = scratch("seed_b"), c = scratch("seed_c");
  simulate_dataset(site, short_config(42, 2), a);
  simulate_dataset(site, short_config(42, 1), b);
  simulate_dataset(site, short_config(43, 2), c);
  const auto ha = hash_tree(a), hb = hash_tree(b), hc = hash_tree(c);
  EXPECT_EQ(ha.size(), 2u * 16u + 4u);  // 2 x (15 sweeps + times), rig, imu, truth, reference
  EXPECT_EQ(ha, hb);
  EXPECT_NE(ha.at("lidar/0.pcd"), hc.at("lidar/0.pcd"));
  EXPECT_NE(ha.at("imu.csv"), hc.at("imu.csv"));
  EXPECT_EQ(ha.at("groundtruth.tum"), hc.at("groundtruth.tum")) << "the walk itself does not depend on the seed";
  for (const auto& p : {a, b, c}) fs::remove_all(p);
}

TEST(SimDataset, RefusesNonEmptyOutputAndLeavesNothingOnError) {
  const Site site = builtin_site("lab-corridor");
  const fs::path out = scratch("refuse");
  fs::create_directories(out);
  std::ofstream(out / "keep.txt") << "mine";
  EXPECT_THROW(simulate_dataset(site, short_config(1), out), Error);
  EXPECT_TRUE(fs::exists(out / "keep.txt"));
  SimConfig bad = short_config(1);
  bad.lidar.rate_hz = 7.0;
  const fs::path out2 = scratch("bad");
  EXPECT_THROW(simulate_dataset(site, bad, out2), Error);
  EXPECT_FALSE(fs::exists(out2));
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_EQ(e.path().filename().string().find(".wearmap_sim_bad"), std::string::npos) << "temp folder left";
  simulate_dataset(site, short_config(1), out, /*force=*/true);
  EXPECT_FALSE(fs::exists(out / "keep.txt"));
  EXPECT_TRUE(fs::exists(out / "rig.yaml"));
  fs::remove_all(out);
}

TEST(SimCli, SimulateThreeSecondsAndLayout) {
  const fs::path out = scratch("cli");
  std::string log;
  ASSERT_EQ(run("simulate --out " + out.string() + " --duration 3 --no-vertical", &log), 0) << log;
  EXPECT_NE(log.find("30 sweeps"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(out / "lidar/29.pcd"));
  EXPECT_FALSE(fs::exists(out / "lidar2"));
  EXPECT_EQ(read_rig(out / "rig.yaml").lidars.size(), 1u);
  EXPECT_EQ(read_times(out / "lidar/times.txt").size(), 30u);
  EXPECT_EQ(run("simulate --out " + out.string() + " --duration 3", &log), 1) << log;
  EXPECT_NE(log.find("not empty"), std::string::npos) << log;
  EXPECT_EQ(run("simulate --out " + out.string() + " --duration 3 --rate-hz 7 --force", &log), 2) << log;
  EXPECT_EQ(run("simulate --out " + out.string() + " --site nowhere.yaml --force", &log), 1) << log;
  EXPECT_NE(log.find("nowhere.yaml"), std::string::npos) << log;
  ASSERT_EQ(run("simulate --help", &log), 0);
  for (const char* opt : {"--out", "--site", "--duration", "--seed", "--rate-hz", "--no-vertical", "--noise-scale",
                          "--speed", "--imu-rate-hz", "--heading-drift-deg-per-min", "--threads", "--force"})
    EXPECT_NE(log.find(opt), std::string::npos) << opt;
  fs::remove_all(out);
}
