// The real VLP-16 capture (Kitware VeloView test data) against VeloView's expected decoding
// (veloview-expected.test): frame sizes, frame 16's first and last points, frame count.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "helpers.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/io/velodyne.hpp"
#include "wearmap/preprocess/filters.hpp"
#include "wearmap/registration/registration.hpp"

using namespace wearmap;

namespace {

std::filesystem::path fs_path_expected() {
  return std::filesystem::path(WEARMAP_SHARED_DATA) / "vlp16-indoor-static" / "veloview-expected.test";
}

struct Expected {
  size_t frame_count = 0;
  std::map<int, size_t> counts;
  struct Pt { int frame; size_t index; double x, y, z, intensity; };
  std::vector<Pt> points;
};

// Reads the expected file rather than hard-coding its numbers.
Expected read_expected() {
  std::ifstream in(fs_path_expected());
  Expected e;
  std::string line;
  int frame = -1;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string key;
    s >> key;
    if (key == "frame_count") s >> e.frame_count;
    else if (key == "frame") s >> frame;
    else if (key == "point_count") s >> e.counts[frame];
    else if (key == "point_values") {
      Expected::Pt p{frame, 0, 0, 0, 0, 0};
      s >> p.index >> p.x >> p.y >> p.z >> p.intensity;
      e.points.push_back(p);
    }
  }
  return e;
}

std::vector<Sweep> decode_all(const PcapOptions& o) {
  Vlp16PcapStream stream(rectest::shared_pcap(), o);
  std::vector<Sweep> out;
  Sweep s;
  while (stream.next(s)) out.push_back(std::move(s));
  return out;
}

}  // namespace

TEST(Vlp16Real, FrameCountsAndPointsMatchVeloViewWithin1mm) {
  if (!std::filesystem::exists(rectest::shared_pcap())) GTEST_SKIP() << "shared VLP-16 capture not found";
  const Expected e = read_expected();
  ASSERT_EQ(e.frame_count, 52u);
  ASSERT_EQ(e.points.size(), 2u);
  PcapOptions o;
  o.keep_partial = true;  // VeloView numbers the partial first frame 0
  o.velodyne.frame = VelodyneFrame::VeloView;
  const auto sweeps = decode_all(o);
  ASSERT_EQ(sweeps.size(), e.frame_count);
  for (const auto& [frame, count] : e.counts) EXPECT_EQ(sweeps[frame].cloud.size(), count) << "frame " << frame;
  for (const auto& p : e.points) {
    const PointCloud& c = sweeps[p.frame].cloud;
    ASSERT_LT(p.index, c.size());
    const Eigen::Vector3d want(p.x, p.y, p.z);
    EXPECT_LT((c.xyz[p.index] - want).norm(), 1e-3) << "frame " << p.frame << " point " << p.index << ": "
                                                    << c.xyz[p.index].transpose() << " vs " << want.transpose();
    EXPECT_EQ(c.intensity[p.index], p.intensity);
  }
}

TEST(Vlp16Real, PartialRotationsDroppedByDefault) {
  if (!std::filesystem::exists(rectest::shared_pcap())) GTEST_SKIP();
  PcapOptions all;
  all.keep_partial = true;
  const auto with = decode_all(all);
  const auto without = decode_all(PcapOptions{});
  ASSERT_EQ(without.size() + 2, with.size());
  for (size_t k = 0; k < without.size(); ++k) {
    EXPECT_EQ(without[k].index, k);
    EXPECT_EQ(without[k].cloud.size(), with[k + 1].cloud.size());
    EXPECT_DOUBLE_EQ(without[k].t, with[k + 1].t);
  }
}

TEST(Vlp16Real, RosFrameIsVeloViewRotatedMinus90DegAboutZ) {
  if (!std::filesystem::exists(rectest::shared_pcap())) GTEST_SKIP();
  PcapOptions vv;
  vv.velodyne.frame = VelodyneFrame::VeloView;
  const auto a = decode_all(vv);
  const auto b = decode_all(PcapOptions{});
  ASSERT_EQ(a.size(), b.size());
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (size_t k = 0; k < a.size(); k += 7)
    for (size_t i = 0; i < a[k].cloud.size(); ++i)
      ASSERT_LT((Rz * a[k].cloud.xyz[i] - b[k].cloud.xyz[i]).norm(), 1e-9);
}

TEST(Vlp16Real, RingsTimesAndSweepClock) {
  if (!std::filesystem::exists(rectest::shared_pcap())) GTEST_SKIP();
  const auto sweeps = decode_all(PcapOptions{});
  ASSERT_EQ(sweeps.size(), 50u);
  for (size_t k = 0; k < sweeps.size(); ++k) {
    const PointCloud& c = sweeps[k].cloud;
    ASSERT_TRUE(c.has_ring() && c.has_time() && c.has_intensity());
    c.check_consistent();
    EXPECT_EQ(c.time.front(), 0.0);
    for (size_t i = 0; i < c.size(); ++i) {
      // ring = rank of the laser's elevation, so the point's elevation identifies it (0.01 deg).
      const double el = std::atan2(c.xyz[i].z(), c.xyz[i].head<2>().norm()) * 180.0 / M_PI;
      ASSERT_NEAR(el, -15.0 + 2.0 * c.ring[i], 0.01) << "sweep " << k << " point " << i;
      if (i > 0) { ASSERT_GE(c.time[i], c.time[i - 1]); }
    }
    // 20 Hz: a rotation lasts 50 ms; the last point fires less than one packet (1.33 ms) before the next sweep.
    EXPECT_NEAR(c.time.back(), 0.05, 2e-3) << "sweep " << k;
    if (k > 0) { EXPECT_NEAR(sweeps[k].t - sweeps[k - 1].t, 0.05, 1e-3) << "sweep " << k; }
  }
  // Sweep times are the pcap record time of the first data packet + lidar clock: the capture began
  // at 1415069209.556942 (first record), and sweep 0 begins within the first rotation.
  EXPECT_GT(sweeps[0].t, 1415069209.556);
  EXPECT_LT(sweeps[0].t, 1415069209.556942 + 0.05);
}

// The capture is static: consecutive sweeps registered with NDT give the identity within the
// noise, |t| < 2 cm and angle < 0.2 deg, from identity and from a 10 cm / 2 deg perturbed guess.
TEST(Vlp16Real, ConsecutiveStaticSweepsRegisterToIdentityWithin2cmAnd0_2deg) {
  if (!std::filesystem::exists(rectest::shared_pcap())) GTEST_SKIP();
  const auto sweeps = decode_all(PcapOptions{});
  RegistrationSettings s;
  s.resolution_m = 0.5;
  s.coarse_resolutions_m = {1.5};
  s.num_threads = 2;
  const Eigen::Isometry3d perturbed =
      pose_from_xyz_rpy_deg(Eigen::Vector3d(0.08, -0.06, 0.02), Eigen::Vector3d(0.5, -0.5, 2.0));
  for (size_t k : {3u, 24u, 45u}) {
    const PointCloud source = voxel_downsample(sweeps[k + 1].cloud, 0.1);
    for (const Eigen::Isometry3d& init : {Eigen::Isometry3d(Eigen::Isometry3d::Identity()), perturbed}) {
      const RegistrationResult r = align(sweeps[k].cloud.xyz, source.xyz, init, s);
      EXPECT_LT(r.T_target_source.translation().norm(), 0.02) << "sweeps " << k << "-" << k + 1;
      EXPECT_LT(rotation_angle_rad(r.T_target_source.rotation()) * 180.0 / M_PI, 0.2) << "sweeps " << k << "-" << k + 1;
    }
  }
}
