// ROS1 bags written by an independent writer (scripts/make_test_bag.py, python3-rosbag) from source
// data this test generates; every point, time and IMU sample read back is compared with the source.
#include <gtest/gtest.h>

#include <sstream>

#include "bag_fixture.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/recording.hpp"

using namespace wearmap;
using namespace rectest;

namespace {

#define REQUIRE_PYTHON_ROSBAG() \
  if (!python_rosbag_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import rosbag + sensor_msgs"

double ros_stamp(std::pair<uint32_t, uint32_t> s) { return static_cast<double>(s.first) + 1e-9 * static_cast<double>(s.second); }

std::vector<Sweep> read_all(const fs::path& bag, const RecordingOptions& o, Recording* keep = nullptr) {
  Recording rec = open_recording(bag, o);
  EXPECT_EQ(rec.kind, "bag");
  EXPECT_EQ(rec.lidars.size(), 1u);
  std::vector<Sweep> out;
  Sweep s;
  while (rec.lidars[0]->next(s)) out.push_back(std::move(s));
  if (keep) *keep = std::move(rec);
  return out;
}

// How the writer stores a value: float32 fields round to float, float64 fields keep the double.
double stored(double v, bool f64) { return f64 ? v : static_cast<double>(static_cast<float>(v)); }

struct Layout { std::string args; bool f64; bool ns_time; };

void expect_sweeps_equal(const SourceData& src, const std::vector<Sweep>& got, const Layout& l) {
  ASSERT_EQ(got.size(), src.sweeps.size());
  for (size_t k = 0; k < got.size(); ++k) {
    const PointCloud& c = got[k].cloud;
    std::vector<SourcePoint> kept;
    for (const auto& p : src.sweeps[k])
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) kept.push_back(p);
    ASSERT_EQ(c.size(), kept.size()) << "sweep " << k;
    ASSERT_TRUE(c.has_time() && c.has_ring() && c.has_intensity());
    // per-point time as stored, then shifted so the earliest point is at 0 and the sweep at stamp + min
    auto stored_time = [&](double t) {
      return l.ns_time ? static_cast<double>(static_cast<uint32_t>(std::llround(t * 1e9))) * 1e-9 : stored(t, l.f64);
    };
    double tmin = std::numeric_limits<double>::infinity();
    for (const auto& p : kept) tmin = std::min(tmin, stored_time(p.time));
    EXPECT_EQ(got[k].t, ros_stamp(src.stamps[k]) + tmin) << "sweep " << k;
    for (size_t i = 0; i < kept.size(); ++i) {
      ASSERT_EQ(c.xyz[i].x(), stored(kept[i].x, l.f64)) << "sweep " << k << " point " << i;
      ASSERT_EQ(c.xyz[i].y(), stored(kept[i].y, l.f64));
      ASSERT_EQ(c.xyz[i].z(), stored(kept[i].z, l.f64));
      ASSERT_EQ(c.intensity[i], static_cast<float>(kept[i].intensity));
      ASSERT_EQ(c.ring[i], static_cast<uint16_t>(kept[i].ring));
      ASSERT_EQ(c.time[i], stored_time(kept[i].time) - tmin) << "sweep " << k << " point " << i;
    }
  }
}

void expect_imu_equal(const SourceData& src, const std::vector<ImuSample>& imu) {
  std::vector<SourceImu> kept;
  for (const auto& s : src.imu)
    if (s.cov0 != -1.0 && std::isfinite(s.qw)) kept.push_back(s);
  ASSERT_EQ(imu.size(), kept.size());
  for (size_t j = 0; j < kept.size(); ++j) {
    EXPECT_EQ(imu[j].t, ros_stamp({kept[j].sec, kept[j].nsec}));
    const Eigen::Quaterniond q(kept[j].qw, kept[j].qx, kept[j].qy, kept[j].qz);
    EXPECT_LT(imu[j].q_ground_imu.angularDistance(q), 1e-12);  // unit input: normalization moves it by ulps
    EXPECT_TRUE(imu[j].has_rates);
    EXPECT_EQ(imu[j].gyro, Eigen::Vector3d(kept[j].wx, kept[j].wy, kept[j].wz));
    EXPECT_EQ(imu[j].accel, Eigen::Vector3d(kept[j].ax, kept[j].ay, kept[j].az));
  }
}

class BagLayouts : public ::testing::TestWithParam<Layout> {};

TEST_P(BagLayouts, EveryPointTimeAndImuSampleReadBackExactly) {
  REQUIRE_PYTHON_ROSBAG();
  const Layout l = GetParam();
  TempDir tmp("bag");
  SourceOptions so;
  so.microsecond_times = l.ns_time;
  so.nan_every = l.args.find("--rows") != std::string::npos ? 7 : 0;  // organized clouds carry NaNs
  const SourceData src = make_source(tmp.path / "src", so);
  const fs::path bag = tmp.path / "x.bag";
  ASSERT_EQ(run_make_test_bag(tmp.path / "src", bag, l.args), 0) << l.args;
  Recording rec;
  const auto sweeps = read_all(bag, {}, &rec);
  expect_sweeps_equal(src, sweeps, l);
  expect_imu_equal(src, rec.imu);
  // the two skipped IMU messages are reported
  std::string all;
  for (const auto& w : rec.warnings) all += w + "\n";
  EXPECT_NE(all.find("1 Imu message(s) without orientation"), std::string::npos) << all;
  EXPECT_NE(all.find("1 Imu message(s) with NaN"), std::string::npos) << all;
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, BagLayouts,
    ::testing::Values(Layout{"--layout velodyne", false, false}, Layout{"--layout velodyne --compression lz4", false, false},
                      Layout{"--layout velodyne --compression bz2", false, false},
                      Layout{"--layout ouster", false, true},
                      Layout{"--layout float64 --bigendian --rows 4", true, false},
                      Layout{"--layout velodyne --rows 3 --compression lz4", false, false}));

TEST(Bag, NegativePointTimesShiftTheSweepStamp) {
  REQUIRE_PYTHON_ROSBAG();
  TempDir tmp("bagneg");
  SourceOptions so;
  so.time_start = -0.1;  // the driver stamped the end of the sweep
  const SourceData src = make_source(tmp.path / "src", so);
  ASSERT_EQ(run_make_test_bag(tmp.path / "src", tmp.path / "n.bag", ""), 0);
  const auto sweeps = read_all(tmp.path / "n.bag", {});
  expect_sweeps_equal(src, sweeps, Layout{"", false, false});
  EXPECT_LT(sweeps[0].t, ros_stamp(src.stamps[0]) - 0.099);
}

TEST(Bag, DescribeListsTopicsCountsAndCompression) {
  REQUIRE_PYTHON_ROSBAG();
  TempDir tmp("bagdesc");
  make_source(tmp.path / "src", {});
  for (std::string comp : {"lz4", "bz2", "none"}) {
    const fs::path bag = tmp.path / (comp + ".bag");
    ASSERT_EQ(run_make_test_bag(tmp.path / "src", bag, "--compression " + comp), 0);
    std::ostringstream out;
    ASSERT_TRUE(describe_recording(bag, out));
    const std::string s = out.str();
    EXPECT_NE(s.find("compression: " + comp + " x"), std::string::npos) << s;
    EXPECT_NE(s.find("topic /velodyne_points [sensor_msgs/PointCloud2]: 3 messages"), std::string::npos) << s;
    EXPECT_NE(s.find("topic /imu/data [sensor_msgs/Imu]: 40 messages"), std::string::npos) << s;
  }
}

TEST(Bag, RigFileSuppliesExtrinsics) {
  REQUIRE_PYTHON_ROSBAG();
  TempDir tmp("bagrig");
  make_source(tmp.path / "src", {});
  ASSERT_EQ(run_make_test_bag(tmp.path / "src", tmp.path / "r.bag", ""), 0);
  Rig rig = default_rig();
  rig.lidars[0].T_body_sensor.translation() = Eigen::Vector3d(0.1, 0.2, 0.45);
  rig.lidars[0].rate_hz = 10;
  write_rig(tmp.path / "rig.yaml", rig);
  RecordingOptions o;
  o.rig_path = tmp.path / "rig.yaml";
  Recording rec = open_recording(tmp.path / "r.bag", o);
  EXPECT_LT((rec.rig.lidars[0].T_body_sensor.translation() - Eigen::Vector3d(0.1, 0.2, 0.45)).norm(), 1e-12);
}

}  // namespace
