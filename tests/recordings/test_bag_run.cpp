// The bag run reproduces the dataset-folder run: a simulated walk is exported to a ROS1 bag by an
// independent writer (scripts/make_test_bag.py, python3-rosbag), then `wearmap run` on the bag (with
// --rig) and on the folder must give the same trajectory.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "bag_fixture.hpp"
#include <nlohmann/json.hpp>

#include "wearmap/core/pose.hpp"
#include "wearmap/eval/trajectory_metrics.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/dataset.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/io/tum.hpp"

using namespace rectest;
using namespace wearmap;

namespace {
constexpr double kBagEpoch = 1000.0;  // bag stamps = dataset times + 1000 s (ROS time 0 is "unset")

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// <lidar>/*.pcd + times.txt (+ imu.csv) -> the text layout make_test_bag.py reads.
void export_for_bag(const fs::path& dataset, const fs::path& src, const std::string& lidar = "lidar",
                    bool with_imu = true) {
  fs::create_directories(src);
  const auto files = list_sweep_files(dataset / lidar);
  const auto times = read_times(dataset / lidar / "times.txt");
  ASSERT_EQ(files.size(), times.size());
  std::ofstream stamps(src / "stamps.txt");
  for (size_t k = 0; k < files.size(); ++k) {
    const long long ns = std::llround((times[k] + kBagEpoch) * 1e9);
    stamps << ns / 1000000000LL << " " << ns % 1000000000LL << "\n";
    const PointCloud c = read_cloud(files[k]);
    std::ofstream out(src / ("sweep_" + std::to_string(k) + ".csv"));
    out << "x,y,z,intensity,ring,time\n";
    for (size_t i = 0; i < c.size(); ++i)
      out << num(c.xyz[i].x()) << "," << num(c.xyz[i].y()) << "," << num(c.xyz[i].z()) << "," << num(c.intensity[i])
          << "," << c.ring[i] << "," << num(c.time[i]) << "\n";
  }
  if (!with_imu) return;
  std::ofstream imu(src / "imu.csv");
  imu << "sec,nsec,qw,qx,qy,qz,wx,wy,wz,ax,ay,az,cov0\n";
  for (const ImuSample& s : read_imu_csv(dataset / "imu.csv")) {
    const long long ns = std::llround((s.t + kBagEpoch) * 1e9);
    imu << ns / 1000000000LL << "," << ns % 1000000000LL;
    for (double v : {s.q_ground_imu.w(), s.q_ground_imu.x(), s.q_ground_imu.y(), s.q_ground_imu.z(), s.gyro.x(),
                     s.gyro.y(), s.gyro.z(), s.accel.x(), s.accel.y(), s.accel.z(), 0.0})
      imu << "," << num(v);
    imu << "\n";
  }
}

int run(const std::string& args) {
  const std::string cmd = std::string(WEARMAP_CLI) + " " + args + " >/dev/null 2>&1";
  return std::system(cmd.c_str());
}
}  // namespace

