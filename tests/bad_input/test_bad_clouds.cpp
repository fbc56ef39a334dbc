// Malformed point clouds through `wearmap info`, `convert` and `register` (the real CLI).
#include "cli_harness.hpp"

namespace wearmap::bad_input {
namespace {

class BadClouds : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("wearmap-bad-clouds-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    good_ = dir_ / "room.pcd";
    spit(good_, ascii_pcd(room_points()));
  }
  void TearDown() override { fs::remove_all(dir_); }
  CliResult cli(std::vector<std::string> args) { return run_cli(dir_, args); }
  fs::path file(const std::string& name, const std::string& content) {
    spit(dir_ / name, content);
    return dir_ / name;
  }
  fs::path dir_, good_;
};

// The real binary PCD of the HDL-32 scan, cut inside its data.
std::string truncated_hdl32() {
  const std::string b = slurp(fs::path(WEARMAP_SHARED_DATA) / "hdl32-pair/251370668.pcd");
  return b.substr(0, b.find("DATA binary\n") + 12 + 1000);
}

TEST_F(BadClouds, TruncatedBinaryPcd) {
  const fs::path in = file("cut.pcd", truncated_hdl32());
  expect_error(cli({"info", in.string()}), {in.string()});
  expect_error(cli({"convert", in.string(), (dir_ / "out.ply").string()}), {in.string()});
  expect_no_output(dir_ / "out.ply");
}

TEST_F(BadClouds, CorruptAndWrongHeaders) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"garbage.pcd", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16)},
      {"fields-mismatch.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n"},
      {"huge-points.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4000000000\nHEIGHT 1\nPOINTS 4000000000\nDATA binary\n\1\2\3\4"},
      {"bad-number.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n1 two 3\n"},
      {"ply-as-pcd.pcd", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n"},
      {"no-vertex.ply", "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n3 0 1 2\n"},
      {"short.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\nproperty float y\nproperty float z\nend_header\n1234"},
      {"not-las.las", "LASF" + std::string(50, '\0')},
      {"odd-size.bin", std::string(17, '\1')},
      {"text.csv", "x,y,z\n1,2,3\n4,five,6\n"},
  };
  for (const auto& [name, content] : cases) {
    SCOPED_TRACE(name);
    const fs::path in = file(name, content);
    expect_error(cli({"info", in.string()}), {in.string()});
    const fs::path out = dir_ / (name + ".out.pcd");
    expect_error(cli({"convert", in.string(), out.string()}), {in.string()});
    expect_no_output(out);
  }
}

TEST_F(BadClouds, EmptyFile) {
  // (An empty .csv / KITTI .bin is a valid cloud of 0 points.)
  for (const std::string ext : {".pcd", ".ply", ".las"}) {
    const fs::path in = file("empty" + ext, "");
    expect_error(cli({"info", in.string()}), {in.string()});
  }
}

// NaN / Inf points are dropped on read and counted (cloud_io.hpp): convert succeeds and says so.
TEST_F(BadClouds, NonFinitePointsAreDroppedAndCounted) {
  auto pts = room_points();
  const size_t n = pts.size();
  pts.push_back({NAN, 1, 2});
  pts.push_back({INFINITY, 1, 2});
  pts.push_back({1, -INFINITY, 2});
  const fs::path in = file("nan.pcd", ascii_pcd(pts));
  const fs::path out = dir_ / "nan-dropped.ply";
  const CliResult r = cli({"convert", in.string(), out.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 non-finite dropped"), std::string::npos) << r.out;
  const CliResult info = cli({"info", out.string()});
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find(std::to_string(n)), std::string::npos) << info.out;
}

TEST_F(BadClouds, RegisterDegenerateClouds) {
  const fs::path empty = file("empty-sweep.pcd", ascii_pcd({}));
  const fs::path one = file("one-point.pcd", ascii_pcd({{1, 2, 3}}));
  const fs::path all_nan = file("all-nan.pcd", ascii_pcd({{NAN, 0, 0}, {INFINITY, 1, 1}}));
  for (const fs::path& bad : {empty, one, all_nan}) {
    expect_error(cli({"register", bad.string(), good_.string()}), {bad.filename().string()});
    expect_error(cli({"register", good_.string(), bad.string()}), {bad.filename().string()});
  }
}

// A sweep that is one plane: a finite patch still constrains the pose through its edges, so the
// CLI may register it; the same cloud on itself must then give the identity (1 mm / 0.01 deg)
// rather than drift along the plane, and warn that the geometry is degenerate.
TEST_F(BadClouds, RegisterSinglePlane) {
  std::vector<std::array<double, 3>> plane;
  for (double x = -5; x <= 5; x += 0.1)
    for (double y = -5; y <= 5; y += 0.1) plane.push_back({x, y, -1.5});
  const fs::path a = file("plane-a.pcd", ascii_pcd(plane));
  const CliResult r = cli({"register", a.string(), a.string(), "--json"});
  ASSERT_EQ(r.signal, 0);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_warning(r, {"plane-a.pcd", "degenerate geometry"});
  const size_t at = r.out.find("\"T_target_source\":[[");
  ASSERT_NE(at, std::string::npos) << r.out;
  std::istringstream in(r.out.substr(at + 20));
  double m[12];
  char sep;
  for (int i = 0; i < 12; ++i) {
    in >> m[i] >> sep;
    if (i % 4 == 3) in >> sep >> sep;  // "],["
  }
  EXPECT_NEAR(m[3], 0.0, 1e-3);
  EXPECT_NEAR(m[7], 0.0, 1e-3);
  EXPECT_NEAR(m[11], 0.0, 1e-3);
  const double trace = m[0] + m[5] + m[10];
  EXPECT_NEAR(std::acos(std::min(1.0, (trace - 1) / 2)) * 180 / M_PI, 0.0, 0.01);
}

TEST_F(BadClouds, UnreadableAndUnwritablePaths) {
  // A directory where a file is expected (works as root, unlike chmod 000).
  fs::create_directories(dir_ / "folder.pcd");
  expect_error(cli({"info", (dir_ / "folder.pcd").string()}), {"folder.pcd"});
  expect_error(cli({"convert", (dir_ / "folder.pcd").string(), (dir_ / "o.ply").string()}), {"folder.pcd"});
  expect_error(cli({"convert", (dir_ / "missing.pcd").string(), (dir_ / "o.ply").string()}), {"missing.pcd"});
  expect_no_output(dir_ / "o.ply");
  // Output under a regular file.
  const fs::path under = dir_ / "room.pcd" / "out.ply";
  expect_error(cli({"convert", good_.string(), under.string()}), {"out.ply"});
  // Output that is an existing folder.
  fs::create_directories(dir_ / "existing.ply");
  expect_error(cli({"convert", good_.string(), (dir_ / "existing.ply").string()}), {"existing.ply"});
  // Unknown extension: a usage error.
  const CliResult r = cli({"convert", good_.string(), (dir_ / "out.xyzzy").string()});
  expect_error(r, {"out.xyzzy"});
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace wearmap::bad_input
