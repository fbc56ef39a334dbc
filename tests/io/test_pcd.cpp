// PCD: the real PCL-written HDL-32 scans, hand-built files for every TYPE/SIZE, padding, organized
// clouds with NaN, old headers, and exact round trips through all three encodings.
#include <cmath>
#include <cstring>

#include "../../src/io/lzf.hpp"
#include "io_test_util.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/cloud_io.hpp"

namespace wearmap {
namespace {
using test::TempDir;

const std::string kHdl = std::string(WEARMAP_SHARED_DATA) + "/hdl32-pair/";

void expect_same(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a.xyz[i], b.xyz[i]) << "point " << i;
  EXPECT_EQ(a.intensity, b.intensity);
  EXPECT_EQ(a.ring, b.ring);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.sweep, b.sweep);
  ASSERT_EQ(a.extra.size(), b.extra.size());
  for (size_t k = 0; k < a.extra.size(); ++k) {
    EXPECT_EQ(a.extra[k].name, b.extra[k].name);
    EXPECT_EQ(a.extra[k].values, b.extra[k].values);
  }
}

// LZF with literal runs only: valid LZF that does not depend on our compressor.
std::string lzf_literals_only(const std::string& in) {
  std::string out;
  for (size_t i = 0; i < in.size(); i += 32) {
    const size_t k = std::min<size_t>(32, in.size() - i);
    out += static_cast<char>(k - 1);
    out += in.substr(i, k);
  }
  return out;
}

TEST(Pcd, ReadsPclWrittenHdl32ScansWithTheHeaderPointCount) {
  // Counts from the files' POINTS lines (head -c 300 FILE); the data after "DATA binary\n" must be
  // exactly POINTS x 16 bytes (x y z intensity as F4), which this test checks independently.
  const std::pair<const char*, size_t> files[] = {{"251370668.pcd", 69088}, {"251371071.pcd", 69792}};
  for (const auto& [name, expected] : files) {
    const std::string bytes = test::read_bytes(kHdl + name);
    const size_t data_at = bytes.find("DATA binary\n") + 12;
    ASSERT_EQ(bytes.size() - data_at, expected * 16) << name;
    ReadStats st;
    const PointCloud c = read_cloud(kHdl + name, &st);
    EXPECT_EQ(st.points_in_file, expected);
    EXPECT_EQ(st.dropped_nonfinite, 0u);  // numpy on the raw data: all 69088 / 69792 points finite
    ASSERT_EQ(c.size(), expected);
    EXPECT_EQ(st.encoding, "binary");
    ASSERT_EQ(st.fields.size(), 4u);
    EXPECT_EQ(st.fields[3].name, "intensity");
    ASSERT_TRUE(c.has_intensity());
    // First and last point against the raw bytes.
    float last[4];
    std::memcpy(last, bytes.data() + data_at + 16 * (expected - 1), 16);
    EXPECT_EQ(c.xyz.back(), Eigen::Vector3d(last[0], last[1], last[2]));
    EXPECT_EQ(c.intensity.back(), last[3]);
    float raw0[4];
    std::memcpy(raw0, bytes.data() + data_at, 16);
    EXPECT_EQ(c.xyz[0], Eigen::Vector3d(raw0[0], raw0[1], raw0[2]));
    EXPECT_EQ(c.intensity[0], raw0[3]);
  }
}

TEST(Pcd, Hdl32RoundTripBinaryAsciiCompressedBinaryIsExactAndByteIdentical) {
  TempDir dir;
  const PointCloud a = read_cloud(kHdl + "251370668.pcd");
  WriteOptions o;
  o.encoding = "ascii";
  write_cloud(dir / "a.pcd", a, o);
  const PointCloud b = read_cloud(dir / "a.pcd");
  expect_same(a, b);
  o.encoding = "binary_compressed";
  write_cloud(dir / "c.pcd", b, o);
  ReadStats st;
  const PointCloud c = read_cloud(dir / "c.pcd", &st);
  EXPECT_EQ(st.encoding, "binary_compressed");
  expect_same(a, c);
  EXPECT_LT(std::filesystem::file_size(dir / "c.pcd"), std::filesystem::file_size(kHdl + "251370668.pcd"));
  o.encoding = "binary";
  write_cloud(dir / "d.pcd", c, o);
  expect_same(a, read_cloud(dir / "d.pcd"));
  // Same header lines as PCL and the same data: the file is byte-identical to PCL's.
  EXPECT_TRUE(test::read_bytes(dir / "d.pcd") == test::read_bytes(kHdl + "251370668.pcd"));
}

