// Divergence injection (issue 7): a bad sweep put into a short simulated walk must be flagged in
// frames.csv, handled (retried, or left out of the map with the IMU + motion-model pose), and must
// not corrupt the map: ATE against the simulator's ground truth and the reference distances stay
// within the tolerances stated in each test.
#include <cstdio>

#include "divergence_util.hpp"
#include "wearmap/mapping/outputs.hpp"
#include "wearmap/sim/site.hpp"

using namespace divtest;
using wearmap::RunResult;

namespace {

// The simulated walks live in one temporary folder, removed when the test program ends.
struct RemoveTempRoot : ::testing::Environment {
  void TearDown() override { fs::remove_all(temp_root()); }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new RemoveTempRoot);

const wearmap::sim::Site& floor_site() {
  static const wearmap::sim::Site s = wearmap::sim::builtin_site("university-floor");
  return s;
}

// The 8 s university-floor walk (sweeps 0..79) the injections replace sweeps of.
const fs::path& base_walk() {
  static const fs::path p = simulate("base", floor_site(), 8.0);
  return p;
}

void print_health(const char* what, const RunResult& r) {
  double lo = 1e300, hi = 0.0;
  for (const auto& f : r.frames)
    if (f.has_pose && f.points > 0 && f.iterations > 0) {
      const double v = f.min_eigenvalue / double(f.points);
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
  std::printf("[%s] ATE %.4f m, ref RMSE %.4f m (%zu ok), min eig/pt [%.4g, %.4g], flags: %s\n", what,
              r.evaluation.ate_aligned.rmse_m, r.evaluation.reference.rmse_m, r.evaluation.reference.ok_count, lo, hi,
              flag_summary(r).c_str());
  for (const auto& c : r.evaluation.reference.checks)
    std::printf("    %-16s ref %.4f measured %.4f error %+.4f %s\n", c.name.c_str(), c.reference_m, c.measured_m,
                c.error_m, c.ok ? "" : c.warning.c_str());
}

// ATE (SE(3)-aligned) below ate_m, nothing outside the building, and every fitted reference whose
// name starts with `prefix` within ref_m of the truth (at least `min_refs` of them fitted).
void expect_map_correct(const RunResult& r, const wearmap::sim::Site& site, double ate_m, double ref_m,
                        const std::string& prefix = "", size_t min_refs = 2) {
  ASSERT_TRUE(r.evaluation.has_groundtruth);
  EXPECT_LT(r.evaluation.ate_aligned.rmse_m, ate_m) << "ATE (m), SE(3)-aligned";
  ASSERT_TRUE(r.evaluation.has_reference);
  size_t judged = 0;
  for (const auto& c : r.evaluation.reference.checks) {
    if (!c.ok || c.name.rfind(prefix, 0) != 0) continue;
    ++judged;
    EXPECT_LT(std::abs(c.error_m), ref_m) << c.name << ": reference-distance error (m)";
  }
  EXPECT_GE(judged, min_refs) << "fitted references named '" << prefix << "...'";
  EXPECT_EQ(points_outside(r.map.load(), site, 0.5), 0u) << "map points outside the (closed) building";
}

// The 8 s walks stay in lecture room R1 and see the corridor only through its back door: the
// corridor references fitted to those glimpses are 3-6 cm off in runs without any injection too,
// so the injection tests judge R1's three references (length, width, height), within 1 cm.
void expect_r1_correct(const RunResult& r) { expect_map_correct(r, floor_site(), 0.05, 0.01, "R1", 3); }

}  // namespace

// The default 10 s walk (both LiDARs): no degenerate flag, no fallback. ATE < 3 cm, every fitted
// reference (at least 4) within 2 cm.
TEST(Divergence, NormalWalkRaisesNoFalseFlags) {
  const fs::path walk = simulate("normal10", floor_site(), 10.0, true, 0.25, 5);
  const RunResult r = run(walk);
  print_health("normal 10 s", r);
  EXPECT_TRUE(frames_with(r, "degenerate").empty()) << flag_summary(r);
  EXPECT_TRUE(frames_with(r, "fallback").empty()) << flag_summary(r);
  EXPECT_EQ(r.stats.registered, r.stats.sweeps);
  expect_map_correct(r, floor_site(), 0.03, 0.02, "", 4);
}

// The walk with an injected sweep 50: that sweep (only) falls back, frames.csv says so, and R1's
// references stay within tolerance.
static void expect_sweep_50_falls_back(const fs::path& walk, const char* label) {
  const RunResult r = run(walk);
  print_health(label, r);
  ASSERT_GT(r.frames.size(), 50u);
  const auto& f = r.frames[50];
  EXPECT_TRUE(has_flag(f, "fallback")) << f.flags;
  EXPECT_NE(csv_row(r, 50).find("fallback"), std::string::npos) << csv_row(r, 50);
  EXPECT_EQ(r.stats.fallback, 1u) << flag_summary(r);
  expect_r1_correct(r);
}

// (a) Sweep 50 replaced by 20000 random points in a 40 x 40 x 6 m box: flagged, left out of the map
// (fallback). Tolerances: ATE < 5 cm, R1's references within 1 cm, nothing outside the building.
TEST(Divergence, GarbageSweepFallsBackAndLeavesTheMapIntact) {
  expect_sweep_50_falls_back(with_sweep(base_walk(), "garbage", 50, garbage_sweep(20000, 7)), "garbage");
}

// (b) Sweep 50 replaced by the same-time sweep of the other built-in site (lab-corridor): flagged,
// left out of the map. Tolerances as (a).
TEST(Divergence, SweepOfAnotherBuildingFallsBack) {
  const fs::path other = simulate("other", wearmap::sim::builtin_site("lab-corridor"), 5.2);
  expect_sweep_50_falls_back(with_sweep(base_walk(), "other_building", 50, read_sweep(other, 50)), "other building");
}

// A sweep whose points all lie on one plane (the floor, 1.8 m below the LiDAR) is flagged
// degenerate (and, matching only the floor, left out). Tolerances as (a).
TEST(Divergence, SinglePlaneSweepIsFlaggedDegenerate) {
  wearmap::PointCloud plane;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> xy(-8.0, 8.0), t(0.0, 0.0999);
  for (int i = 0; i < 15000; ++i) {
    const Eigen::Vector3d p(xy(rng), xy(rng), -1.8);
    if (p.head<2>().norm() < 1.5) continue;
    plane.xyz.push_back(p);
    plane.time.push_back(t(rng));
  }
  std::sort(plane.time.begin(), plane.time.end());
  const fs::path walk = with_sweep(base_walk(), "plane", 50, plane);
  const RunResult r = run(walk);
  print_health("single plane", r);
  ASSERT_GT(r.frames.size(), 50u);
  EXPECT_TRUE(has_flag(r.frames[50], "degenerate")) << r.frames[50].flags;
  EXPECT_NE(csv_row(r, 50).find("degenerate"), std::string::npos) << csv_row(r, 50);
  EXPECT_TRUE(has_flag(r.frames[50], "fallback")) << r.frames[50].flags;
  expect_r1_correct(r);
}

// (c) A real sudden turn: the walk's corners smoothed with sigma 0.1 s instead of 0.25 s, so the
// first corner (t = 2.3-2.8 s, sweeps 23-27) turns 90 deg in ~0.3 s, up to 42 deg per sweep. With
// the IMU the guess is pre-rotated and nothing is flagged. Without it the constant-velocity guess
// is 15-25 deg off on the turn's sweeps: they must be flagged (jump), recovered by the multi-start
// retry (none left out), and the map stays correct.
TEST(Divergence, SuddenNinetyDegreeTurn) {
  const fs::path walk = simulate("turn", floor_site(), 8.0, false, 0.1);
  const RunResult with_imu = run(walk);
  print_health("fast turn, IMU", with_imu);
  EXPECT_EQ(with_imu.stats.fallback, 0u) << flag_summary(with_imu);
  expect_r1_correct(with_imu);
  wearmap::RunConfig off;
  off.imu = "off";
  const RunResult no_imu = run(walk, off);
  print_health("fast turn, no IMU", no_imu);
  EXPECT_EQ(no_imu.stats.fallback, 0u) << flag_summary(no_imu);
  const std::vector<size_t> jumps = frames_with(no_imu, "jump");
  EXPECT_GE(jumps.size(), 2u) << flag_summary(no_imu);
  for (size_t k : jumps) {
    EXPECT_GE(k, 23u) << flag_summary(no_imu);
    EXPECT_LE(k, 28u) << flag_summary(no_imu);
    EXPECT_TRUE(has_flag(no_imu.frames[k], "recovered")) << no_imu.frames[k].flags;
    EXPECT_NE(csv_row(no_imu, k).find("recovered"), std::string::npos) << csv_row(no_imu, k);
  }
  expect_r1_correct(no_imu);
}

// (d) A 60 m featureless corridor, walked 14 m along its middle: degenerate along the axis. The
// map must not stretch: corridor length (end wall to end wall) within 2 cm, ATE < 5 cm.
TEST(Divergence, FeaturelessCorridorIsFlaggedAndDoesNotStretch) {
  const wearmap::sim::Site site = wearmap::sim::load_site(fs::path(WEARMAP_SOURCE_DIR) / "tests/divergence/long_corridor.yaml");
  const fs::path walk = simulate("corridor", site, 12.0, true);
  const RunResult r = run(walk);
  print_health("corridor", r);
  const size_t degenerate = frames_with(r, "degenerate").size();
  EXPECT_GT(degenerate, r.frames.size() / 2) << flag_summary(r);
  EXPECT_EQ(r.stats.fallback, 0u) << "degenerate sweeps are kept (a retry cannot add geometry)";
  expect_map_correct(r, site, 0.05, 0.02, "", 2);
}