// The inputs are not bit-identical: the Velodyne PointCloud2 layout stores the per-point time as
// float32 (the PCD sweeps keep double), so the first poses agree to ~1e-8 m. NDT then stops on a
// 1 mm / 1e-4 rad step, and the kinks of its cost at voxel faces turn such differences into
// differences of the order of that tolerance (measured: first 5 poses < 1e-6 m, max 3.1 mm /
// 0.037 deg over 20 sweeps). Asserted: 1 cm / 0.1 deg at every pose, 2 mm on average: an order
// of magnitude below the run's own ATE (~1.5 cm), i.e. the same trajectory.
TEST(BagRun, ReproducesTheDatasetFolderRunWithin1cmAnd0p1deg) {
  if (!python_rosbag_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import rosbag (python3-rosbag missing)";
  TempDir tmp("bagrun");
  const fs::path ds = tmp.path / "sim", src = tmp.path / "src", bag = tmp.path / "walk.bag";
  ASSERT_EQ(run("simulate --out '" + ds.string() + "' --duration 2 --no-vertical --seed 5"), 0);
  fs::create_directories(src);
  export_for_bag(ds, src);
  ASSERT_EQ(run_make_test_bag(src, bag, "--layout velodyne --compression lz4"), 0);

  ASSERT_EQ(run("run '" + ds.string() + "' --out '" + (tmp.path / "run_ds").string() + "' --evaluate false"), 0);
  ASSERT_EQ(run("run '" + bag.string() + "' --rig '" + (ds / "rig.yaml").string() + "' --out '" +
                (tmp.path / "run_bag").string() + "' --evaluate false"),
            0);
  const Trajectory a = read_tum(tmp.path / "run_ds" / "trajectory.tum");
  const Trajectory b = read_tum(tmp.path / "run_bag" / "trajectory.tum");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 15u);
  double max_t = 0, max_r = 0, sum_t = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(b[i].t - kBagEpoch, a[i].t, 1e-6) << "pose " << i;
    max_t = std::max(max_t, translation_error_m(a[i].T, b[i].T));
    sum_t += translation_error_m(a[i].T, b[i].T);
    if (i < 3) {
      EXPECT_LT(translation_error_m(a[i].T, b[i].T), 1e-5) << "pose " << i << " before NDT differences build up";
    }
    max_r = std::max(max_r, rotation_error_deg(a[i].T, b[i].T));
  }
  EXPECT_LT(max_t, 1e-2) << "max translation difference between the bag and the folder run (m)";
  EXPECT_LT(sum_t / a.size(), 2e-3) << "mean translation difference between the bag and the folder run (m)";
  EXPECT_LT(max_r, 0.1) << "max rotation difference between the bag and the folder run (deg)";
}