// FIELDS of every TYPE/SIZE, as a hand-built point record.
struct AllTypes {
  float x, y, z;
  int8_t a;
  uint8_t b;
  int16_t c;
  uint16_t d;
  int32_t e;
  uint32_t f;
  int64_t g;
  uint64_t h;
  double k;
};
const char* kAllHeader =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z a b c d e f g h k\nSIZE 4 4 4 1 1 2 2 4 4 8 8 8\n"
    "TYPE F F F I U I U I U I U F\nCOUNT 1 1 1 1 1 1 1 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n";
const AllTypes kAll[2] = {{1.5f, -2.25f, 3.0f, -5, 200, -30000, 60000, -2000000000, 4000000000u, -1000000000000000LL,
                           1000000000000000ULL, 0.1},
                          {-7.0f, 8.5f, 0.125f, 127, 0, 32767, 1, 7, 0, 3, 5, 1e300}};

std::string pack_all(bool field_major) {
  std::string out;
  auto put = [&](const auto& v) { out += test::raw(v); };
  if (!field_major) {
    for (const auto& p : kAll) {
      put(p.x); put(p.y); put(p.z); put(p.a); put(p.b); put(p.c); put(p.d); put(p.e); put(p.f); put(p.g); put(p.h); put(p.k);
    }
    return out;
  }
  for (const auto& p : kAll) put(p.x);
  for (const auto& p : kAll) put(p.y);
  for (const auto& p : kAll) put(p.z);
  for (const auto& p : kAll) put(p.a);
  for (const auto& p : kAll) put(p.b);
  for (const auto& p : kAll) put(p.c);
  for (const auto& p : kAll) put(p.d);
  for (const auto& p : kAll) put(p.e);
  for (const auto& p : kAll) put(p.f);
  for (const auto& p : kAll) put(p.g);
  for (const auto& p : kAll) put(p.h);
  for (const auto& p : kAll) put(p.k);
  return out;
}

void check_all(const PointCloud& c) {
  ASSERT_EQ(c.size(), 2u);
  ASSERT_EQ(c.extra.size(), 9u);
  for (int i = 0; i < 2; ++i) {
    const AllTypes& p = kAll[i];
    EXPECT_EQ(c.xyz[i], Eigen::Vector3d(p.x, p.y, p.z));
    const double expect[9] = {double(p.a), double(p.b), double(p.c), double(p.d), double(p.e),
                              double(p.f), double(p.g), double(p.h), p.k};
    for (int k = 0; k < 9; ++k) EXPECT_EQ(c.extra[k].values[i], expect[k]) << c.extra[k].name << " point " << i;
  }
}

TEST(Pcd, ReadsEveryTypeAndSizeInAllThreeEncodings) {
  TempDir dir;
  test::write_bytes(dir / "bin.pcd", std::string(kAllHeader) + "DATA binary\n" + pack_all(false));
  check_all(read_cloud(dir / "bin.pcd"));

  const std::string soa = pack_all(true);
  const std::string lit = lzf_literals_only(soa);
  test::write_bytes(dir / "lit.pcd", std::string(kAllHeader) + "DATA binary_compressed\n" +
                                         test::raw(uint32_t(lit.size())) + test::raw(uint32_t(soa.size())) + lit);
  check_all(read_cloud(dir / "lit.pcd"));
  const auto comp = io::lzf_compress(reinterpret_cast<const uint8_t*>(soa.data()), soa.size());
  test::write_bytes(dir / "lzf.pcd", std::string(kAllHeader) + "DATA binary_compressed\n" +
                                         test::raw(uint32_t(comp.size())) + test::raw(uint32_t(soa.size())) +
                                         std::string(comp.begin(), comp.end()));
  check_all(read_cloud(dir / "lzf.pcd"));

  test::write_bytes(dir / "ascii.pcd", std::string(kAllHeader) +
                                           "DATA ascii\n1.5 -2.25 3 -5 200 -30000 60000 -2000000000 4000000000 "
                                           "-1000000000000000 1000000000000000 0.1\n"
                                           "-7 8.5 0.125 127 0 32767 1 7 0 3 5 1e300\n");
  check_all(read_cloud(dir / "ascii.pcd"));
}

