// The real `wearmap` binary: info and convert on the real scans, and bad inputs giving exit 1,
// one stderr line 'wearmap: error: <file>...' and no output file.
#include "io_test_util.hpp"
#include "wearmap/io/cloud_io.hpp"

namespace wearmap {
namespace {
using test::TempDir;

const std::string kCli = WEARMAP_CLI;
const std::string kHdl = std::string(WEARMAP_SHARED_DATA) + "/hdl32-pair/251370668.pcd";

TEST(CliIo, InfoDescribesTheHdl32Scan) {
  TempDir dir;
  const auto r = test::run(kCli + " info " + kHdl + " " + std::string(WEARMAP_SHARED_DATA) + "/car-pair/car_cloud400.csv",
                           dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("format: pcd (binary)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("points: 69088 read, 69088 in file, 0 dropped"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fields: x:F4 y:F4 z:F4 intensity:F4"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("intensity: [0, 215]"), std::string::npos) << r.out;  // numpy: min 0, max 215
  EXPECT_NE(r.out.find("points: 24989 read"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("nx: ["), std::string::npos) << r.out;
}

TEST(CliIo, ConvertWithVoxelAndEncodingWritesReadableFiles) {
  TempDir dir;
  auto r = test::run(kCli + " convert " + kHdl + " " + (dir / "m.las").string(), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const PointCloud src = read_cloud(kHdl), las = read_cloud(dir / "m.las");
  ASSERT_EQ(las.size(), src.size());
  for (size_t i = 0; i < src.size(); i += 997) ASSERT_LE((las.xyz[i] - src.xyz[i]).cwiseAbs().maxCoeff(), 0.0005 + 1e-6);
  r = test::run(kCli + " convert " + kHdl + " " + (dir / "v.pcd").string() + " --voxel 0.5 --encoding binary_compressed",
                dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ReadStats st;
  const PointCloud v = read_cloud(dir / "v.pcd", &st);
  EXPECT_EQ(st.encoding, "binary_compressed");
  EXPECT_GT(v.size(), 1000u);
  EXPECT_LT(v.size(), src.size() / 2);
  r = test::run(kCli + " convert " + (dir / "v.pcd").string() + " " + (dir / "v.csv").string(), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_cloud(dir / "v.csv").size(), v.size());
}

TEST(CliIo, ConvertOfAnEmptyCloudWritesAValidEmptyFile) {
  TempDir dir;
  test::write_bytes(dir / "e.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\n"
                                   "POINTS 0\nDATA binary\n");
  for (const char* out : {"e.las", "e.ply", "e2.pcd", "e.csv", "e.bin"}) {
    const auto r = test::run(kCli + " convert " + (dir / "e.pcd").string() + " " + (dir / out).string() + " --voxel 1",
                             dir.path());
    ASSERT_EQ(r.exit_code, 0) << out << ": " << r.err;
    ReadStats st;
    EXPECT_TRUE(read_cloud(dir / out, &st).empty()) << out;
  }
}

TEST(CliIo, BadInputsExitOneWithOneLineAndNoOutputFile) {
  TempDir dir;
  test::write_bytes(dir / "image.pcd", std::string("\x89PNG\r\n\x1a\n", 8) + std::string(64, '\0'));
  test::write_bytes(dir / "trunc.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 9\nHEIGHT 1\n"
                                       "POINTS 9\nDATA binary\n" + std::string(20, '\0'));
  test::write_bytes(dir / "text.csv", "x,y,z\n1,2,3\n1,b,3\n");
  test::write_bytes(dir / "odd.bin", std::string(17, '\0'));
  for (const char* bad : {"image.pcd", "trunc.pcd", "text.csv", "odd.bin"}) {
    for (const char* out : {"out.las", "out.pcd"}) {
      const auto r = test::run(kCli + " convert " + (dir / bad).string() + " " + (dir / out).string(), dir.path());
      EXPECT_EQ(r.exit_code, 1) << bad;
      EXPECT_EQ(r.err.rfind("wearmap: error: " + (dir / bad).string(), 0), 0u) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_FALSE(std::filesystem::exists(dir / out)) << bad;
    }
    const auto r = test::run(kCli + " info " + (dir / bad).string(), dir.path());
    EXPECT_EQ(r.exit_code, 1) << bad;
    EXPECT_EQ(r.err.rfind("wearmap: error: " + (dir / bad).string(), 0), 0u) << r.err;
  }
  // A write that fails half-way (coordinate too large for LAS int32) leaves nothing behind.
  test::write_bytes(dir / "far.csv", "x,y,z\n0,0,0\n5e6,0,0\n");
  const auto r = test::run(kCli + " convert " + (dir / "far.csv").string() + " " + (dir / "far.las").string(), dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("wearmap: error: " + (dir / "far.las").string(), 0), 0u) << r.err;
  EXPECT_EQ(dir.entries(), 5u);  // only the five inputs
  // Usage errors exit 2.
  EXPECT_EQ(test::run(kCli + " convert " + kHdl + " " + (dir / "x.foo").string(), dir.path()).exit_code, 2);
  EXPECT_EQ(test::run(kCli + " convert " + kHdl + " " + (dir / "x.pcd").string() + " --encoding zip", dir.path()).exit_code, 2);
}

// --crs puts the CRS into LAS (WKT) and PLY (comment); a conversion carries the input's along
// (LAS -> PLY -> LAS); `info` names it; a geographic CRS is a usage error (exit 2), also for `run`.
TEST(CliIo, ConvertCarriesTheCrsAndInfoNamesIt) {
  TempDir dir;
  auto r = test::run(kCli + " convert " + kHdl + " " + (dir / "a.las").string() + " --crs EPSG:25832", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run(kCli + " convert " + (dir / "a.las").string() + " " + (dir / "b.ply").string(), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run(kCli + " convert " + (dir / "b.ply").string() + " " + (dir / "c.las").string(), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run(kCli + " info " + (dir / "a.las").string() + " " + (dir / "b.ply").string() + " " +
                    (dir / "c.las").string(), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  size_t n = 0;
  for (size_t at = 0; (at = r.out.find("ETRS89 / UTM zone 32N", at)) != std::string::npos; ++at) ++n;
  EXPECT_EQ(n, 3u) << r.out;
  EXPECT_NE(r.out.find("crs: EPSG:25832 (ETRS89 / UTM zone 32N)"), std::string::npos) << r.out;
  r = test::run(kCli + " convert " + kHdl + " " + (dir / "d.las").string() + " --crs EPSG:4326", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--crs: 'EPSG:4326' (WGS 84) is not projected"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "d.las"));
  r = test::run(kCli + " run " + kHdl + " --out " + (dir / "run").string() + " --set crs=EPSG:4326", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("crs: 'EPSG:4326'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace wearmap
