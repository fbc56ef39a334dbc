// The dataset contract (DATASET.md): rig.yaml, imu.csv, times.txt, reference.yaml, sweep ordering.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <unistd.h>

#include "wearmap/core/error.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/io/dataset.hpp"
#include "wearmap/io/recording.hpp"

using namespace wearmap;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("wearmap_test_dataset_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
void write(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Rig, ReadsTheDatasetMdExampleExactly) {
  const fs::path d = temp_dir("rig");
  write(d / "rig.yaml", R"(body_frame: backpack
lidars:
  - name: horizontal
    dir: lidar
    model: VLP-16
    rate_hz: 10
    T_body_sensor: {xyz: [0.0, 0.0, 0.45], rpy_deg: [0.0, 0.0, 0.0]}
  - name: vertical
    dir: lidar2
    model: VLP-16
    rate_hz: 10
    T_body_sensor: {xyz: [0.0, -0.15, 0.2], rpy_deg: [0.0, 60.0, 0.0]}
imu:
  T_body_sensor: {xyz: [0.0, -0.1, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
  roll_pitch_stddev_deg: 0.2
  heading_stddev_deg: 0.2
initial_pose:
  xyz: [0, 0, 0]
  rpy_deg: [0, 0, 0]
)");
  Rig rig = read_rig(d / "rig.yaml");
  EXPECT_EQ(rig.body_frame, "backpack");
  ASSERT_EQ(rig.lidars.size(), 2u);
  EXPECT_EQ(rig.lidars[1].dir, "lidar2");
  EXPECT_NEAR(rig.lidars[0].T_body_sensor.translation().z(), 0.45, 1e-12);
  // pitch 60 deg: the sensor's x axis points 60 deg below the body's x-y plane (Ry rotates x to -z).
  const Eigen::Vector3d x = rig.lidars[1].T_body_sensor.linear() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x.z(), -std::sin(60.0 * M_PI / 180.0), 1e-12);
  ASSERT_TRUE(rig.imu.has_value());
  EXPECT_NEAR(rig.imu->T_body_sensor.translation().y(), -0.1, 1e-12);
  ASSERT_TRUE(rig.initial_pose.has_value());

  // Round trip through write_rig: poses within 1e-9 m / 1e-9 deg.
  write_rig(d / "rig2.yaml", rig);
  Rig back = read_rig(d / "rig2.yaml");
  ASSERT_EQ(back.lidars.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_LT(translation_error_m(back.lidars[i].T_body_sensor, rig.lidars[i].T_body_sensor), 1e-9);
    EXPECT_LT(rotation_error_deg(back.lidars[i].T_body_sensor, rig.lidars[i].T_body_sensor), 1e-9);
  }
  fs::remove_all(d);
}

TEST(Rig, UnknownKeyAndMissingExtrinsicAreNamed) {
  const fs::path d = temp_dir("rigbad");
  write(d / "a.yaml", "lidars:\n  - name: h\n    T_body_sensor: {xyz: [0,0,0]}\n    rate: 10\n");
  std::string e = error_of([&] { read_rig(d / "a.yaml"); });
  EXPECT_NE(e.find("unknown key 'rate'"), std::string::npos) << e;
  EXPECT_NE(e.find("a.yaml:4"), std::string::npos) << e;
  write(d / "b.yaml", "lidars:\n  - name: h\n    dir: lidar\n");
  e = error_of([&] { read_rig(d / "b.yaml"); });
  EXPECT_NE(e.find("missing extrinsic"), std::string::npos) << e;
  write(d / "c.yaml", "lidars: [ {name: h, T_body_sensor: {xyz: [0, 0]}} ]\n");
  e = error_of([&] { read_rig(d / "c.yaml"); });
  EXPECT_NE(e.find("list of 3 numbers"), std::string::npos) << e;
  write(d / "d.yaml", "lidars: [\n");
  e = error_of([&] { read_rig(d / "d.yaml"); });
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
  fs::remove_all(d);
}

TEST(Imu, ReadsRatesRejectsBackwardsTimeAndNaN) {
  const fs::path d = temp_dir("imu");
  std::vector<ImuSample> s(3);
  for (int i = 0; i < 3; ++i) {
    s[i].t = 0.005 * i;
    s[i].q_ground_imu = Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ()));
    s[i].has_rates = true;
    s[i].gyro = {0.01 * i, 0, 0.1};
    s[i].accel = {0, 0, 9.81};
  }
  write_imu_csv(d / "imu.csv", s);
  auto back = read_imu_csv(d / "imu.csv");
  ASSERT_EQ(back.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(back[i].t, s[i].t);  // shortest round-trip text: exact
    EXPECT_EQ(back[i].q_ground_imu.coeffs(), s[i].q_ground_imu.coeffs());
    EXPECT_EQ(back[i].gyro, s[i].gyro);
  }
  write(d / "bad1.csv", "t,qw,qx,qy,qz\n0.1,1,0,0,0\n0.05,1,0,0,0\n");
  EXPECT_NE(error_of([&] { read_imu_csv(d / "bad1.csv"); }).find("bad1.csv:3: IMU timestamps must increase"), std::string::npos);
  write(d / "bad2.csv", "t,qw,qx,qy,qz\n0.1,nan,0,0,0\n");
  EXPECT_NE(error_of([&] { read_imu_csv(d / "bad2.csv"); }).find("bad2.csv:2"), std::string::npos);
  write(d / "bad3.csv", "time,qw,qx,qy,qz\n");
  EXPECT_NE(error_of([&] { read_imu_csv(d / "bad3.csv"); }).find("bad IMU header"), std::string::npos);
  write(d / "bad4.csv", "t,qw,qx,qy,qz\n0.1,1,0,zero,0\n");
  EXPECT_NE(error_of([&] { read_imu_csv(d / "bad4.csv"); }).find("not a number: 'zero'"), std::string::npos);
  fs::remove_all(d);
}

