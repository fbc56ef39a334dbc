// Text clouds (the two real car-pair CSV variants), KITTI .bin and TUM trajectories.
#include "io_test_util.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/tum.hpp"

namespace wearmap {
namespace {
using test::TempDir;

const std::string kCar = std::string(WEARMAP_SHARED_DATA) + "/car-pair/";

TEST(TextCloud, ReadsCarPairCsvWithHeaderAndNormalsAsExtras) {
  // `wc -l car_cloud400.csv` = 24990 lines = 1 header line 'x,y,z,nx,ny,nz' + 24989 points
  // (`grep -c '^\s*$'` = 0 blank lines).
  ReadStats st;
  const PointCloud c = read_cloud(kCar + "car_cloud400.csv", &st);
  EXPECT_EQ(c.size(), 24989u);
  EXPECT_EQ(st.encoding, "comma-separated");
  ASSERT_EQ(c.extra.size(), 3u);
  EXPECT_EQ(c.extra[0].name, "nx");
  // First data line (head -2): -3.5376 , 0.639553 , -1.37678 , -0.060181,0.173729,0.982953
  EXPECT_EQ(c.xyz[0], Eigen::Vector3d(-3.5376, 0.639553, -1.37678));
  EXPECT_EQ(c.extra[2].values[0], 0.982953);
}

TEST(TextCloud, ReadsCarPairWhitespaceFileWithoutHeader) {
  // `wc -l car_cloud401.csv` = 25193 lines, no header, no blank lines.
  ReadStats st;
  const PointCloud c = read_cloud(kCar + "car_cloud401.csv", &st);
  EXPECT_EQ(c.size(), 25193u);
  EXPECT_EQ(st.encoding, "whitespace-separated");
  EXPECT_TRUE(c.extra.empty());
  // First line (head -1): 2.6247663e+00   5.2711742e-02  -1.0169336e+00
  EXPECT_EQ(c.xyz[0], Eigen::Vector3d(2.6247663, 0.052711742, -1.0169336));
}

TEST(TextCloud, SemicolonsHeaderNamesAndCloudCompareSlashes) {
  TempDir dir;
  test::write_bytes(dir / "s.txt", "# comment\n//X;Y;Z;Intensity;time\n1;2;3;40;0.5\n\n4;5;6;41;0.75\n");
  const PointCloud c = read_cloud(dir / "s.txt");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.xyz[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(c.intensity[1], 41.f);
  EXPECT_EQ(c.time[1], 0.75);
}

TEST(TextCloud, WriteReadIsBitExact) {
  TempDir dir;
  const PointCloud c = test::random_cloud(300, {500000.0, 5400000.0, 300.0});
  for (const char* name : {"c.csv", "c.xyz"}) {
    write_cloud(dir / name, c);
    const PointCloud r = read_cloud(dir / name);
    ASSERT_EQ(r.size(), c.size());
    for (size_t i = 0; i < c.size(); ++i) ASSERT_EQ(r.xyz[i], c.xyz[i]);
    EXPECT_EQ(r.time, c.time);
    EXPECT_EQ(r.intensity, c.intensity);
    EXPECT_EQ(r.ring, c.ring);
    EXPECT_EQ(r.sweep, c.sweep);
    EXPECT_EQ(r.extra[0].values, c.extra[0].values);
  }
  EXPECT_EQ(test::read_bytes(dir / "c.csv").rfind("x,y,z,intensity,ring,time,sweep,reflectivity\n", 0), 0u);
}

TEST(Kitti, RoundTripAtFloatPrecision) {
  TempDir dir;
  const PointCloud c = test::random_cloud(100, {0, 0, 0});
  write_cloud(dir / "k.bin", c);
  EXPECT_EQ(std::filesystem::file_size(dir / "k.bin"), 1600u);
  const PointCloud r = read_cloud(dir / "k.bin");
  ASSERT_EQ(r.size(), 100u);
  for (size_t i = 0; i < 100; ++i) {
    ASSERT_EQ(r.xyz[i], c.xyz[i].cast<float>().cast<double>());
    ASSERT_EQ(r.intensity[i], c.intensity[i]);
  }
}

TEST(Tum, RoundTripAndComments) {
  TempDir dir;
  Trajectory t;
  for (int i = 0; i < 10; ++i)
    t.push_back(1.7e9 + 0.1 * i, Eigen::Translation3d(500000.0 + i, 5400000.0, 0.3) *
                                     Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d(0.3, 0.4, 0.866).normalized()));
  write_tum(dir / "t.tum", t);
  const Trajectory r = read_tum(dir / "t.tum");
  ASSERT_EQ(r.size(), 10u);
  for (size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(r[i].t, t[i].t);
    EXPECT_EQ(r[i].T.translation(), t[i].T.translation());
    EXPECT_LT((r[i].T.linear() - t[i].T.linear()).cwiseAbs().maxCoeff(), 1e-12);
  }
  test::write_bytes(dir / "c.tum", "# t tx ty tz qx qy qz qw\n\n1 0 0 0 0 0 0 2\n2 1 2 3 0 0 0 1\n");
  const Trajectory c = read_tum(dir / "c.tum");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_TRUE(c[0].T.linear().isIdentity(1e-15));  // quaternion normalized
}

TEST(Tum, NonIncreasingTimesAndBadLinesNameFileAndLine) {
  TempDir dir;
  test::write_bytes(dir / "t.tum", "# header\n1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  try {
    read_tum(dir / "t.tum");
    FAIL() << "accepted a repeated timestamp";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), (dir / "t.tum").string() + ":3");
  }
  test::write_bytes(dir / "b.tum", "1 0 0 0 0 0 0 1\n2 0 x 0 0 0 0 1\n");
  try {
    read_tum(dir / "b.tum");
    FAIL() << "accepted a non-number";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), (dir / "b.tum").string() + ":2");
    EXPECT_NE(e.reason().find("'x'"), std::string::npos);
  }
  test::write_bytes(dir / "s.tum", "1 0 0 0 0 0 1\n");
  EXPECT_THROW(read_tum(dir / "s.tum"), Error);
}

}  // namespace
}  // namespace wearmap