// Cartographer's 3D backpack bags: two VLP-16s on two PointCloud2 topics, each message one packet's
// slice of a rotation (x y z intensity, no ring, no per-point time), and an Imu topic. Here: a
// simulated walk with both lidars written so (76 slices per rotation, ~755 messages a second per
// topic), the rig naming the lidars 'horizontal' and 'vertical' (found in the topic names).
// The sweeps are joined again (split where the azimuth crosses 0, not where the simulator began
// them) and both lidars are mapped: the trajectory is checked against the ground truth, with the
// folder run (whole sweeps, per-point times) as the yardstick: ATE (SE(3)-aligned) <= 2 cm and
// within 1 cm of the folder run's; without per-point times each point takes its slice's stamp
// (<= 1.3 ms late, ~2 mm at walking speed).
TEST(BagRun, TwoLidarTopicsOfPacketSlicesAreJoinedIntoSweepsAndBothMapped) {
  if (!python_rosbag_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import rosbag (python3-rosbag missing)";
  TempDir tmp("bagslices");
  const fs::path ds = tmp.path / "sim", bag = tmp.path / "walk.bag";
  ASSERT_EQ(run("simulate --out '" + ds.string() + "' --duration 4 --seed 5"), 0);
  export_for_bag(ds, tmp.path / "src");
  export_for_bag(ds, tmp.path / "src2", "lidar2", false);
  ASSERT_EQ(run_make_test_bag(tmp.path / "src", bag,
                              "--layout xyzi --slices 76 --compression lz4 --lidar-topic /horizontal_laser_3d --src2 '" +
                                  (tmp.path / "src2").string() + "' --lidar2-topic /vertical_laser_3d --imu-topic /imu"),
            0);
  const fs::path out_ds = tmp.path / "run_ds", out_bag = tmp.path / "run_bag";
  ASSERT_EQ(run("run '" + ds.string() + "' --out '" + out_ds.string() + "' --evaluate false"), 0);
  ASSERT_EQ(run("run '" + bag.string() + "' --rig '" + (ds / "rig.yaml").string() + "' --out '" + out_bag.string() +
                "' --evaluate false"),
            0);
  const auto summary = [](const fs::path& dir) { return nlohmann::json::parse(std::ifstream(dir / "summary.json")); };
  const auto s_ds = summary(out_ds), s_bag = summary(out_bag);
  // 40 sweeps a lidar; the joined ones lose the partial turns at both ends of each topic.
  const int read_ds = s_ds["sweeps"]["read"], read_bag = s_bag["sweeps"]["read"];
  EXPECT_EQ(read_ds, 40);
  EXPECT_GE(read_bag, read_ds - 2);
  EXPECT_LE(read_bag, read_ds - 1);
  const int merged_bag = s_bag["sweeps"]["secondary_merged"];
  EXPECT_GE(merged_bag, read_bag - 2) << "the vertical lidar's sweeps are in the map";

  const Trajectory gt = read_tum(ds / "groundtruth.tum");
  const Trajectory bag_stamped = read_tum(out_bag / "trajectory.tum");
  Trajectory bag_traj;
  for (size_t i = 0; i < bag_stamped.size(); ++i) bag_traj.push_back(bag_stamped[i].t - kBagEpoch, bag_stamped[i].T);
  const AteResult a_ds = compute_ate(read_tum(out_ds / "trajectory.tum"), gt, true);
  const AteResult a_bag = compute_ate(bag_traj, gt, true);
  EXPECT_GE(a_bag.pairs, static_cast<size_t>(read_bag));
  EXPECT_LT(a_bag.rmse_m, 0.02) << "bag run ATE (m); folder run " << a_ds.rmse_m;
  EXPECT_LT(a_bag.rmse_m, a_ds.rmse_m + 0.01) << "bag run ATE (m) vs the folder run's";
  std::printf("slices bag: %d sweeps, %d vertical merged; ATE %.4f m (folder run %.4f m, %d sweeps)\n", read_bag,
              merged_bag, a_bag.rmse_m, a_ds.rmse_m, read_ds);
}

namespace {
// "parent child x y z qx qy qz qw" for make_test_bag.py --tf.
std::string tf_line(const std::string& parent, const std::string& child, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  const Eigen::Vector3d t = T.translation();
  return parent + " " + child + " " + num(t.x()) + " " + num(t.y()) + " " + num(t.z()) + " " + num(q.x()) + " " +
         num(q.y()) + " " + num(q.z()) + " " + num(q.w()) + "\n";
}
}  // namespace

// A bag that carries its calibration as /tf_static instead of a rig.yaml: the simulated walk's two
// lidars (the inclined one through an intermediate mount frame, its topic listed first) and the
// IMU. Without --rig the rig comes from the transforms (body = the tree's root, the upright lidar
// registering) and the walk is the one the folder run with rig.yaml less its initial_pose (which
// transforms do not give) finds: its poses relative to the first within 1 cm / 0.1 deg, the
// tolerance of the test above (measured: 4e-7 m, 4e-6 deg). (With the initial_pose the map frame
// is turned 178.7 deg and NDT's voxel grid with it: 1.5 cm / 0.24 deg apart after 3 s.)
TEST(BagRun, TheRigFromTfStaticGivesTheWalkOfTheRigFile) {
  if (!python_rosbag_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import rosbag (python3-rosbag missing)";
  TempDir tmp("bagtf");
  const fs::path ds = tmp.path / "sim", bag = tmp.path / "walk.bag", tf = tmp.path / "tf.txt";
  ASSERT_EQ(run("simulate --out '" + ds.string() + "' --duration 3 --seed 5"), 0);
  export_for_bag(ds, tmp.path / "src");
  export_for_bag(ds, tmp.path / "src2", "lidar2", false);
  const Rig rig = read_rig(ds / "rig.yaml");
  ASSERT_EQ(rig.lidars.size(), 2u);
  ASSERT_TRUE(rig.imu);
  Eigen::Isometry3d T_body_mount = Eigen::Isometry3d::Identity();
  T_body_mount.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1.0, 0.1).normalized()).toRotationMatrix();
  T_body_mount.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  {
    std::ofstream f(tf);
    f << tf_line("backpack", "level_vlp16", rig.lidars[0].T_body_sensor)
      << tf_line("backpack", "mount", T_body_mount)
      << tf_line("mount", "inclined_vlp16", T_body_mount.inverse() * rig.lidars[1].T_body_sensor)
      << tf_line("/backpack", "imu_link", rig.imu->T_body_sensor);
  }
  ASSERT_EQ(run_make_test_bag(tmp.path / "src", bag,
                              "--layout velodyne --lidar-topic /b_level_points --frame level_vlp16 --src2 '" +
                                  (tmp.path / "src2").string() +
                                  "' --lidar2-topic /a_inclined_points --frame2 inclined_vlp16 --imu-frame imu_link --tf '" +
                                  tf.string() + "'"),
            0);
  {
    Recording rec = open_recording(bag);
    EXPECT_EQ(rec.rig.body_frame, "backpack");
    ASSERT_EQ(rec.rig.lidars.size(), 2u);
    EXPECT_EQ(rec.rig.lidars[0].topic, "/b_level_points");
    EXPECT_EQ(rec.rig.lidars[1].topic, "/a_inclined_points");
    for (size_t i = 0; i < 2; ++i) {
      EXPECT_LT(translation_error_m(rec.rig.lidars[i].T_body_sensor, rig.lidars[i].T_body_sensor), 1e-9) << i;
      EXPECT_LT(rotation_error_deg(rec.rig.lidars[i].T_body_sensor, rig.lidars[i].T_body_sensor), 1e-7) << i;
    }
    ASSERT_TRUE(rec.rig.imu);
    EXPECT_LT(translation_error_m(rec.rig.imu->T_body_sensor, rig.imu->T_body_sensor), 1e-9);
    EXPECT_EQ(rec.lidars.size(), 2u);
  }
  ASSERT_EQ(std::system((std::string(WEARMAP_CLI) + " info '" + bag.string() + "' > '" + (tmp.path / "info.txt").string() +
                         "' 2>&1").c_str()), 0);
  std::ifstream info_file(tmp.path / "info.txt");
  const std::string info((std::istreambuf_iterator<char>(info_file)), std::istreambuf_iterator<char>());
  EXPECT_NE(info.find("rig (tf_static): body frame 'backpack'"), std::string::npos) << info;
  EXPECT_NE(info.find("lidar level_vlp16 (/b_level_points)"), std::string::npos) << info;
  EXPECT_NE(info.find("spin axis tilted 60.0 deg"), std::string::npos) << info;
  // The folder run with the rig file less its initial_pose, which a bag's transforms do not give.
  Rig no_initial = rig;
  no_initial.initial_pose.reset();
  write_rig(tmp.path / "rig_no_initial.yaml", no_initial);
  ASSERT_EQ(run("run '" + ds.string() + "' --rig '" + (tmp.path / "rig_no_initial.yaml").string() + "' --out '" +
                (tmp.path / "run_ds").string() + "' --evaluate false"),
            0);
  ASSERT_EQ(run("run '" + bag.string() + "' --out '" + (tmp.path / "run_bag").string() + "' --evaluate false"), 0);
  const Trajectory a = read_tum(tmp.path / "run_ds" / "trajectory.tum");
  const Trajectory b = read_tum(tmp.path / "run_bag" / "trajectory.tum");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 25u);
  double max_t = 0, max_r = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(b[i].t - kBagEpoch, a[i].t, 1e-6) << "pose " << i;
    const Eigen::Isometry3d ra = a[0].T.inverse() * a[i].T, rb = b[0].T.inverse() * b[i].T;
    max_t = std::max(max_t, translation_error_m(ra, rb));
    max_r = std::max(max_r, rotation_error_deg(ra, rb));
  }
  EXPECT_LT(max_t, 1e-2) << "max difference of the poses relative to the first (m)";
  EXPECT_LT(max_r, 0.1) << "max rotation difference (deg)";
  std::printf("tf_static bag: %zu poses, max relative difference %.2e m / %.2e deg\n", a.size(), max_t, max_r);
}
