// PLY: hand-built ascii / little / big-endian files with faces and list properties around the
// vertices, and writer round trips.
#include "io_test_util.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/cloud_io.hpp"

namespace wearmap {
namespace {
using test::TempDir;

template <typename T>
std::string be(T v) {
  std::string s = test::raw(v);
  return std::string(s.rbegin(), s.rend());
}

void check_three(const PointCloud& c) {
  ASSERT_EQ(c.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(c.xyz[i], Eigen::Vector3d(i + 0.5, -i, 2.0 * i)) << i;
    EXPECT_EQ(c.intensity[i], 100 + i);
    EXPECT_EQ(c.ring[i], i);
  }
  ASSERT_NE(c.find_extra("quality"), nullptr);
  EXPECT_EQ(c.find_extra("quality")->values[2], 0.25 * 2);
}

const char* kHeaderTail =
    "element face 2\nproperty list uchar int vertex_indices\n"
    "element vertex 3\nproperty double x\nproperty double y\nproperty double z\nproperty list uchar float normals\n"
    "property float scalar_intensity\nproperty ushort ring\nproperty float quality\n"
    "element edge 1\nproperty int a\nproperty int b\nend_header\n";

TEST(Ply, AsciiWithFacesBeforeAndEdgesAfterVertices) {
  TempDir dir;
  test::write_bytes(dir / "a.ply", std::string("ply\nformat ascii 1.0\ncomment test\n") + kHeaderTail +
                                       "3 0 1 2\n4 0 1 2 0\n"
                                       "0.5 0 0 3 1 0 0 100 0 0\n1.5 -1 2 0 101 1 0.25\n2.5 -2 4 1 7 102 2 0.5\n"
                                       "0 1\n");
  ReadStats st;
  check_three(read_cloud(dir / "a.ply", &st));
  EXPECT_EQ(st.encoding, "ascii");
  EXPECT_EQ(st.points_in_file, 3u);
}

std::string binary_body(bool big) {
  auto w = [&](auto v) { return big ? be(v) : test::raw(v); };
  std::string s;
  s += w(uint8_t(3)) + w(int32_t(0)) + w(int32_t(1)) + w(int32_t(2));
  s += w(uint8_t(4)) + w(int32_t(0)) + w(int32_t(1)) + w(int32_t(2)) + w(int32_t(0));
  for (int i = 0; i < 3; ++i) {
    s += w(double(i + 0.5)) + w(double(-i)) + w(double(2.0 * i));
    s += w(uint8_t(i));
    for (int k = 0; k < i; ++k) s += w(float(k));
    s += w(float(100 + i)) + w(uint16_t(i)) + w(float(0.25 * i));
  }
  s += w(int32_t(0)) + w(int32_t(1));
  return s;
}

TEST(Ply, BinaryLittleAndBigEndianWithListProperties) {
  TempDir dir;
  test::write_bytes(dir / "le.ply", std::string("ply\nformat binary_little_endian 1.0\n") + kHeaderTail + binary_body(false));
  check_three(read_cloud(dir / "le.ply"));
  test::write_bytes(dir / "be.ply", std::string("ply\nformat binary_big_endian 1.0\n") + kHeaderTail + binary_body(true));
  check_three(read_cloud(dir / "be.ply"));
}

TEST(Ply, FixedSizeBigEndianVerticesUseTheStridedPath) {
  TempDir dir;
  std::string body;
  for (int i = 0; i < 4; ++i) body += be(float(i)) + be(float(i * 2)) + be(float(-i)) + be(uint32_t(i * 1000));
  test::write_bytes(dir / "be.ply", "ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                                    "property float z\nproperty uint sweep\nend_header\n" + body);
  const PointCloud c = read_cloud(dir / "be.ply");
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.xyz[3], Eigen::Vector3d(3, 6, -3));
  EXPECT_EQ(c.sweep[3], 3000u);
}

TEST(Ply, WriterHeaderIsStandardAndRoundTripsExactly) {
  TempDir dir;
  const PointCloud local = test::random_cloud(500, {0, 0, 0});
  write_cloud(dir / "l.ply", local);
  const std::string bytes = test::read_bytes(dir / "l.ply");
  EXPECT_EQ(bytes.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(bytes.find("element vertex 500\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\n"
                       "property ushort ring\nproperty double time\nproperty uint sweep\nproperty double reflectivity\n"
                       "end_header\n"),
            std::string::npos);
  const PointCloud utm = test::random_cloud(500, {500000.0, 5400000.0, 300.0});
  for (const char* enc : {"ascii", "binary_little_endian"}) {
    WriteOptions o;
    o.encoding = enc;
    write_cloud(dir / "u.ply", utm, o);
    EXPECT_NE(test::read_bytes(dir / "u.ply").find("property double x\n"), std::string::npos);
    const PointCloud b = read_cloud(dir / "u.ply");
    ASSERT_EQ(b.size(), utm.size());
    for (size_t i = 0; i < b.size(); ++i) ASSERT_EQ(b.xyz[i], utm.xyz[i]) << enc << " " << i;
    EXPECT_EQ(b.time, utm.time);
    EXPECT_EQ(b.intensity, utm.intensity);
    EXPECT_EQ(b.ring, utm.ring);
    EXPECT_EQ(b.sweep, utm.sweep);
    EXPECT_EQ(b.extra[0].values, utm.extra[0].values);
    write_cloud(dir / "l2.ply", local, o);
    const PointCloud l = read_cloud(dir / "l2.ply");
    for (size_t i = 0; i < l.size(); ++i) ASSERT_EQ(l.xyz[i], local.xyz[i].cast<float>().cast<double>());
  }
}

}  // namespace
}  // namespace wearmap