TEST(Pcd, SkipsPaddingAndMultiCountFieldsAsPclWritesThem) {
  TempDir dir;
  std::string data;
  for (int i = 0; i < 3; ++i) {
    data += test::raw(float(i)) + test::raw(float(2 * i)) + test::raw(float(-i));
    data += std::string(4, '\xab');  // _ U1 COUNT 4
    data += test::raw(float(10 + i)) + test::raw(uint16_t(i + 1));
    data += std::string(10, '\xcd');  // _ U1 COUNT 10
  }
  test::write_bytes(dir / "pad.pcd",
                    "VERSION 0.7\nFIELDS x y z _ intensity ring _\nSIZE 4 4 4 1 4 2 1\nTYPE F F F U F U U\n"
                    "COUNT 1 1 1 4 1 1 10\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA binary\n" + data);
  ReadStats st;
  const PointCloud c = read_cloud(dir / "pad.pcd", &st);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_TRUE(c.extra.empty());
  EXPECT_EQ(st.fields.size(), 7u);
  EXPECT_EQ(st.fields[6].count, 10);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(c.xyz[i], Eigen::Vector3d(i, 2 * i, -i));
    EXPECT_EQ(c.intensity[i], 10 + i);
    EXPECT_EQ(c.ring[i], i + 1);
  }
}

TEST(Pcd, OrganizedCloudDropsNanPointsAndCountsThem) {
  TempDir dir;
  test::write_bytes(dir / "org.pcd",
                    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 2\nPOINTS 6\nDATA ascii\n"
                    "1 2 3\nnan nan nan\n4 5 6\n7 8 9\n10 nan 12\n13 14 15\n");
  ReadStats st;
  const PointCloud c = read_cloud(dir / "org.pcd", &st);
  EXPECT_EQ(st.width, 3u);
  EXPECT_EQ(st.height, 2u);
  EXPECT_EQ(st.points_in_file, 6u);
  EXPECT_EQ(st.dropped_nonfinite, 2u);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.xyz[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(c.xyz[3], Eigen::Vector3d(13, 14, 15));
}

TEST(Pcd, OldHeaderWithoutTypeCountWidthReadsWithPclDefaults) {
  TempDir dir;
  test::write_bytes(dir / "v5.pcd", "VERSION .5\nFIELDS x y z\nSIZE 4 4 4\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n");
  ReadStats st;
  const PointCloud c = read_cloud(dir / "v5.pcd", &st);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(st.width, 2u);
  EXPECT_EQ(c.xyz[1], Eigen::Vector3d(4, 5, 6));
}

TEST(Pcd, OusterNanosecondTAndFloatTimeBecomeSeconds) {
  TempDir dir;
  std::string data = test::raw(1.f) + test::raw(2.f) + test::raw(3.f) + test::raw(uint32_t(1500000000u));
  test::write_bytes(dir / "ouster.pcd", "VERSION 0.7\nFIELDS x y z t\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
                                        "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary\n" + data);
  const PointCloud c = read_cloud(dir / "ouster.pcd");
  ASSERT_TRUE(c.has_time());
  EXPECT_NEAR(c.time[0], 1.5, 1e-12);  // 1.5e9 ns
  test::write_bytes(dir / "velodyne.pcd", "VERSION 0.7\nFIELDS x y z time\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                                          "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3 0.0625\n");
  EXPECT_EQ(read_cloud(dir / "velodyne.pcd").time[0], 0.0625);
}

TEST(Pcd, PackedRgbFloatKeepsItsExactBits) {
  TempDir dir;
  const uint32_t rgba = 0xFFFF8000u;  // alpha 255, red 255, green 128: a NaN pattern as a float
  float f;
  std::memcpy(&f, &rgba, 4);
  test::write_bytes(dir / "rgb.pcd", "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                                     "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary\n" +
                                         test::raw(1.f) + test::raw(2.f) + test::raw(3.f) + test::raw(f));
  const PointCloud c = read_cloud(dir / "rgb.pcd");
  ASSERT_EQ(c.size(), 1u);  // NaN-looking rgb is not a non-finite point
  ASSERT_NE(c.find_extra("rgb"), nullptr);
  EXPECT_EQ(c.find_extra("rgb")->values[0], double(rgba));
  write_cloud(dir / "out.pcd", c);
  const std::string bytes = test::read_bytes(dir / "out.pcd");
  EXPECT_NE(bytes.find("FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\n"), std::string::npos);
  uint32_t bits;
  std::memcpy(&bits, bytes.data() + bytes.size() - 4, 4);
  EXPECT_EQ(bits, rgba);
}

TEST(Pcd, WriterTypesFollowTheContract) {
  TempDir dir;
  const PointCloud utm = test::random_cloud(50, {500000.0, 5400000.0, 300.0});
  write_cloud(dir / "utm.pcd", utm);
  std::string bytes = test::read_bytes(dir / "utm.pcd");
  EXPECT_NE(bytes.find("FIELDS x y z intensity ring time sweep reflectivity\nSIZE 8 8 8 4 2 8 4 8\n"
                       "TYPE F F F F U F U F\nCOUNT 1 1 1 1 1 1 1 1\nWIDTH 50\nHEIGHT 1\n"),
            std::string::npos);
  const PointCloud local = test::random_cloud(50, {0.0, 0.0, 0.0});
  write_cloud(dir / "local.pcd", local);
  bytes = test::read_bytes(dir / "local.pcd");
  EXPECT_NE(bytes.find("SIZE 4 4 4 4 2 8 4 8\n"), std::string::npos);
}

TEST(Pcd, RoundTripsAreExactToTheStoredPrecisionInEveryEncoding) {
  TempDir dir;
  const PointCloud utm = test::random_cloud(2000, {500000.0, 5400000.0, 300.0});
  PointCloud local = test::random_cloud(2000, {1.0, 2.0, 3.0}, 11);
  for (const char* enc : {"ascii", "binary", "binary_compressed"}) {
    WriteOptions o;
    o.encoding = enc;
    write_cloud(dir / "utm.pcd", utm, o);
    expect_same(utm, read_cloud(dir / "utm.pcd"));  // F8 xyz: double exact
    write_cloud(dir / "local.pcd", local, o);
    const PointCloud back = read_cloud(dir / "local.pcd");  // F4 xyz: float exact
    ASSERT_EQ(back.size(), local.size());
    for (size_t i = 0; i < local.size(); ++i)
      ASSERT_EQ(back.xyz[i], local.xyz[i].cast<float>().cast<double>()) << enc << " point " << i;
    EXPECT_EQ(back.time, local.time);
    EXPECT_EQ(back.extra[0].values, local.extra[0].values);
    o.xyz_double = true;
    write_cloud(dir / "local8.pcd", local, o);
    expect_same(local, read_cloud(dir / "local8.pcd"));
  }
}

TEST(Pcd, EmptyCloudWritesAndReadsInEveryEncoding) {
  TempDir dir;
  for (const char* enc : {"ascii", "binary", "binary_compressed"}) {
    WriteOptions o;
    o.encoding = enc;
    write_cloud(dir / "e.pcd", PointCloud{}, o);
    ReadStats st;
    EXPECT_TRUE(read_cloud(dir / "e.pcd", &st).empty()) << enc;
    EXPECT_EQ(st.points_in_file, 0u);
  }
}

}  // namespace
}  // namespace wearmap

