// Integration: the real CLI on a short simulated walk (wearmap simulate), checked against the
// simulator's ground truth and reference distances.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/dataset.hpp"
#include "wearmap/io/tum.hpp"
#include "wearmap/preprocess/kdtree.hpp"

namespace fs = std::filesystem;

namespace {

struct Cmd {
  int code = -1;
  std::string out;  // stdout + stderr
};

Cmd sh(const std::string& args) {
  const std::string cmd = std::string(WEARMAP_CLI) + " " + args + " 2>&1";
  Cmd r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) r.out.append(buf, n);
  const int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

size_t count_lines(const fs::path& p) {
  std::ifstream in(p);
  std::string l;
  size_t n = 0;
  while (std::getline(in, l)) n += !l.empty();
  return n;
}

class PipelineCli : public ::testing::Test {
 protected:
  static fs::path root;
  static fs::path dataset;
  static void SetUpTestSuite() {
    root = fs::temp_directory_path() / ("wearmap_pipeline_test_" + std::to_string(::getpid()));
    fs::remove_all(root);
    fs::create_directories(root);
    dataset = root / "walk";
    const Cmd c = sh("simulate --out " + dataset.string() + " --duration 10 --seed 5");
    ASSERT_EQ(c.code, 0) << c.out;
  }
  static void TearDownTestSuite() { fs::remove_all(root); }
};
fs::path PipelineCli::root, PipelineCli::dataset;

// Tolerances: ATE (SE(3)-aligned) < 3 cm, reference distances RMSE < 1.5 cm (the paper: 13.1 cm).
TEST_F(PipelineCli, ScanToMapWithImuIsAccurateAndWritesParsableOutputs) {
  const fs::path out = root / "run";
  const auto t0 = std::chrono::steady_clock::now();
  const Cmd c = sh("run " + dataset.string() + " --out " + out.string());
  const double shell_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(c.code, 0) << c.out;
  for (const char* f : {"trajectory.tum", "map.las", "map.ply", "frames.csv", "summary.json", "report.html",
                        "map_top.png", "map_side.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const nlohmann::json s = read_json(out / "summary.json");
  const size_t sweeps = s["sweeps"]["read"].get<size_t>();
  EXPECT_GE(sweeps, 95u);
  EXPECT_EQ(count_lines(out / "frames.csv"), sweeps + 1) << "header + one row per sweep";
  const wearmap::Trajectory traj = wearmap::read_tum(out / "trajectory.tum");
  EXPECT_EQ(traj.size(), s["sweeps"]["registered"].get<size_t>());
  const wearmap::PointCloud map = wearmap::read_cloud(out / "map.las");
  EXPECT_EQ(map.size(), s["map_points"].get<size_t>());
  EXPECT_EQ(s["config"]["mode"], "scan-to-map");
  EXPECT_EQ(s["config"]["imu"], "on");
  EXPECT_EQ(s["config"]["deskew"], "on");
  const double ate = s["trajectory_accuracy"]["ate_se3_aligned"]["rmse_m"];
  EXPECT_LT(ate, 0.03) << "ATE (m)";
  const double ref = s["reference_accuracy"]["rmse_m"];
  EXPECT_GT(s["reference_accuracy"]["ok"].get<int>(), 0);
  EXPECT_LT(ref, 0.015) << "reference distances RMSE (m)";
  EXPECT_GT(s["sweeps"]["secondary_merged"].get<int>(), 80) << "the inclined LiDAR is merged";
  // End to end: at least the loop, at most the time the shell around the process took (+ one
  // 10 ms tick of the kernel's start time).
  const double process_s = s["timing"]["process_wall_s"], loop_s = s["timing"]["wall_s"];
  EXPECT_GE(process_s, loop_s);
  EXPECT_LE(process_s, shell_s + 0.01);
  EXPECT_GT(s["timing"]["process_cpu_s"].get<double>(), 0.0);
  EXPECT_NE(c.out.find("end to end"), std::string::npos) << c.out;
  std::ifstream html(out / "report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  size_t h1 = 0;
  for (size_t p = page.find("<h1>"); p != std::string::npos; p = page.find("<h1>", p + 1)) ++h1;
  EXPECT_EQ(h1, 1u) << "the report's title appears once";
}

TEST_F(PipelineCli, CompareReproducesTheOrderingOfTable4) {
  const fs::path out = root / "compare";
  const Cmd c = sh("compare " + dataset.string() + " --out " + out.string() + " --max-sweeps 40");
  ASSERT_EQ(c.code, 0) << c.out;
  EXPECT_TRUE(fs::exists(out / "table.md"));
  EXPECT_TRUE(fs::exists(out / "report.html"));
  std::ifstream in(out / "table.csv");
  std::string header, line;
  std::getline(in, header);
  std::map<std::string, std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<std::string> cells;
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    rows[cells[0]] = cells;
  }
  ASSERT_EQ(rows.size(), 4u) << header;
  for (const auto& [name, r] : rows) EXPECT_TRUE(fs::exists(out / name / "trajectory.tum")) << name;
  // Column 10 is ATE (header: case,mode,imu,avg_rmse_m,min_rmse_m,avg_rmse_prev_m,...,flagged,ate_m).
  ASSERT_NE(header.find("ate_m"), std::string::npos);
  const double s2m = std::stod(rows["scan-to-map_imu-on"][10]);
  const double s2s = std::stod(rows["scan-to-scan_imu-on"][10]);
  EXPECT_LT(s2m, 0.03) << "scan-to-map + IMU ATE (m)";
  EXPECT_LT(s2m, s2s) << "scan-to-map must beat scan-to-scan (ATE)";
  // Table 4's avg RMSE (each case against its own target: the map / the previous sweep). Not the RMSE
  // vs the previous sweep: scan-to-scan minimizes exactly that, so it ties with scan-to-map there
  // (0.120 vs 0.121 m here) once it works.
  EXPECT_LT(std::stod(rows["scan-to-map_imu-on"][3]), std::stod(rows["scan-to-scan_imu-on"][3]))
      << "avg RMSE (Table 4)";
  // Scan-to-scan used to cascade into fallbacks from ~2.7 s on (rotation round-off amplified by the
  // chaining): 13 of these 40 sweeps flagged before the fix (checked then; in session 12, with the
  // re-orthonormalization taken out again, these 40 sweeps no longer cascade). Counted: the sweeps with
  // a flag other than 'degenerate' (a weakly constrained direction of the geometry, which calls for
  // no retry; 3-6 of these 40 sweeps carry it, depending on the downsampling) and the fallbacks.
  const nlohmann::json s2s_summary = read_json(out / "scan-to-scan_imu-on" / "summary.json");
  int failing = 0;
  for (const auto& f : s2s_summary["flagged_sweeps"]) failing += f["flags"].get<std::string>() != "degenerate";
  EXPECT_LE(failing, 2) << "scan-to-scan + IMU sweeps flagged other than degenerate, of 40";
  EXPECT_EQ(s2s_summary["sweeps"]["fallback"].get<int>(), 0) << "scan-to-scan + IMU fallbacks";
}

// Without the IMU the constant-velocity guess misses the walk's turns by degrees, and so does the
// deskewing that uses it: the sweep is deskewed again with the registered rotation when the two
// differ by more than deskew_redo_deg (0.5). On this 10 s walk scan-to-map without the IMU has
// ATE 1.49 cm with it and 3.01 cm without it (deskew_redo_deg=0).
TEST_F(PipelineCli, ScanToMapWithoutImuRedeskewsTurns_AteAtMost2cm) {
  const fs::path out = root / "imu_off";
  const Cmd c = sh("run " + dataset.string() + " --out " + out.string() + " --imu off --evaluate false --map-formats pcd");
  ASSERT_EQ(c.code, 0) << c.out;
  const nlohmann::json s = read_json(out / "summary.json");
  EXPECT_EQ(s["config"]["imu"].get<std::string>(), "off");
  EXPECT_LE(s["trajectory_accuracy"]["ate_se3_aligned"]["rmse_m"].get<double>(), 0.02) << "ATE SE(3)-aligned (m)";
  EXPECT_EQ(s["sweeps"]["fallback"].get<int>(), 0);
}

// The stages run on their own threads with --threads >= 2: the results must be the serial ones,
// bit for bit (frames.csv without its timing columns, trajectory.tum, map.las).
TEST_F(PipelineCli, ThreadedStagesGiveTheSerialResults) {
  auto read = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  auto frames_without_timing = [](const fs::path& p) {
    std::ifstream in(p);
    std::string line, header, out;
    std::getline(in, header);
    std::vector<std::string> names;
    {
      std::stringstream ss(header);
      std::string c;
      while (std::getline(ss, c, ',')) names.push_back(c);
    }
    out += header + "\n";
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::string c;
      for (size_t i = 0; std::getline(ss, c, ','); ++i)
        if (i >= names.size() || (names[i] != "ms" && names[i] != "read_ms" && names[i] != "eval_ms" && names[i] != "map_ms"))
          out += c + ",";
      out += "\n";
    }
    return out;
  };
  // The run with --threads 1 and 2 into root/<name>1 and root/<name>2; false when one failed.
  const auto run_both = [](const std::string& args, const std::string& name) {
    for (const char* threads : {"1", "2"}) {
      const Cmd c = sh("run " + dataset.string() + " " + args + " --map-formats las --out " +
                       (root / (name + threads)).string() + " --threads " + threads);
      EXPECT_EQ(c.code, 0) << c.out;
      if (c.code != 0) return false;
    }
    return true;
  };
  ASSERT_TRUE(run_both("--max-sweeps 40", "threads"));
  const fs::path o1 = root / "threads1", o2 = root / "threads2";
  EXPECT_EQ(read(o1 / "trajectory.tum"), read(o2 / "trajectory.tum"));
  const std::string f1 = frames_without_timing(o1 / "frames.csv");
  EXPECT_EQ(f1, frames_without_timing(o2 / "frames.csv"));
  EXPECT_NE(f1.find("0.0"), std::string::npos) << "frames.csv has RMSE values";
  EXPECT_EQ(read(o1 / "map.las"), read(o2 / "map.las"));
  EXPECT_GT(read(o1 / "map.las").size(), 100000u);
  // Without the IMU a retry (sweep 88 of this walk) runs its starts on two threads with --threads 2.
  ASSERT_TRUE(run_both("--imu off", "noimu_threads"));
  const fs::path o3 = root / "noimu_threads1", o4 = root / "noimu_threads2";
  EXPECT_NE(read(o3 / "frames.csv").find("recovered"), std::string::npos) << "a retry happened";
  EXPECT_EQ(read(o3 / "trajectory.tum"), read(o4 / "trajectory.tum"));
  EXPECT_EQ(frames_without_timing(o3 / "frames.csv"), frames_without_timing(o4 / "frames.csv"));
}

// An output map past map_memory_mb goes to disk and is merged there (issue #5's memory target):
// 8 MiB, less than one chunk of the map's records, spills many times in 40 sweeps. The registration
// is the same (trajectory.tum byte-identical); the map has the same voxels: one to one, each point
// within 0.1 mm of its twin (float PLY coordinates; the sums merged in another order); the
// reference check the same within 0.1 mm; nothing is left in the output folder but the outputs.
TEST_F(PipelineCli, MapPastItsMemoryBudgetGoesToDiskAsTheSameMap) {
  const fs::path cfg = root / "budget.yaml";
  std::ofstream(cfg) << "map_memory_mb: 8\n";
  const std::string base = "run " + dataset.string() + " --max-sweeps 40 --map-formats las,ply --out ";
  const fs::path mem = root / "budget_off", disk = root / "budget_8";
  const Cmd c1 = sh(base + mem.string());
  ASSERT_EQ(c1.code, 0) << c1.out;
  const Cmd c2 = sh(base + disk.string() + " --config " + cfg.string());
  ASSERT_EQ(c2.code, 0) << c2.out;
  const nlohmann::json s1 = read_json(mem / "summary.json"), s2 = read_json(disk / "summary.json");
  EXPECT_EQ(s1["memory"]["map_spills"].get<int>(), 0);
  EXPECT_GE(s2["memory"]["map_spills"].get<int>(), 5);
  EXPECT_GT(s2["memory"]["map_spilled_mb"].get<double>(), 1.0);
  EXPECT_EQ(s2["config"]["map_memory_mb"].get<double>(), 8.0);
  const auto names = [](const fs::path& d) {
    std::vector<std::string> n;
    for (const auto& e : fs::directory_iterator(d)) n.push_back(e.path().filename().string());
    std::sort(n.begin(), n.end());
    return n;
  };
  EXPECT_EQ(names(mem), names(disk));
  std::ifstream t1(mem / "trajectory.tum"), t2(disk / "trajectory.tum");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(t1), {}), std::string(std::istreambuf_iterator<char>(t2), {}));
  const wearmap::PointCloud a = wearmap::read_cloud(mem / "map.ply"), b = wearmap::read_cloud(disk / "map.ply");
  ASSERT_GT(a.size(), 100000u);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(b.size(), s2["map_points"].get<size_t>());
  EXPECT_EQ(wearmap::read_cloud(disk / "map.las").size(), b.size());
  const wearmap::KdTree tree(a.xyz);
  std::vector<bool> taken(a.size(), false);
  size_t matched = 0;
  double worst = 0.0;
  for (size_t i = 0; i < b.size(); ++i) {
    size_t j = 0;
    double d2 = 0.0;
    ASSERT_TRUE(tree.nearest(b.xyz[i], &j, &d2));
    worst = std::max(worst, std::sqrt(d2));
    if (d2 < 1e-8 && !taken[j] && a.sweep[j] == b.sweep[i]) taken[j] = true, ++matched;
  }
  EXPECT_EQ(matched, b.size()) << "worst distance to the in-memory map's nearest point " << worst << " m";
  EXPECT_NEAR(s2["reference_accuracy"]["rmse_m"].get<double>(), s1["reference_accuracy"]["rmse_m"].get<double>(), 1e-4);
}

