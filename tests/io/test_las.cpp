// LAS: header fields against the LAS 1.4 R15 specification, scaled-integer round trips with
// UTM-sized coordinates, record lengths with extra bytes, and loaders.gl (an independent reader)
// reading what we write.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include "io_test_util.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/crs.hpp"

namespace wearmap {
namespace {
using test::TempDir;

template <typename T>
T at(const std::string& b, size_t off) {
  T v;
  std::memcpy(&v, b.data() + off, sizeof(T));
  return v;
}

PointCloud utm_cloud() {
  PointCloud c = test::random_cloud(1000, {500000.0, 5400000.0, 300.0});
  c.xyz[0] = {500000.123, 5400000.456, 312.789};
  c.intensity[1] = 70000.f;  // clamps to 65535
  c.intensity[2] = 12.6f;    // rounds to 13
  c.sweep[3] = 100000;       // clamps to 65535
  return c;
}

TEST(Las, Format6HeaderFollowsLas14) {
  TempDir dir;
  const PointCloud c = utm_cloud();
  write_cloud(dir / "m.las", c);
  const std::string b = test::read_bytes(dir / "m.las");
  ASSERT_EQ(b.size(), 375u + 1000u * 30u);
  EXPECT_EQ(b.substr(0, 4), "LASF");
  EXPECT_EQ(at<uint16_t>(b, 6) & 0x10, 0x10);  // WKT bit, required for formats 6-10
  EXPECT_EQ(at<uint8_t>(b, 24), 1);
  EXPECT_EQ(at<uint8_t>(b, 25), 4);
  EXPECT_EQ(at<uint16_t>(b, 94), 375);
  EXPECT_EQ(at<uint32_t>(b, 96), 375u);
  EXPECT_EQ(at<uint8_t>(b, 104), 6);
  EXPECT_EQ(at<uint16_t>(b, 105), 30);
  EXPECT_EQ(at<uint32_t>(b, 107), 0u);  // legacy count must be 0 for formats 6-10
  EXPECT_EQ(at<uint64_t>(b, 247), 1000u);
  EXPECT_EQ(at<uint64_t>(b, 255), 1000u);  // all points are return 1
  Eigen::Vector3d lo = c.xyz[0], hi = c.xyz[0];
  for (const auto& p : c.xyz) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(at<double>(b, 131 + 8 * k), 0.001);
    EXPECT_EQ(at<double>(b, 155 + 8 * k), std::floor(lo[k]));  // default offset: floor(min)
    EXPECT_NEAR(at<double>(b, 179 + 16 * k), hi[k], 0.0005);   // max x, min x, max y, ...
    EXPECT_NEAR(at<double>(b, 187 + 16 * k), lo[k], 0.0005);
  }
  // First record: X = round((x - offset) / scale), return byte 1 of 1.
  EXPECT_EQ(at<int32_t>(b, 375), std::lround((500000.123 - std::floor(lo[0])) / 0.001));
  EXPECT_EQ(at<uint8_t>(b, 375 + 14), 0x11);
}

TEST(Las, RoundTripKeepsMillimetresAndAttributes) {
  TempDir dir;
  const PointCloud c = utm_cloud();
  for (int format : {6, 7, 1, 3}) {
    WriteOptions o;
    o.las_point_format = format;
    write_cloud(dir / "m.las", c, o);
    ReadStats st;
    const PointCloud r = read_cloud(dir / "m.las", &st);
    ASSERT_EQ(r.size(), c.size()) << format;
    EXPECT_EQ(st.points_in_file, c.size());
    for (size_t i = 0; i < c.size(); ++i)
      ASSERT_LE((r.xyz[i] - c.xyz[i]).cwiseAbs().maxCoeff(), 0.0005 + 1e-9) << "format " << format << " point " << i;
    EXPECT_EQ(r.time, c.time) << format;  // GPS time is a double: exact
    EXPECT_EQ(r.intensity[0], 0.f);
    EXPECT_EQ(r.intensity[1], 65535.f);
    EXPECT_EQ(r.intensity[2], 13.f);
    EXPECT_EQ(r.intensity[200], c.intensity[200]);
    EXPECT_EQ(r.sweep[3], 65535u);
    EXPECT_EQ(r.sweep[500], c.sweep[500]);
    EXPECT_EQ(r.find_extra("red") != nullptr, format == 7 || format == 3);
  }
}

TEST(Las, ReaderHonoursRecordLengthWithExtraBytes) {
  TempDir dir;
  const PointCloud c = utm_cloud();
  write_cloud(dir / "m.las", c);
  std::string b = test::read_bytes(dir / "m.las");
  // Re-lay the records with 6 extra bytes each (as files with 'extra bytes' VLRs have).
  std::string wide = b.substr(0, 375);
  const uint16_t len = 36;
  std::memcpy(wide.data() + 105, &len, 2);
  for (size_t i = 0; i < 1000; ++i) wide += b.substr(375 + 30 * i, 30) + std::string(6, '\x7f');
  test::write_bytes(dir / "wide.las", wide);
  const PointCloud r = read_cloud(dir / "wide.las");
  ASSERT_EQ(r.size(), 1000u);
  for (size_t i = 0; i < 1000; ++i) ASSERT_LE((r.xyz[i] - c.xyz[i]).cwiseAbs().maxCoeff(), 0.0005 + 1e-9);
  EXPECT_EQ(r.time, c.time);
}

TEST(Las, CoordinatesOutsideInt32AreAnErrorAndLeaveNoFile) {
  TempDir dir;
  PointCloud c;
  c.xyz = {{0, 0, 0}, {3e6, 0, 0}};  // 3e9 mm > int32
  EXPECT_THROW(write_cloud(dir / "bad.las", c), Error);
  EXPECT_EQ(dir.entries(), 0u);
}

nlohmann::json node_read(const std::filesystem::path& file, const std::string& loader, const TempDir& dir) {
  const auto r = test::run("node " + test::js_dir() + "/read_las.mjs " + file.string() + " " + loader, dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

TEST(Las, LoadersGlReadsOurFormat6And3WithinOneMillimetre) {
  const std::string why = test::node_missing();
  if (!why.empty()) GTEST_SKIP() << why;
  TempDir dir;
  const PointCloud c = utm_cloud();
  // LAZRsLoader reads LAS 1.4 format 6; the default laz-perf LASLoader only LAS <= 1.3 formats
  // 0-3, so it gets the LAS 1.2 format 3 file.
  const std::pair<int, std::string> cases[] = {{6, "rs"}, {7, "rs"}, {3, "rs"}, {3, "perf"}, {1, "perf"}};
  for (const auto& [format, loader] : cases) {
    WriteOptions o;
    o.las_point_format = format;
    write_cloud(dir / "m.las", c, o);
    const nlohmann::json j = node_read(dir / "m.las", loader, dir);
    SCOPED_TRACE("format " + std::to_string(format) + " loader " + loader);
    ASSERT_EQ(j["count"].get<size_t>(), c.size());
    EXPECT_EQ(j["format"].get<int>(), format);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(j["first"][k].get<double>(), c.xyz[0][k], 0.001);
      EXPECT_NEAR(j["last"][k].get<double>(), c.xyz.back()[k], 0.001);
      EXPECT_NEAR(j["header_mins"][k].get<double>(), j["mins"][k].get<double>(), 1e-9);
      EXPECT_NEAR(j["header_maxs"][k].get<double>(), j["maxs"][k].get<double>(), 1e-9);
    }
    EXPECT_NEAR(j["first"][0].get<double>(), 500000.123, 0.001);
    EXPECT_NEAR(j["first"][1].get<double>(), 5400000.456, 0.001);
    EXPECT_EQ(j["last_intensity"].get<double>(), c.intensity.back());
  }
}

// A CRS (EPSG:25832 through PROJ) goes into one OGC WKT VLR after the header: LAS 1.4 flags it
// (global encoding bit 4), the points still start where the header says (loaders.gl reads them),
// and the WKT read back is the same CRS to PROJ. Formats 6 and 3 (LAS 1.2 has no WKT flag).
TEST(Las, CrsIsAWktVlrThatProjReadsBack) {
  TempDir dir;
  const PointCloud c = utm_cloud();
  const Crs crs = resolve_crs("EPSG:25832");
  EXPECT_EQ(crs.id, "EPSG:25832");
  EXPECT_NE(crs.name.find("UTM zone 32N"), std::string::npos) << crs.name;
  for (int format : {6, 3}) {
    SCOPED_TRACE("format " + std::to_string(format));
    WriteOptions o;
    o.las_point_format = format;
    o.crs_wkt = crs.wkt;
    write_cloud(dir / "crs.las", c, o);
    std::ifstream f(dir / "crs.las", std::ios::binary);
    const std::string b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const size_t header = format == 6 ? 375 : 227;
    uint16_t header_size, record_id, length, encoding;
    uint32_t offset, vlrs;
    std::memcpy(&encoding, b.data() + 6, 2);
    std::memcpy(&header_size, b.data() + 94, 2);
    std::memcpy(&offset, b.data() + 96, 4);
    std::memcpy(&vlrs, b.data() + 100, 4);
    std::memcpy(&record_id, b.data() + header + 18, 2);
    std::memcpy(&length, b.data() + header + 20, 2);
    EXPECT_EQ(header_size, header);
    EXPECT_EQ(vlrs, 1u);
    EXPECT_EQ(b.substr(header + 2, 16), std::string("LASF_Projection\0", 16));
    EXPECT_EQ(record_id, 2112);
    EXPECT_EQ(length, crs.wkt.size() + 1);
    EXPECT_EQ(offset, header + 54 + length);
    EXPECT_EQ(b.substr(header + 54, crs.wkt.size()), crs.wkt);
    EXPECT_EQ((encoding >> 4) & 1, format == 6 ? 1 : 0);
    ReadStats st;
    const PointCloud r = read_cloud(dir / "crs.las", &st);
    ASSERT_EQ(r.size(), c.size());
    EXPECT_EQ(resolve_crs(st.crs_wkt).id, "EPSG:25832");
    const std::string why = test::node_missing();
    if (!why.empty()) continue;
    const nlohmann::json j = node_read(dir / "crs.las", "rs", dir);
    ASSERT_EQ(j["count"].get<size_t>(), c.size());
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(j["last"][k].get<double>(), c.xyz.back()[k], 0.001);
  }
  EXPECT_THROW(resolve_crs("EPSG:4326"), Error);  // geographic: degrees, not the map's metres
  EXPECT_THROW(resolve_crs("EPSG:99999"), Error);
}

}  // namespace
}  // namespace wearmap
