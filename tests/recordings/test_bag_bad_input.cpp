// Bad bags: ambiguous or missing topics, wrong message types, PointCloud2 without x/y/z, files that
// are no bags or are cut short, malformed PointCloud2 layouts. Always a wearmap::Error naming the file.
#include <gtest/gtest.h>

#include "bag_fixture.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/bag.hpp"
#include "wearmap/io/recording.hpp"

using namespace wearmap;
using namespace rectest;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void drain(Recording& rec) {
  Sweep s;
  while (rec.lidars.at(0)->next(s)) {
  }
}

// One source, the bags the tests need (the writer takes ~1 s per bag, so they are made once).
class BadBags : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!python_rosbag_available()) return;
    dir_ = new TempDir("badbags");
    make_source(dir_->path / "src", {});
    ok_ = run_make_test_bag(dir_->path / "src", dir_->path / "two.bag", "--extra-cloud-topic /os_cloud") == 0 &&
          run_make_test_bag(dir_->path / "src", dir_->path / "noxyz.bag", "--layout noxyz") == 0 &&
          run_make_test_bag(dir_->path / "src", dir_->path / "strimu.bag", "--imu-as-string") == 0;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (!dir_) GTEST_SKIP() << "/usr/bin/python3 cannot import rosbag + sensor_msgs";
    ASSERT_TRUE(ok_) << "make_test_bag.py failed";
  }
  static fs::path bag(const std::string& name) { return dir_->path / name; }
  static TempDir* dir_;
  static bool ok_;
};
TempDir* BadBags::dir_ = nullptr;
bool BadBags::ok_ = false;

TEST_F(BadBags, TwoPointCloud2TopicsAreAmbiguousUntilOneIsChosen) {
  const std::string e = error_of([] { (void)open_recording(bag("two.bag")); });
  EXPECT_NE(e.find(bag("two.bag").string()), std::string::npos) << e;
  EXPECT_NE(e.find("several lidar topics, choose one with --lidar-topic"), std::string::npos) << e;
  EXPECT_NE(e.find("/velodyne_points [sensor_msgs/PointCloud2]"), std::string::npos) << e;
  EXPECT_NE(e.find("/os_cloud [sensor_msgs/PointCloud2]"), std::string::npos) << e;
  RecordingOptions o;
  o.lidar_topic = "/os_cloud";
  Recording rec = open_recording(bag("two.bag"), o);
  EXPECT_EQ(rec.lidars.at(0)->size_hint(), 3u);
}

TEST_F(BadBags, MissingOrWrongTypeTopicsAreErrorsListingTheTopics) {
  RecordingOptions o;
  o.lidar_topic = "/nope";
  std::string e = error_of([&] { (void)open_recording(bag("two.bag"), o); });
  EXPECT_NE(e.find("no topic /nope (topics: "), std::string::npos) << e;
  EXPECT_NE(e.find("/imu/data [sensor_msgs/Imu]"), std::string::npos) << e;
  o.lidar_topic = "/imu/data";
  e = error_of([&] { (void)open_recording(bag("two.bag"), o); });
  EXPECT_NE(e.find("topic /imu/data has type sensor_msgs/Imu, expected sensor_msgs/PointCloud2"), std::string::npos) << e;
  // an Imu topic that holds strings: ignored when automatic (no Imu topic), an error when asked for
  Recording rec = open_recording(bag("strimu.bag"));
  EXPECT_TRUE(rec.imu.empty());
  RecordingOptions oi;
  oi.imu_topic = "/imu/data";
  e = error_of([&] { (void)open_recording(bag("strimu.bag"), oi); });
  EXPECT_NE(e.find(bag("strimu.bag").string() + ": topic /imu/data has type std_msgs/String"), std::string::npos) << e;
}

TEST_F(BadBags, PointCloud2WithoutXyzIsAnErrorNamingTheMessage) {
  Recording rec = open_recording(bag("noxyz.bag"));
  const std::string e = error_of([&] { drain(rec); });
  EXPECT_NE(e.find(bag("noxyz.bag").string() + " /velodyne_points message 0: PointCloud2 without x, y and z fields (fields: a b c)"),
            std::string::npos) << e;
}

