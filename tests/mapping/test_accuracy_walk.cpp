// Issue 5's accuracy target, end to end through the real CLI: scan-to-map + IMU with the default
// settings on a ~100 m simulated walk (85 s at 1.2 m/s on university-floor, seed 1: one 78 m round
// of the route and 24 m of the second) must reach ATE (SE(3)-aligned) <= 2 cm and reference
// distances RMSE <= 1 cm against the simulator's ground truth (the paper: 13.1 cm).
// The evaluation (per-sweep RMSE) is switched off: ATE and the reference check do not use it.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace fs = std::filesystem;

namespace {

int sh(const std::string& args, std::string* out) {
  const std::string cmd = std::string(WEARMAP_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out->append(buf, n);
  const int st = pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

struct TempRoot {
  fs::path path = fs::temp_directory_path() / ("wearmap_accuracy_walk_" + std::to_string(::getpid()));
  TempRoot() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempRoot() { fs::remove_all(path); }
};

}  // namespace

TEST(AccuracyWalk, Walk100mScanToMapImu_AteAtMost2cm_ReferenceRmseAtMost1cm) {
  const TempRoot root;
  const fs::path walk = root.path / "walk", out = root.path / "run";
  std::string log;
  ASSERT_EQ(sh("simulate --out " + walk.string() + " --duration 85 --seed 1", &log), 0) << log;
  ASSERT_EQ(sh("run " + walk.string() + " --out " + out.string() + " --evaluate false --map-formats pcd", &log), 0)
      << log;
  std::ifstream in(out / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  const double ate = s["trajectory_accuracy"]["ate_se3_aligned"]["rmse_m"];
  const double ate_raw = s["trajectory_accuracy"]["ate_unaligned"]["rmse_m"];
  const double ref = s["reference_accuracy"]["rmse_m"];
  const int checks = s["reference_accuracy"]["ok"];
  std::printf("85 s walk: ATE %.4f m (unaligned %.4f m), reference RMSE %.4f m over %d checks, flagged %d\n", ate,
              ate_raw, ref, checks, s["sweeps"]["flagged"].get<int>());
  EXPECT_EQ(s["sweeps"]["registered"].get<int>(), 850);
  EXPECT_EQ(s["sweeps"]["fallback"].get<int>(), 0);
  EXPECT_LE(ate, 0.02) << "ATE SE(3)-aligned (m)";
  EXPECT_LE(ref, 0.01) << "reference distances RMSE (m)";
  EXPECT_GE(checks, 8) << "every reference distance of the site measured";
}