TEST(Times, StrictlyIncreasingAndRoundTripExact) {
  const fs::path d = temp_dir("times");
  std::vector<double> t{1700000000.1, 1700000000.2, 1700000000.30000001};
  write_times(d / "times.txt", t);
  EXPECT_EQ(read_times(d / "times.txt"), t);
  write(d / "bad.txt", "1.0\n1.0\n");
  EXPECT_NE(error_of([&] { read_times(d / "bad.txt"); }).find("bad.txt:2"), std::string::npos);
  fs::remove_all(d);
}

TEST(Reference, ReadsBoxesAndRejectsOneBox) {
  const fs::path d = temp_dir("ref");
  std::vector<ReferenceDistance> refs(1);
  refs[0].name = "Room 1 length";
  refs[0].value_m = 6.156;
  refs[0].between[0] = {{0.0, 1.0, 0.5}, {0.3, 5.0, 2.0}};
  refs[0].between[1] = {{5.9, 1.0, 0.5}, {6.4, 5.0, 2.0}};
  write_reference(d / "reference.yaml", refs);
  auto back = read_reference(d / "reference.yaml");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].name, "Room 1 length");
  EXPECT_DOUBLE_EQ(back[0].value_m, 6.156);
  EXPECT_EQ(back[0].between[1].max, Eigen::Vector3d(6.4, 5.0, 2.0));
  write(d / "bad.yaml", "distances:\n  - name: x\n    value: 1\n    between:\n      - {min: [0,0,0], max: [1,1,1]}\n");
  EXPECT_NE(error_of([&] { read_reference(d / "bad.yaml"); }).find("exactly 2 boxes"), std::string::npos);
  fs::remove_all(d);
}

TEST(Sweeps, NaturalNameOrder) {
  const fs::path d = temp_dir("sweeps");
  for (const char* n : {"10.pcd", "2.pcd", "1.pcd", "0.pcd", "notes.md", "times.txt"}) write(d / n, "");
  auto files = list_sweep_files(d);
  ASSERT_EQ(files.size(), 4u);
  EXPECT_EQ(files[0].filename(), "0.pcd");
  EXPECT_EQ(files[2].filename(), "2.pcd");
  EXPECT_EQ(files[3].filename(), "10.pcd");
  fs::remove_all(d);
}

TEST(Recording, DatasetFolderTimesMismatchIsAnError) {
  const fs::path d = temp_dir("rec");
  fs::create_directories(d / "lidar");
  const std::string pcd = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
                          "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n";
  write(d / "lidar" / "0.pcd", pcd);
  write(d / "lidar" / "1.pcd", pcd);
  write(d / "lidar" / "times.txt", "0.0\n");
  std::string e = error_of([&] { open_recording(d); });
  EXPECT_NE(e.find("has 1 timestamps for 2 sweep files"), std::string::npos) << e;
  write(d / "lidar" / "times.txt", "5.0\n5.1\n");
  Recording rec = open_recording(d);
  EXPECT_EQ(rec.kind, "dataset");
  ASSERT_EQ(rec.lidars.size(), 1u);
  Sweep s;
  ASSERT_TRUE(rec.lidars[0]->next(s));
  EXPECT_EQ(s.t, 5.0);
  ASSERT_EQ(s.cloud.size(), 1u);
  EXPECT_EQ(s.cloud.xyz[0], Eigen::Vector3d(1, 2, 3));
  ASSERT_TRUE(rec.lidars[0]->next(s));
  EXPECT_FALSE(rec.lidars[0]->next(s));
  EXPECT_NE(error_of([&] { open_recording(d / "nope"); }).find("no such file"), std::string::npos);
  fs::remove_all(d);
}
