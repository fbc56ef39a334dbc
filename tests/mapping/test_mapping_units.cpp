// Unit tests of the mapping parts: config YAML round trip, deskew, voxel maps, IMU track, health.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "wearmap/core/error.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/mapping/config.hpp"
#include "wearmap/mapping/health.hpp"
#include "wearmap/mapping/imu_track.hpp"
#include "wearmap/mapping/sweep_prep.hpp"
#include "wearmap/mapping/voxel_map.hpp"
#include "wearmap/preprocess/deskew.hpp"

namespace fs = std::filesystem;
using namespace wearmap;

namespace {
fs::path temp_file(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("wearmap_mapping_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p;
}
}  // namespace

TEST(RunConfig, YamlRoundTripKeepsEveryField) {
  RunConfig c;
  c.mode = "scan-to-scan";
  c.ndt_resolution_m = 0.7;
  c.body_box_min_m = {-1.0, -2.0, -3.0};
  c.evaluate = false;
  c.max_sweeps = 17;
  const fs::path p = temp_file("rt.yaml", to_yaml(c));
  const RunConfig d = load_run_config(p);
  EXPECT_EQ(to_json(c), to_json(d));
  EXPECT_EQ(d.mode, "scan-to-scan");
  EXPECT_DOUBLE_EQ(d.body_box_min_m[1], -2.0);
  fs::remove(p);
}

TEST(RunConfig, DataRunYamlListsEveryKeyAtItsDefault) {
  // data/run.yaml says "These are the defaults": every field present (to_yaml has them all) and equal.
  const fs::path p = fs::path(WEARMAP_SOURCE_DIR) / "data" / "run.yaml";
  EXPECT_EQ(to_json(load_run_config(p)), to_json(RunConfig{}));
  std::ifstream in(p);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const nlohmann::json defaults = nlohmann::json::parse(to_json(RunConfig{}));
  ASSERT_GE(defaults.size(), 30u);  // parsed as an object (39 keys in session 6)
  for (const auto& item : defaults.items())
    EXPECT_NE(text.find("\n" + item.key() + ":"), std::string::npos) << item.key() << " is missing from " << p;
}

TEST(RunConfig, UnknownKeyIsAnErrorNamingKeyAndLine) {
  const fs::path p = temp_file("bad.yaml", "mode: scan-to-map\nndt_resolutoin_m: 1.0\n");
  try {
    load_run_config(p);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ndt_resolutoin_m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(":2"), std::string::npos) << e.what();
  }
  fs::remove(p);
}

TEST(RunConfig, BadValuesAreUsageErrors) {
  RunConfig c;
  c.mode = "scan-to-nowhere";
  EXPECT_THROW(validate(c), Error);
  RunConfig d;
  EXPECT_THROW(apply_setting(d, "no_such_key", "1"), Error);
  EXPECT_THROW(apply_setting(d, "reg_voxel_m", "abc"), Error);
  apply_setting(d, "reg_voxel_m", "0.3");
  EXPECT_DOUBLE_EQ(d.reg_voxel_m, 0.3);
  RunConfig e;
  apply_setting(e, "imu_fusion_time_constant_s", "-0.5");
  EXPECT_THROW(validate(e), Error) << "a negative time constant";
  apply_setting(e, "imu_fusion_time_constant_s", "0");
  EXPECT_NO_THROW(validate(e)) << "0 = the reported orientations";
  try {
    apply_setting(d, "map_formats", "las,xyz");
    validate(d);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_code(), 2);
  }
}

// A sensor moving at constant velocity (and turning) sees static points; deskewing with the true
// motion must put every point where the sensor at t = 0 would see it (tolerance 1 mm: the 1024
// motion samples over 0.1 s give <= 0.05 ms of time quantization, 0.5 mm at 17 m and 34 deg/s).
TEST(Deskew, ConstantVelocityRecoversStaticScene) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-10.0, 10.0), ut(0.0, 0.1);
  const double D = 0.1;
  Eigen::Matrix<double, 6, 1> xi;
  xi << 0.0, 0.0, 0.06, 0.15, 0.02, 0.0;  // over the sweep: 0.15 m and 3.4 deg (34 deg/s) yaw
  const Eigen::Isometry3d T_start_end = se3_exp(xi);
  const SweepMotion motion = constant_velocity_motion(T_start_end, D);
  PointCloud skewed;
  std::vector<Eigen::Vector3d> truth;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng) * 0.3);  // scene point in the t = 0 frame
    const double t = ut(rng);
    truth.push_back(p);
    skewed.xyz.push_back(motion(t).inverse() * p);  // what the sensor measured at t
    skewed.time.push_back(t);
  }
  const PointCloud fixed = deskew(skewed, T_start_end, D);
  double max_err = 0.0, max_skew = 0.0;
  for (size_t i = 0; i < truth.size(); ++i) {
    max_err = std::max(max_err, (fixed.xyz[i] - truth[i]).norm());
    max_skew = std::max(max_skew, (skewed.xyz[i] - truth[i]).norm());
  }
  EXPECT_LT(max_err, 1e-3) << "deskewed error (m)";
  EXPECT_GT(max_skew, 0.1) << "the test scene must actually be skewed";
}

