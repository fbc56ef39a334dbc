// Malformed recordings and dataset files through `decode`, `run`, `compare`, `eval`, `simulate`.
#include "cli_harness.hpp"

namespace wearmap::bad_input {
namespace {

const fs::path kPcap = fs::path(WEARMAP_SHARED_DATA) / "vlp16-indoor-static/vlp16-50frames.pcap";

const char* kRig =
    "body_frame: backpack\n"
    "lidars:\n"
    "  - name: horizontal\n"
    "    dir: lidar\n"
    "    rate_hz: 10\n"
    "    T_body_sensor: {xyz: [0.0, 0.0, 0.45], rpy_deg: [0.0, 0.0, 0.0]}\n";

class BadRecordings : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("wearmap-bad-rec-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  CliResult cli(std::vector<std::string> args) { return run_cli(dir_, args); }
  fs::path file(const std::string& name, const std::string& content) {
    spit(dir_ / name, content);
    return dir_ / name;
  }
  // A small valid dataset: 5 sweeps of a box room walked 0.1 m per sweep along x, 10 Hz.
  fs::path dataset(const std::string& name) {
    const fs::path d = dir_ / name;
    spit(d / "rig.yaml", kRig);
    std::string times;
    for (int k = 0; k < 5; ++k) {
      spit(d / "lidar" / (std::to_string(k) + ".pcd"), ascii_pcd(room_points(0.1 * k)));
      times += std::to_string(0.1 * k) + "\n";
    }
    spit(d / "lidar/times.txt", times);
    return d;
  }
  fs::path dir_;
};

std::string imu_csv(double t0, double t1, double dt) {
  std::string s = "t,qw,qx,qy,qz\n";
  for (double t = t0; t <= t1 + 1e-9; t += dt) s += std::to_string(t) + ",1,0,0,0\n";
  return s;
}

TEST_F(BadRecordings, CorruptAndTruncatedPcap) {
  const fs::path garbage = file("garbage.pcap", "this is not a capture\n");
  expect_error(cli({"info", garbage.string()}), {"garbage.pcap"});
  expect_error(cli({"decode", garbage.string(), "--out", (dir_ / "g").string()}), {"garbage.pcap"});
  expect_no_output(dir_ / "g");
  const std::string real = slurp(kPcap);
  const fs::path header_only = file("header-only.pcap", real.substr(0, 24));
  expect_error(cli({"decode", header_only.string(), "--out", (dir_ / "h").string()}), {"header-only.pcap"});
  expect_no_output(dir_ / "h");
  // Cut inside a record after ~3 rotations: a counted skip (PcapStats::truncated) with a warning,
  // or an error; never a crash or a silent result.
  const fs::path cut = file("cut.pcap", real.substr(0, 160 * 1264 + 700));
  const CliResult r = cli({"decode", cut.string(), "--out", (dir_ / "c").string()});
  if (r.exit_code == 0) {
    expect_warning(r, {"cut.pcap"});
    EXPECT_TRUE(fs::exists(dir_ / "c/times.txt"));
  } else {
    expect_error(r, {"cut.pcap"});
    expect_no_output(dir_ / "c");
  }
}

TEST_F(BadRecordings, CorruptBag) {
  const fs::path bag = file("broken.bag", "#ROSBAG V2.0\n" + std::string(100, '\x7f'));
  expect_error(cli({"info", bag.string()}), {"broken.bag"});
  expect_error(cli({"decode", bag.string(), "--out", (dir_ / "b").string()}), {"broken.bag"});
  expect_no_output(dir_ / "b");
  expect_error(cli({"run", bag.string(), "--out", (dir_ / "rb").string()}), {"broken.bag"});
  expect_no_output(dir_ / "rb");
}

TEST_F(BadRecordings, DecodeOutputPaths) {
  const fs::path plain = file("plain.txt", "x");
  expect_error(cli({"decode", kPcap.string(), "--out", (plain / "sub").string()}), {"plain.txt"});
  fs::create_directories(dir_ / "full");
  spit(dir_ / "full/keep.txt", "user data");
  const CliResult r = cli({"decode", kPcap.string(), "--out", (dir_ / "full").string()});
  expect_error(r, {"full"});
  EXPECT_EQ(slurp(dir_ / "full/keep.txt"), "user data");
}

TEST_F(BadRecordings, ImuTimesGoBackwards) {
  const fs::path d = dataset("imu-back");
  spit(d / "imu.csv", "t,qw,qx,qy,qz\n0.0,1,0,0,0\n0.2,1,0,0,0\n0.1,1,0,0,0\n0.5,1,0,0,0\n");
  expect_error(cli({"run", d.string(), "--out", (dir_ / "o").string()}), {"imu.csv:4"});
  expect_no_output(dir_ / "o");
}

// The ground truth and the reference are read beside imu.csv (two threads): their errors still
// stop the run before it starts, named by file and line; with a bad imu.csv too, the IMU's is told
// (the same error whatever the threads' timing).
TEST_F(BadRecordings, BadTruthFilesReadBesideTheImu) {
  const fs::path d = dataset("truth");
  spit(d / "imu.csv", imu_csv(0.0, 0.6, 0.01));
  spit(d / "groundtruth.tum", "0.0 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 zero 1\n");
  for (const char* threads : {"1", "2"}) {
    const fs::path out = dir_ / (std::string("o-gt-") + threads);
    expect_error(cli({"run", d.string(), "--out", out.string(), "--threads", threads}), {"groundtruth.tum:2"});
    expect_no_output(out);
  }
  fs::remove(d / "groundtruth.tum");
  spit(d / "reference.yaml", "distances:\n  - name: [not, a, name]\n");
  expect_error(cli({"run", d.string(), "--out", (dir_ / "o-ref").string()}), {"reference.yaml"});
  expect_no_output(dir_ / "o-ref");
  spit(d / "groundtruth.tum", "0.0 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 zero 1\n");
  spit(d / "imu.csv", "t,qw,qx,qy,qz\n0.0,1,0,0,0\n0.2,1,0,0,0\n0.1,1,0,0,0\n");
  for (int k = 0; k < 3; ++k) {
    expect_error(cli({"run", d.string(), "--out", (dir_ / "o-both").string()}), {"imu.csv:4"});
    expect_no_output(dir_ / "o-both");
  }
}

TEST_F(BadRecordings, ImuDoesNotCoverTheSweeps) {
  const fs::path d = dataset("imu-short");
  spit(d / "imu.csv", imu_csv(5.0, 6.0, 0.01));  // starts after the last sweep
  const CliResult r = cli({"run", d.string(), "--out", (dir_ / "o").string(), "--set", "imu=on"});
  if (r.exit_code == 0) {
    expect_warning(r, {"outside the IMU time span"});
  } else {
    expect_error(r, {"imu.csv"});
    expect_no_output(dir_ / "o");
  }
}

TEST_F(BadRecordings, RigProblems) {
  const fs::path d = dataset("rig");
  spit(d / "rig.yaml", "lidars:\n  - name: horizontal\n    dir: lidar\n");
  expect_error(cli({"run", d.string(), "--out", (dir_ / "o1").string()}), {"rig.yaml", "T_body_sensor"});
  expect_no_output(dir_ / "o1");
  spit(d / "rig.yaml", std::string(kRig) + "    lever_arm: [0, 0, 1]\n");
  expect_error(cli({"run", d.string(), "--out", (dir_ / "o2").string()}), {"rig.yaml", "lever_arm"});
  expect_no_output(dir_ / "o2");
  fs::remove(d / "rig.yaml");
  fs::create_directories(d / "rig.yaml");  // a folder where the file is expected
  expect_error(cli({"run", d.string(), "--out", (dir_ / "o3").string()}), {"rig.yaml"});
  expect_no_output(dir_ / "o3");
}

TEST_F(BadRecordings, RunConfigProblems) {
  const fs::path d = dataset("cfg");
  const fs::path cfg = file("run.yaml", "ndt_resolution_m: 1.0\nndt_resolutoin_m: 2.0\n");
  expect_error(cli({"run", d.string(), "--out", (dir_ / "o1").string(), "--config", cfg.string()}),
               {"run.yaml", "ndt_resolutoin_m"});
  expect_no_output(dir_ / "o1");
  const fs::path bad_value = file("bad-value.yaml", "max_iterations: lots\n");
  expect_error(cli({"run", d.string(), "--out", (dir_ / "o2").string(), "--config", bad_value.string()}),
               {"bad-value.yaml", "max_iterations"});
  fs::create_directories(dir_ / "cfg-dir.yaml");
  expect_error(cli({"run", d.string(), "--out", (dir_ / "o3").string(), "--config", (dir_ / "cfg-dir.yaml").string()}),
               {"cfg-dir.yaml"});
  const CliResult r = cli({"run", d.string(), "--out", (dir_ / "o4").string(), "--set", "no_such_setting=1"});
  expect_error(r, {"no_such_setting"});
  EXPECT_EQ(r.exit_code, 2);
}

TEST_F(BadRecordings, BrokenSweepFiles) {
  const fs::path d = dataset("sweeps");
  const std::string real = slurp(fs::path(WEARMAP_SHARED_DATA) / "hdl32-pair/251370668.pcd");
  spit(d / "lidar/3.pcd", real.substr(0, real.size() / 2));  // truncated
  expect_error(cli({"run", d.string(), "--out", (dir_ / "o1").string()}), {"3.pcd"});
  expect_no_output(dir_ / "o1");
  spit(d / "lidar/times.txt", "0.0\n0.1\n0.3\n0.2\n0.4\n");
  spit(d / "lidar/3.pcd", ascii_pcd(room_points(0.3)));
  expect_error(cli({"run", d.string(), "--out", (dir_ / "o2").string()}), {"times.txt"});
  expect_no_output(dir_ / "o2");
}

// Empty and single-point sweeps are skipped and counted (RunConfig::min_points), single-plane sweeps
// flagged degenerate; a recording with nothing registrable is an error, never an empty "successful" map.
TEST_F(BadRecordings, DegenerateSweeps) {
  const fs::path d = dataset("degenerate");
  spit(d / "lidar/1.pcd", ascii_pcd({}));
  spit(d / "lidar/2.pcd", ascii_pcd({{3, 1, 0}}));
  const CliResult r = cli({"run", d.string(), "--out", (dir_ / "o1").string(), "--set", "evaluate=false"});
  expect_warning(r, {"2 sweeps skipped"});
  std::vector<std::array<double, 3>> plane;
  for (double x = -8; x <= 8; x += 0.2)
    for (double y = -8; y <= 8; y += 0.2) plane.push_back({x, y, -1.6});
  const fs::path flat = dir_ / "flat";
  spit(flat / "rig.yaml", kRig);
  for (int k = 0; k < 3; ++k) spit(flat / "lidar" / (std::to_string(k) + ".pcd"), ascii_pcd(k == 1 ? std::vector<std::array<double, 3>>{} : plane));
  const CliResult p = cli({"run", flat.string(), "--out", (dir_ / "o2").string(), "--set", "evaluate=false"});
  // The plane sweep 2 registers to the plane map of sweep 0 and is flagged degenerate in frames.csv.
  ASSERT_EQ(p.exit_code, 0) << p.err;
  expect_warning(p, {"sweep"});
  const auto rows = lines_of(slurp(dir_ / "o2/frames.csv"));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[3].rfind("2,", 0), 0u) << rows[3];
  EXPECT_NE(rows[3].find("degenerate"), std::string::npos) << rows[3];
  const fs::path none = dir_ / "none";
  spit(none / "rig.yaml", kRig);
  for (int k = 0; k < 3; ++k) spit(none / "lidar" / (std::to_string(k) + ".pcd"), ascii_pcd({{1, 2, 3}}));
  expect_error(cli({"run", none.string(), "--out", (dir_ / "o3").string()}), {"none"});
  expect_no_output(dir_ / "o3");
}

TEST_F(BadRecordings, RunOutputPaths) {
  const fs::path d = dataset("out");
  const fs::path plain = file("plain.txt", "x");
  expect_error(cli({"run", d.string(), "--out", (plain / "sub").string()}), {"plain.txt"});
  fs::create_directories(dir_ / "full");
  spit(dir_ / "full/keep.txt", "user data");
  expect_error(cli({"run", d.string(), "--out", (dir_ / "full").string()}), {"full"});
  EXPECT_EQ(slurp(dir_ / "full/keep.txt"), "user data");
  expect_error(cli({"run", (dir_ / "missing").string(), "--out", (dir_ / "o").string()}), {"missing"});
  expect_no_output(dir_ / "o");
  expect_error(cli({"compare", (dir_ / "missing").string(), "--out", (dir_ / "c").string()}), {"missing"});
  expect_no_output(dir_ / "c");
}

TEST_F(BadRecordings, EvalInputs) {
  const fs::path good = file("gt.tum", "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n");
  const fs::path seven = file("seven.tum", "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 1\n");
  expect_error(cli({"eval", "--trajectory", seven.string(), "--groundtruth", good.string()}), {"seven.tum:2"});
  const fs::path nan = file("nan.tum", "0 0 0 0 0 0 0 1\n1 nan 0 0 0 0 0 1\n");
  expect_error(cli({"eval", "--trajectory", nan.string(), "--groundtruth", good.string()}), {"nan.tum:2"});
  const fs::path back = file("back.tum", "0 0 0 0 0 0 0 1\n2 1 0 0 0 0 0 1\n1 2 0 0 0 0 0 1\n");
  expect_error(cli({"eval", "--trajectory", back.string(), "--groundtruth", good.string()}), {"back.tum:3"});
  const fs::path map = file("map.pcd", ascii_pcd(room_points()));
  const fs::path ref = file("reference.yaml",
                            "distances:\n  - name: a\n    value: 1\n    unit: m\n    between:\n"
                            "      - {min: [0, 0, 0], max: [1, 1, 1]}\n      - {min: [2, 0, 0], max: [3, 1, 1]}\n");
  expect_error(cli({"eval", "--map", map.string(), "--reference", ref.string()}), {"reference.yaml", "unit"});
  fs::create_directories(dir_ / "dir.tum");
  expect_error(cli({"eval", "--trajectory", (dir_ / "dir.tum").string(), "--groundtruth", good.string()}), {"dir.tum"});
}

TEST_F(BadRecordings, SimulateInputsAndOutputs) {
  const fs::path plain = file("plain.txt", "x");
  expect_error(cli({"simulate", "--out", (plain / "sub").string(), "--duration", "1"}), {"plain.txt"});
  fs::create_directories(dir_ / "full");
  spit(dir_ / "full/keep.txt", "user data");
  expect_error(cli({"simulate", "--out", (dir_ / "full").string(), "--duration", "1"}), {"full"});
  EXPECT_EQ(slurp(dir_ / "full/keep.txt"), "user data");
  const fs::path site = file("site.yaml", "walls_typo: []\n");
  expect_error(cli({"simulate", "--out", (dir_ / "s").string(), "--site", site.string(), "--duration", "1"}),
               {"site.yaml", "walls_typo"});
  expect_no_output(dir_ / "s");
  const CliResult r = cli({"simulate", "--out", (dir_ / "r").string(), "--rate-hz", "7", "--duration", "1"});
  expect_error(r, {"rate"});
  EXPECT_EQ(r.exit_code, 2);
  expect_no_output(dir_ / "r");
}

}  // namespace
}  // namespace wearmap::bad_input
