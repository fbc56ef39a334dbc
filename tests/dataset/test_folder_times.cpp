// Sweep times of a folder of sweep files without times.txt: from the file names when each holds a
// time since 1970 (pcl_ros's bag_to_pcd writes <sec>.<nsec>.pcd), else index / rate; and the
// points' own times moved to start at 0, the sweep to its first point's time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/recording.hpp"

using namespace wearmap;
namespace fs = std::filesystem;

namespace {
struct Dir {
  fs::path path;
  explicit Dir(const std::string& tag) {
    path = fs::temp_directory_path() / ("wearmap-times-" + tag + "-" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Dir() { fs::remove_all(path); }
};

PointCloud cloud(const std::vector<double>& times = {}) {
  PointCloud c;
  for (int i = 0; i < 5; ++i) c.xyz.emplace_back(i, 1.0, 0.5);
  if (!times.empty()) c.time = times;
  return c;
}

std::vector<Sweep> read_all(const fs::path& dir) {
  Recording rec = open_recording(dir);
  std::vector<Sweep> out;
  Sweep s;
  while (rec.lidars[0]->next(s)) out.push_back(s);
  return out;
}
}  // namespace

// Names in seconds with fractions of different lengths (natural order would put .5 before .25),
// and in nanoseconds: the sweeps come in time order at the named times (to 1 us: a double of
// seconds since 1970); irregular intervals are kept.
TEST(FolderTimes, FromFileNamesInTimeOrder) {
  Dir d("names");
  const std::vector<std::pair<std::string, double>> files = {
      {"1415069209.5.pcd", 1415069209.5}, {"1415069209.25.pcd", 1415069209.25}, {"1415069210.pcd", 1415069210.0},
      {"1415069209.75.pcd", 1415069209.75}};
  for (const auto& [name, t] : files) write_cloud(d.path / name, cloud());
  const auto s = read_all(d.path);
  ASSERT_EQ(s.size(), 4u);
  const double want[] = {1415069209.25, 1415069209.5, 1415069209.75, 1415069210.0};
  for (size_t k = 0; k < 4; ++k) EXPECT_NEAR(s[k].t, want[k], 1e-6) << k;
  EXPECT_NE(s[0].source.find("1415069209.25.pcd"), std::string::npos) << s[0].source;

  Dir n("ns");
  write_cloud(n.path / "cloud_1589385433123456789.pcd", cloud());
  write_cloud(n.path / "cloud_1589385433223456789.pcd", cloud());
  write_cloud(n.path / "cloud_1589385433373456789.pcd", cloud());
  const auto t = read_all(n.path);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_NEAR(t[0].t, 1589385433.123456789, 1e-6);
  EXPECT_NEAR(t[2].t - t[1].t, 0.15, 1e-6);
}

// Indices are not times (before 1973), nor are names two of which give one time: index / rate.
TEST(FolderTimes, IndicesAndRepeatedTimesFallBackToTheRate) {
  Dir d("index");
  for (const char* name : {"000000.pcd", "000001.pcd", "000002.pcd"}) write_cloud(d.path / name, cloud());
  const auto s = read_all(d.path);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(s[2].t, 2.0 / 10.0);  // the default rig's 10 Hz
  Dir r("repeat");
  for (const char* name : {"a_1415069209.5.pcd", "b_1415069209.5.pcd"}) write_cloud(r.path / name, cloud());
  const auto u = read_all(r.path);
  ASSERT_EQ(u.size(), 2u);
  EXPECT_DOUBLE_EQ(u[1].t, 0.1);
}

// Point times relative to the sweep's end (negative) are shifted to start at 0, the sweep moved
// to its first point; absolute point times (since 1970) give the sweep's time; others are kept.
TEST(FolderTimes, PointTimesStartAtZeroAtTheSweepsFirstPoint) {
  Dir d("pointtimes");
  write_cloud(d.path / "000000.pcd", cloud({-0.1, -0.075, -0.05, -0.025, 0.0}));
  write_cloud(d.path / "000001.pcd", cloud({1415069209.3, 1415069209.325, 1415069209.35, 1415069209.375, 1415069209.4}));
  write_cloud(d.path / "000002.pcd", cloud({0.0, 0.025, 0.05, 0.075, 0.1}));
  write_cloud(d.path / "000003.pcd", cloud({345678.1, 345678.125, 345678.15, 345678.175, 345678.2}));
  const auto s = read_all(d.path);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_NEAR(s[0].t, -0.1, 1e-12);
  EXPECT_NEAR(s[0].cloud.time[0], 0.0, 1e-12);
  EXPECT_NEAR(s[0].cloud.time[4], 0.1, 1e-12);
  EXPECT_NEAR(s[1].t, 1415069209.3, 1e-6);
  EXPECT_NEAR(s[1].cloud.time[4], 0.1, 1e-6);
  EXPECT_DOUBLE_EQ(s[2].t, 0.2);
  EXPECT_DOUBLE_EQ(s[2].cloud.time[4], 0.1);
  // Neither (GPS seconds of the week): left as they are.
  EXPECT_DOUBLE_EQ(s[3].t, 0.3);
  EXPECT_DOUBLE_EQ(s[3].cloud.time[0], 345678.1);
}

// A PCD whose per-point field is "timestamp" (absolute seconds, double, as some drivers write it):
// read as the points' times, the sweep at its first point.
TEST(FolderTimes, ATimestampFieldIsThePointsTime) {
  Dir d("timestamp");
  std::ofstream f(d.path / "000000.pcd");
  f << "VERSION 0.7\nFIELDS x y z timestamp\nSIZE 4 4 4 8\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\n"
       "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
       "1 2 3 1415069209.35\n2 2 3 1415069209.30\n3 2 3 1415069209.40\n";
  f.close();
  const auto s = read_all(d.path);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(s[0].t, 1415069209.30, 1e-6);
  ASSERT_EQ(s[0].cloud.time.size(), 3u);
  EXPECT_NEAR(s[0].cloud.time[0], 0.05, 1e-6);
  EXPECT_DOUBLE_EQ(s[0].cloud.time[1], 0.0);
  EXPECT_NEAR(s[0].cloud.time[2], 0.10, 1e-6);
  EXPECT_TRUE(s[0].cloud.extra.empty());
}