// The positions-only deskew (what the odometry uses, into a reused buffer) is bit for bit the xyz
// of deskew(), and copies the positions when the cloud has no times.
TEST(Deskew, PositionsOnlyIsBitIdenticalToDeskew) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-15.0, 15.0), ut(0.0, 0.1);
  Eigen::Matrix<double, 6, 1> xi;
  xi << 0.01, -0.02, 0.3, 0.15, 0.02, 0.01;
  const SweepMotion motion = constant_velocity_motion(se3_exp(xi), 0.1);
  std::vector<Eigen::Vector3d> out(5, Eigen::Vector3d(7, 7, 7));
  for (int n : {3000, 200}) {  // the second, smaller cloud reuses the buffer
    PointCloud c;
    for (int i = 0; i < n; ++i) {
      c.xyz.push_back(Eigen::Vector3d(u(rng), u(rng), u(rng) * 0.3));
      c.time.push_back(ut(rng));
      c.intensity.push_back(static_cast<float>(i % 256));
    }
    deskew_positions(c, motion, out);
    const PointCloud ref = deskew(c, motion);
    ASSERT_EQ(out.size(), ref.size());
    for (size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], ref.xyz[i]) << i;
    EXPECT_NE(out[0], c.xyz[0]) << "the motion must move the points";
  }
  PointCloud no_time;
  no_time.xyz = {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 5, 6)};
  deskew_positions(no_time, motion, out);
  EXPECT_EQ(out, no_time.xyz);
}

TEST(Deskew, WithoutTimesReturnsCloudUnchanged) {
  PointCloud c;
  c.xyz = {Eigen::Vector3d(1, 2, 3)};
  const PointCloud d = deskew(c, [](double) { return Eigen::Isometry3d(Eigen::Translation3d(1, 0, 0)); });
  EXPECT_EQ(d.xyz[0], c.xyz[0]);
}

TEST(CentroidVoxelMap, CentroidsMatchBruteForce) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> times;
  for (int i = 0; i < 5000; ++i) pts.emplace_back(u(rng), u(rng), u(rng)), times.push_back(i);
  CentroidVoxelMap map(0.25);
  map.add(std::vector<Eigen::Vector3d>(pts.begin(), pts.begin() + 2500), {},
          std::vector<double>(times.begin(), times.begin() + 2500), 0);
  map.add(std::vector<Eigen::Vector3d>(pts.begin() + 2500, pts.end()), {},
          std::vector<double>(times.begin() + 2500, times.end()), 1);
  // Brute force: voxel of each point relative to the first point (the map's origin).
  std::map<std::array<long, 3>, std::pair<Eigen::Vector3d, int>> ref;
  for (const auto& p : pts) {
    const Eigen::Vector3d q = (p - pts[0]) / 0.25;
    auto [it, inserted] = ref.try_emplace({long(std::floor(q.x())), long(std::floor(q.y())), long(std::floor(q.z()))},
                                          Eigen::Vector3d::Zero(), 0);
    auto& e = it->second;
    e.first += p;
    e.second++;
  }
  const PointCloud c = map.cloud();
  ASSERT_EQ(c.size(), ref.size());
  // 1 um: the map sums float offsets from the voxel centre (40-byte voxel records); with ~80
  // points of |offset| <= 0.125 m per voxel here the float round-off is ~1e-8 m (was 1e-9 with
  // double sums).
  for (size_t i = 0; i < c.size(); ++i) {
    bool found = false;
    for (const auto& [k, v] : ref)
      if ((v.first / v.second - c.xyz[i]).norm() < 1e-6) found = true;
    EXPECT_TRUE(found) << "centroid " << i;
  }
  EXPECT_EQ(c.sweep[0], 0u);
}

TEST(NearPointMap, NearReturnsEveryPointWithinRadius) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 20000; ++i) pts.emplace_back(u(rng), u(rng), u(rng) * 0.1);
  NearPointMap map(0.01, 8.0);
  map.add(pts);
  const Eigen::Vector3d c(3.0, -7.0, 0.0);
  const auto near = map.near(c, 12.0);
  size_t inside = 0, returned_inside = 0;
  for (const auto& p : pts) inside += (p - c).norm() <= 12.0;
  for (const auto& p : near) returned_inside += (p - c).norm() <= 12.0;
  EXPECT_EQ(returned_inside, inside);
  EXPECT_LT(near.size(), pts.size() / 2) << "block culling should drop far points";
}