namespace wearmap {
namespace {

// The one-pass decoder of the common sweep layout (binary; x y z F4 or F8, intensity F4, ring U2,
// time F8) gives the cloud the generic column path gives: the same data read from the ascii and
// binary_compressed encodings of the same file (which take the generic path), bit for bit,
// non-finite points dropped and counted alike; at sensor-sized (F4) and UTM-sized (F8) coordinates.
TEST(Pcd, SweepLayoutFastPathEqualsTheGenericPath) {
  TempDir dir;
  for (const Eigen::Vector3d& centre : {Eigen::Vector3d(1.0, -2.0, 0.5), Eigen::Vector3d(500000.0, 5400000.0, 300.0)}) {
    PointCloud c = test::random_cloud(3000, centre, 21);
    c.sweep.clear();
    c.extra.clear();  // exactly the sweep layout
    c.xyz[7].x() = std::numeric_limits<double>::quiet_NaN();
    c.xyz[1234].z() = std::numeric_limits<double>::infinity();
    PointCloud read[3];
    ReadStats st[3];
    const char* encodings[] = {"binary", "ascii", "binary_compressed"};
    for (int e = 0; e < 3; ++e) {
      WriteOptions o;
      o.encoding = encodings[e];
      const std::filesystem::path p = dir / (std::string(encodings[e]) + ".pcd");
      write_cloud(p, c, o);
      read[e] = read_cloud(p, &st[e]);
      EXPECT_EQ(st[e].encoding, encodings[e]);
      EXPECT_EQ(st[e].dropped_nonfinite, 2u) << encodings[e];
    }
    ASSERT_EQ(read[0].size(), c.size() - 2);
    expect_same(read[0], read[1]);
    expect_same(read[0], read[2]);
    EXPECT_EQ(read[0].ring[1000], c.ring[1001]) << "the dropped point shifts the rest";
  }
}

}  // namespace
}  // namespace wearmap