TEST_F(PipelineCli, BadInputExitsWithOneLine) {
  Cmd c = sh("run " + (root / "missing").string() + " --out " + (root / "o1").string());
  EXPECT_EQ(c.code, 1) << c.out;
  EXPECT_EQ(std::count(c.out.begin(), c.out.end(), '\n'), 1) << c.out;
  EXPECT_NE(c.out.find("wearmap: error:"), std::string::npos);

  fs::create_directories(root / "full");
  std::ofstream(root / "full" / "x") << "x";
  c = sh("run " + dataset.string() + " --out " + (root / "full").string());
  EXPECT_EQ(c.code, 2) << c.out;
  EXPECT_NE(c.out.find("not empty"), std::string::npos) << c.out;

  std::ofstream(root / "bad.yaml") << "mode: scan-to-map\nvoxel_size: 0.1\n";
  c = sh("run " + dataset.string() + " --out " + (root / "o2").string() + " --config " + (root / "bad.yaml").string());
  EXPECT_EQ(c.code, 1) << c.out;
  EXPECT_NE(c.out.find("voxel_size"), std::string::npos) << c.out;
  EXPECT_EQ(std::count(c.out.begin(), c.out.end(), '\n'), 1) << c.out;

  c = sh("run " + dataset.string() + " --out " + (root / "o3").string() + " --mode sideways");
  EXPECT_EQ(c.code, 2) << c.out;

  // A spill folder that does not exist: found before the walk, and the --out folder is removed.
  std::ofstream(root / "spill.yaml") << "map_spill_dir: " << (root / "no_such_folder").string() << "\n";
  c = sh("run " + dataset.string() + " --out " + (root / "o4").string() + " --config " + (root / "spill.yaml").string());
  EXPECT_EQ(c.code, 2) << c.out;
  EXPECT_NE(c.out.find("map_spill_dir"), std::string::npos) << c.out;
  EXPECT_EQ(std::count(c.out.begin(), c.out.end(), '\n'), 1) << c.out;
  EXPECT_FALSE(fs::exists(root / "o4"));
}
// The walk's rig with no initial_pose (the map frame is then the first sweep's body frame) or with
// the initial pose moved by d (m) and turned by dyaw (deg) about the world's z axis.
void write_rig_in_other_frame(const fs::path& rig_in, const fs::path& rig_out, bool keep,
                              const Eigen::Vector3d& d = Eigen::Vector3d::Zero(), double dyaw_deg = 0) {
  wearmap::Rig rig = wearmap::read_rig(rig_in);
  ASSERT_TRUE(rig.initial_pose.has_value()) << rig_in;
  if (!keep) {
    rig.initial_pose.reset();
  } else {
    Eigen::Isometry3d T = *rig.initial_pose;
    T.linear() = Eigen::AngleAxisd(dyaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix() * T.linear();
    T.translation() += d;
    rig.initial_pose = T;
  }
  wearmap::write_rig(rig_out, rig);
}

// Issue 5's accuracy target, end to end through the real CLI: scan-to-map + IMU with the default
// settings on a ~100 m simulated walk (85 s at 1.2 m/s on university-floor, seed 1: one 78 m round
// of the route and 24 m of the second) must reach ATE (SE(3)-aligned) <= 2 cm and reference
// distances RMSE <= 1 cm against the simulator's ground truth (the paper: 13.1 cm).
// The evaluation (per-sweep RMSE) is switched off: ATE and the reference check do not use it.
// The same walk in two other map frames (the NDT grids lie elsewhere on the walls) must reach
// ATE <= 1 cm too: without initial_pose (any real walk without control points) and moved by
// (0.03, 0.82, 0.43) m and turned by 46.7 deg. Session 12's binary before its fixes: 1.81 and
// 4.30 cm; after them 0.41 and 0.52 cm (BENCHMARK.md, session 12). The simulator's own frame has
// its walls on voxel faces, where the first stage rarely goes wrong.
TEST(AccuracyWalk, Walk100mScanToMapImu_AteAtMost2cm_ReferenceRmseAtMost1cm_AteAtMost1cmInOtherFrames) {
  const fs::path root = fs::temp_directory_path() / ("wearmap_accuracy_walk_" + std::to_string(::getpid()));
  fs::remove_all(root);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() { fs::remove_all(dir); }
  } cleanup{root};  // also when an ASSERT returns early
  const fs::path walk = root / "walk", out = root / "run";
  const Cmd sim = sh("simulate --out " + walk.string() + " --duration 85 --seed 1");
  ASSERT_EQ(sim.code, 0) << sim.out;
  const Cmd run = sh("run " + walk.string() + " --out " + out.string() + " --evaluate false --map-formats pcd");
  ASSERT_EQ(run.code, 0) << run.out;
  const nlohmann::json s = read_json(out / "summary.json");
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

  for (const bool moved : {false, true}) {
    const char* name = moved ? "moved and turned" : "no initial_pose";
    const fs::path rig_file = root / "rig_other.yaml", out2 = root / "run_other";
    write_rig_in_other_frame(walk / "rig.yaml", rig_file, moved, {0.03, 0.82, 0.43}, 46.7);
    const Cmd r = sh("run " + walk.string() + " --rig " + rig_file.string() + " --out " + out2.string() +
                     " --evaluate false --map-formats pcd --force");
    ASSERT_EQ(r.code, 0) << name << ": " << r.out;
    const nlohmann::json o = read_json(out2 / "summary.json");
    const double ate_other = o["trajectory_accuracy"]["ate_se3_aligned"]["rmse_m"];
    std::printf("85 s walk, %s: ATE %.4f m\n", name, ate_other);
    EXPECT_LE(ate_other, 0.01) << name << ": ATE SE(3)-aligned (m)";
  }
}

}  // namespace