TEST(ImuTrack, SlerpAndExtrinsic) {
  std::vector<ImuSample> s(2);
  s[0].t = 0.0;
  s[1].t = 1.0;
  s[1].q_ground_imu = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const Eigen::Isometry3d T_body_imu = pose_from_xyz_rpy_deg({0, 0, 0}, {0, 0, 90});
  const ImuTrack track(s, T_body_imu);
  // R_ground_body = R_ground_imu * R_imu_body; at t = 0.5: yaw 45 - 90 = -45 deg.
  const Eigen::Vector3d rpy = rpy_from_rotation(track.q_ground_body(0.5).toRotationMatrix());
  EXPECT_NEAR(rpy.z() * 180 / M_PI, -45.0, 1e-9);
  EXPECT_NEAR(rotation_angle_rad(track.delta(0.0, 1.0)) * 180 / M_PI, 90.0, 1e-9);
}

TEST(Health, FlagsJumpAndImuDisagreement) {
  RunConfig c;
  RegistrationResult r;
  r.converged = true;
  r.num_points = 100;
  r.num_correspondences = 90;
  HealthInput in;
  in.reg = &r;
  in.T_result = Eigen::Isometry3d(Eigen::Translation3d(0.1, 0, 0));
  in.R_imu_prev_cur = Eigen::Matrix3d::Identity();
  EXPECT_TRUE(judge_registration(in, c).empty());
  in.T_result = Eigen::Isometry3d(Eigen::Translation3d(0.5, 0, 0));  // 0.5 m from the guess
  EXPECT_EQ(join_flags(judge_registration(in, c)), "jump");
  in.T_result = pose_from_xyz_rpy_deg({0, 0, 0}, {0, 0, 4});  // 4 deg vs IMU (3 deg allowed)
  EXPECT_EQ(join_flags(judge_registration(in, c)), "imu_disagree");
  r.converged = false;
  r.num_correspondences = 10;
  in.T_result = Eigen::Isometry3d::Identity();
  const auto flags = judge_registration(in, c);
  EXPECT_EQ(join_flags(flags), "not_converged|low_fitness");
  EXPECT_TRUE(needs_retry(flags));
  EXPECT_FALSE(needs_retry({"degenerate"}));
}

// prepare_sweep against a one-point-at-a-time reference: the same points (range, body box and
// non-finite filters), in the same order, moved into the body frame (exactly), attributes kept.
TEST(SweepPrep, MatchesAPointByPointReference) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-8.0, 8.0);
  PointCloud in;
  for (int i = 0; i < 5000; ++i) {
    Eigen::Vector3d p(u(rng), u(rng), 0.3 * u(rng));
    if (i % 97 == 0) p.x() = std::numeric_limits<double>::quiet_NaN();
    in.xyz.push_back(p);
    in.intensity.push_back(static_cast<float>(i % 256));
    in.ring.push_back(static_cast<uint16_t>(i % 16));
    in.time.push_back(1e-5 * i);
  }
  const Eigen::Isometry3d T = se3_exp((Eigen::Matrix<double, 6, 1>() << 0.1, -0.2, 0.3, 0.5, 0.1, 1.2).finished());
  SweepPrepSettings s;
  s.min_range_m = 1.5;
  s.max_range_m = 9.0;
  s.body_box = Eigen::AlignedBox3d(Eigen::Vector3d(-3.0, -3.0, -1.0), Eigen::Vector3d(3.0, 3.0, 3.0));
  SweepPrepStats st;
  const PointCloud out = prepare_sweep(in, T, s, &st);
  size_t k = 0, nonfinite = 0, range = 0, body = 0;
  for (size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector3d& p = in.xyz[i];
    if (!p.allFinite()) { ++nonfinite; continue; }
    if (p.norm() < s.min_range_m || p.norm() > s.max_range_m) { ++range; continue; }
    const Eigen::Vector3d q = T * p;
    if (s.body_box.contains(q)) { ++body; continue; }
    ASSERT_LT(k, out.size());
    EXPECT_EQ(out.xyz[k], q) << "point " << i;
    EXPECT_EQ(out.intensity[k], in.intensity[i]);
    EXPECT_EQ(out.ring[k], in.ring[i]);
    EXPECT_EQ(out.time[k], in.time[i]);
    ++k;
  }
  EXPECT_EQ(k, out.size());
  EXPECT_GT(range, 100u);
  EXPECT_GT(body, 100u);
  EXPECT_EQ(st.kept, out.size());
  EXPECT_EQ(st.dropped_nonfinite, nonfinite);
  EXPECT_EQ(st.dropped_range, range);
  EXPECT_EQ(st.dropped_body, body);
}