TEST_F(BadBags, NotABagAndCutBagsAreErrorsNamingTheFile) {
  const fs::path text = dir_->path / "text.bag";
  std::ofstream(text) << "hello\n";
  std::string e = error_of([&] { (void)open_recording(text); });
  EXPECT_EQ(e.rfind(text.string() + ": not a readable ROS1 bag", 0), 0u) << e;
  std::ostringstream out;
  e = error_of([&] { (void)describe_recording(text, out); });
  EXPECT_EQ(e.rfind(text.string() + ": ", 0), 0u) << e;
  // A bag cut anywhere: an error naming it, at open or while reading, never a crash.
  const auto bytes = read_bytes(bag("two.bag"));
  for (size_t cut : {size_t{13}, size_t{4200}, bytes.size() / 2, bytes.size() - 10}) {
    const fs::path p = dir_->path / ("cut" + std::to_string(cut) + ".bag");
    write_bytes(p, bytes, cut);
    e = error_of([&] {
      RecordingOptions o;
      o.lidar_topic = "/velodyne_points";
      Recording rec = open_recording(p, o);
      drain(rec);
      throw Error(p.string(), "read without error");  // acceptable too, as long as it was no crash
    });
    EXPECT_EQ(e.rfind(p.string(), 0), 0u) << cut << ": " << e;
  }
}

// Layout checks of the PointCloud2 decoder (no bag needed).
TEST(Cloud2Layout, RejectsFieldsOutsideThePointAndShortData) {
  std::vector<uint8_t> data(16 * 4, 0);
  Cloud2View v;
  v.width = 4;
  v.point_step = 16;
  v.row_step = 64;
  v.data = data.data();
  v.size = data.size();
  v.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}};
  EXPECT_EQ(cloud_from_pointcloud2(v).cloud.size(), 4u);
  v.fields[2].offset = 14;  // 14 + 4 > 16
  EXPECT_THROW(cloud_from_pointcloud2(v), Error);
  v.fields[2] = {"z", 8, 9, 1};  // datatype 9 does not exist
  EXPECT_THROW(cloud_from_pointcloud2(v), Error);
  v.fields[2] = {"z", 8, 7, 1};
  v.size = 63;
  EXPECT_THROW(cloud_from_pointcloud2(v), Error);
  v.size = 64;
  v.row_step = 32;  // < width * point_step
  EXPECT_THROW(cloud_from_pointcloud2(v), Error);
}

}  // namespace

// A /tf_static transform with a NaN (used for the rig when no --rig is given): an error naming the
// bag, the message and the transform.
TEST(BadBagTf, ANonFiniteStaticTransformIsAnError) {
  if (!python_rosbag_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import rosbag (python3-rosbag missing)";
  TempDir tmp("badtf");
  make_source(tmp.path / "src", {});
  {
    std::ofstream f(tmp.path / "tf.txt");
    f << "base_link velodyne 0 0 nan 0 0 0 1\n";
  }
  const fs::path bag = tmp.path / "tf.bag";
  ASSERT_EQ(run_make_test_bag(tmp.path / "src", bag, "--tf '" + (tmp.path / "tf.txt").string() + "'"), 0);
  const std::string e = error_of([&] { open_recording(bag); });
  EXPECT_NE(e.find(bag.string() + " /tf_static message 0: transform base_link -> velodyne is not finite"), std::string::npos)
      << e;
  RecordingOptions o;  // with a rig file the transforms are not read
  o.rig_path = tmp.path / "rig.yaml";
  Rig rig = default_rig();
  write_rig(*o.rig_path, rig);
  Recording rec = open_recording(bag, o);
  EXPECT_EQ(rec.lidars.size(), 1u);
}

// The lidar's frame may be the tree's root itself (the body): its extrinsic is the identity, the
// IMU's comes from the transform to it.
TEST(BagTf, ALidarFrameThatIsTheRootIsTheBody) {
  if (!python_rosbag_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import rosbag (python3-rosbag missing)";
  TempDir tmp("roottf");
  make_source(tmp.path / "src", {});
  {
    std::ofstream f(tmp.path / "tf.txt");
    f << "base_link imu_link 0.1 -0.2 0.3 0 0 0 1\n";
  }
  const fs::path bag = tmp.path / "root.bag";
  ASSERT_EQ(run_make_test_bag(tmp.path / "src", bag,
                              "--frame base_link --imu-frame imu_link --tf '" + (tmp.path / "tf.txt").string() + "'"),
            0);
  Recording rec = open_recording(bag);
  EXPECT_EQ(rec.rig.body_frame, "base_link");
  ASSERT_EQ(rec.rig.lidars.size(), 1u);
  EXPECT_TRUE(rec.rig.lidars[0].T_body_sensor.isApprox(Eigen::Isometry3d::Identity()));
  ASSERT_TRUE(rec.rig.imu);
  EXPECT_TRUE(rec.rig.imu->T_body_sensor.translation().isApprox(Eigen::Vector3d(0.1, -0.2, 0.3)));
}
