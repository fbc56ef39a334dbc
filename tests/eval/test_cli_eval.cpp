// `wearmap eval` end to end: the real binary on files written here, checked against the library.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "wearmap/core/pose.hpp"
#include "wearmap/eval/trajectory_metrics.hpp"

namespace fs = std::filesystem;
using namespace wearmap;

namespace {

struct CliRun {
  int code = -1;
  std::string out;  // stdout + stderr
};

CliRun run_cli(const std::string& args) {
  CliRun r;
  const std::string cmd = std::string(WEARMAP_CLI) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("wearmap_test_cli_eval_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_tum_text(const fs::path& p, const Trajectory& t) {
  std::ofstream f(p);
  f.precision(17);
  f << "# t tx ty tz qx qy qz qw\n";
  for (const auto& s : t.poses()) {
    const Eigen::Quaterniond q(s.T.linear());
    const Eigen::Vector3d x = s.T.translation();
    f << s.t << " " << x.x() << " " << x.y() << " " << x.z() << " " << q.x() << " " << q.y() << " " << q.z() << " "
      << q.w() << "\n";
  }
}

}  // namespace

TEST(CliEval, TrajectoryModeMatchesLibrary) {
  const fs::path d = temp_dir("traj");
  Trajectory gt, est;
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 0.03);
  const Eigen::Isometry3d T_off = pose_from_xyz_rpy_deg({2, 1, 0}, {0, 0, 20});
  for (int i = 0; i <= 400; ++i) {
    const double t = 100.0 + 0.1 * i;
    const Eigen::Isometry3d T = pose_from_xyz_rpy({0.1 * i, 3.0 * std::sin(0.01 * i), 0.0}, {0, 0, 0.01 * i});
    gt.push_back(t, T);
    Eigen::Isometry3d E = T_off * T;
    E.translation() += Eigen::Vector3d(n(rng), n(rng), n(rng));
    est.push_back(t + 0.05, E);  // between gt samples: interpolated
  }
  write_tum_text(d / "gt.tum", gt);
  write_tum_text(d / "est.tum", est);
  const std::string files = "--trajectory " + (d / "est.tum").string() + " --groundtruth " + (d / "gt.tum").string();

  const CliRun r = run_cli("eval " + files + " --rpe-deltas 1,5 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  // Re-read what the CLI read (17 digits round-trip the doubles) and compute with the library.
  const AteResult ate = compute_ate(est, gt, true);
  EXPECT_NEAR(j["ate"]["rmse_m"].get<double>(), ate.rmse_m, 1e-9);
  EXPECT_EQ(j["ate"]["pairs"].get<size_t>(), ate.pairs);
  EXPECT_NEAR(ate.rmse_m, 0.03 * std::sqrt(3.0), 0.01) << "aligned ATE ~ the injected 3 cm per-axis noise";
  ASSERT_EQ(j["rpe"].size(), 2u);
  EXPECT_EQ(j["rpe"][1]["delta_m"].get<double>(), 5.0);
  EXPECT_GT(j["rpe"][1]["pairs"].get<size_t>(), 300u);

  const CliRun na = run_cli("eval " + files + " --no-align --json");
  ASSERT_EQ(na.code, 0) << na.out;
  EXPECT_NEAR(nlohmann::json::parse(na.out)["ate"]["rmse_m"].get<double>(), compute_ate(est, gt, false).rmse_m, 1e-9);

  const CliRun table = run_cli("eval " + files);
  ASSERT_EQ(table.code, 0) << table.out;
  EXPECT_NE(table.out.find("ATE (after SE(3) alignment"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("RPE"), std::string::npos);
  fs::remove_all(d);
}

TEST(CliEval, MapModeMeasuresWallDistance) {
  const fs::path d = temp_dir("map");
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> uy(1.0, 5.0), uz(0.5, 2.0);
  std::normal_distribution<double> nx(0.0, 0.005);
  {
    std::ofstream f(d / "map.pcd");
    const int n = 2000;
    f << "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << n << "\nHEIGHT 1\n"
      << "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA ascii\n";
    f.precision(10);
    for (int i = 0; i < n; ++i) f << (i % 2 ? 4.2 : 0.0) + nx(rng) << " " << uy(rng) << " " << uz(rng) << "\n";
  }
  {
    std::ofstream f(d / "reference.yaml");
    f << "distances:\n"
         "  - name: Room length\n    value: 4.205\n    between:\n"
         "      - {min: [-0.2, 1.0, 0.5], max: [0.2, 5.0, 2.0]}\n"
         "      - {min: [4.0, 1.0, 0.5], max: [4.4, 5.0, 2.0]}\n"
         "  - name: Nothing here\n    value: 1.0\n    between:\n"
         "      - {min: [10, 10, 10], max: [11, 11, 11]}\n"
         "      - {min: [12, 10, 10], max: [13, 11, 11]}\n";
  }
  const std::string files = "--map " + (d / "map.pcd").string() + " --reference " + (d / "reference.yaml").string();
  const CliRun r = run_cli("eval " + files + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["checks"].size(), 2u);
  EXPECT_TRUE(j["checks"][0]["ok"].get<bool>());
  EXPECT_NEAR(j["checks"][0]["measured_m"].get<double>(), 4.2, 0.001) << "walls 4.2 m apart, within 1 mm";
  EXPECT_NEAR(j["checks"][0]["error_m"].get<double>(), -0.005, 0.001);
  EXPECT_FALSE(j["checks"][1]["ok"].get<bool>());
  EXPECT_EQ(j["summary"]["ok_count"].get<size_t>(), 1u);

  const CliRun table = run_cli("eval " + files);
  ASSERT_EQ(table.code, 0) << table.out;
  EXPECT_NE(table.out.find("Room length"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("1 of 2 distances measured"), std::string::npos) << table.out;
  fs::remove_all(d);
}

TEST(CliEval, BadInputs) {
  const fs::path d = temp_dir("bad");
  { std::ofstream(d / "bad.tum") << "0 0 0 0 0 0 0 1\n1 0 0 oops 0 0 0 1\n"; }
  { std::ofstream(d / "ok.tum") << "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n"; }
  CliRun r = run_cli("eval --trajectory " + (d / "bad.tum").string() + " --groundtruth " + (d / "ok.tum").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("wearmap: error:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bad.tum"), std::string::npos) << "the message names the file: " << r.out;

  r = run_cli("eval --trajectory " + (d / "ok.tum").string());  // no ground truth
  EXPECT_EQ(r.code, 2) << r.out;
  r = run_cli("eval --trajectory " + (d / "ok.tum").string() + " --groundtruth " + (d / "ok.tum").string() +
              " --map x.pcd --reference y.yaml");  // two modes at once
  EXPECT_EQ(r.code, 2) << r.out;
  r = run_cli("eval --trajectory " + (d / "ok.tum").string() + " --groundtruth " + (d / "ok.tum").string() +
              " --rpe-deltas 1,-5");
  EXPECT_EQ(r.code, 2) << r.out;
  r = run_cli("eval --map " + (d / "missing.pcd").string() + " --reference " + (d / "missing.yaml").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("missing"), std::string::npos) << r.out;
  fs::remove_all(d);
}
