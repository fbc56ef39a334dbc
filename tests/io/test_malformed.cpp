// Malformed inputs: every reader must throw one wearmap::Error naming the file (and line or byte)
// with the reason; never crash, never return a partial cloud. Failed writes leave no file.
#include <cstring>

#include "../../src/io/lzf.hpp"
#include "io_test_util.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/cloud_io.hpp"

namespace wearmap {
namespace {
using test::TempDir;

const char* kPcdHead = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";

struct Bad {
  const char* name;
  std::string bytes;
  const char* reason_part;  // expected in the message
  const char* where_suffix; // expected right after the file name in where() ("" = nothing more)
};

std::string pts(int n) {
  std::string s;
  for (int i = 0; i < n * 3; ++i) s += test::raw(float(i));
  return s;
}

std::vector<Bad> bad_files() {
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + std::string(40, '\0');
  const std::string comp_ok = [] {
    const std::string soa = pts(4);
    const auto c = io::lzf_compress(reinterpret_cast<const uint8_t*>(soa.data()), soa.size());
    return std::string(c.begin(), c.end());
  }();
  const std::string head4 = std::string(kPcdHead) + "WIDTH 4\nHEIGHT 1\nPOINTS 4\n";
  return {
      {"trunc.pcd", head4 + "DATA binary\n" + pts(3), "truncated", " byte"},
      {"points.pcd", std::string(kPcdHead) + "WIDTH 4\nHEIGHT 2\nPOINTS 4\nDATA binary\n" + pts(4), "differs from WIDTH", ":9"},
      {"short.pcd", head4 + "DATA ascii\n1 2 3\n4 5 6\n", "data has 2 points", ":"},
      {"cols.pcd", head4 + "DATA ascii\n1 2 3\n4 5\n", "expected 3 values", ":11"},
      {"text.pcd", head4 + "DATA ascii\n1 2 3\n4 five 6\n1 2 3\n1 2 3\n", "'five'", ":11"},
      {"type.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nPOINTS 1\nDATA binary\n" +
                       std::string(11, '\0'), "unsupported TYPE F SIZE 3", ":8"},
      {"ftype.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nCOUNT 1 1 1\nWIDTH 1\nPOINTS 1\nDATA binary\n",
       "unsupported TYPE Q", ":8"},
      {"image.pcd", png, "not a PCD file", ":1"},
      {"nodata.pcd", std::string(kPcdHead) + "WIDTH 4\n", "no DATA line", ""},
      {"enc.pcd", head4 + "DATA zip\n", "unknown DATA encoding", ":9"},
      {"lzfsize.pcd", head4 + "DATA binary_compressed\n" + test::raw(uint32_t(comp_ok.size())) + test::raw(uint32_t(47)) + comp_ok,
       "uncompressed size 47", " byte"},
      {"lzftrunc.pcd", head4 + "DATA binary_compressed\n" + test::raw(uint32_t(comp_ok.size() + 10)) + test::raw(uint32_t(48)) + comp_ok,
       "compressed bytes declared", " byte"},
      {"lzfbad.pcd", head4 + "DATA binary_compressed\n" + test::raw(uint32_t(4)) + test::raw(uint32_t(48)) + "\x3f\x3f\x3f\x3f",
       "LZF", ""},
      {"lzfnone.pcd", head4 + "DATA binary_compressed\n" + "\x01\x00", "no size words", " byte"},
      {"noxyz.pcd", "VERSION 0.7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n", "no x, y and z", ""},
      {"huge.pcd", std::string(kPcdHead) + "WIDTH 4611686018427387904\nHEIGHT 4\nPOINTS 0\nDATA binary\n", "differs from WIDTH", ":9"},
      {"bad.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
                  "end_header\n" + pts(4), "truncated", " byte"},
      {"image.ply", png, "not a PLY file", ":1"},
      {"noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no end_header", ""},
      {"asc.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
                  "1 2 3\n4 5\n", "data ends inside element", ":"},
      {"image.las", png, "not a LAS file", " byte 0"},
      {"short.las", "LASF" + std::string(100, '\0'), "header is truncated", " byte"},
      {"odd.bin", std::string(33, '\0'), "not a multiple of 16", " byte 32"},
      {"text.csv", "x,y,z\n1,2,3\n4,zz,6\n", "'zz'", ":3"},
      {"cols.csv", "1 2 3\n4 5 6 7\n", "expected 3 values", ":2"},
      {"two.csv", "1 2\n", "at least 3 values", ":1"},
      {"image.csv", png, "binary data", ":"},
  };
}

TEST(Malformed, EveryBadFileThrowsOneErrorNamingFileAndPlace) {
  TempDir dir;
  for (const Bad& b : bad_files()) {
    const auto path = dir / b.name;
    test::write_bytes(path, b.bytes);
    try {
      const PointCloud c = read_cloud(path);
      ADD_FAILURE() << b.name << ": accepted, " << c.size() << " points";
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_code(), 1) << b.name;
      EXPECT_EQ(e.where().rfind(path.string() + b.where_suffix, 0), 0u) << b.name << ": where = " << e.where();
      EXPECT_NE(e.reason().find(b.reason_part), std::string::npos) << b.name << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << b.name << ": multi-line message";
    } catch (const std::exception& e) {
      ADD_FAILURE() << b.name << ": not a wearmap::Error: " << e.what();
    }
  }
}

TEST(Malformed, TruncatingAValidLasAnywhereIsAnError) {
  TempDir dir;
  write_cloud(dir / "ok.las", test::random_cloud(50, {1000, 2000, 30}));
  const std::string b = test::read_bytes(dir / "ok.las");
  for (size_t cut : {size_t(10), size_t(226), size_t(300), size_t(375), b.size() - 1}) {
    test::write_bytes(dir / "cut.las", b.substr(0, cut));
    EXPECT_THROW(read_cloud(dir / "cut.las"), Error) << "cut at " << cut;
  }
}

TEST(Malformed, EveryPrefixOfABinaryFileIsAnError) {
  // Cutting a binary file anywhere must be an error (never a crash, never a shorter cloud).
  TempDir dir;
  const PointCloud c = test::random_cloud(20, {0, 0, 0});
  for (const char* name : {"f.pcd", "f.ply"}) {
    for (const char* enc : {"binary", "binary_compressed"}) {
      if (std::string(name) == "f.ply" && std::string(enc) == "binary_compressed") continue;
      WriteOptions o;
      o.encoding = enc;
      write_cloud(dir / name, c, o);
      const std::string b = test::read_bytes(dir / name);
      for (size_t cut = 0; cut < b.size(); cut += 7) {
        test::write_bytes(dir / (std::string("cut-") + name), b.substr(0, cut));
        EXPECT_THROW(read_cloud(dir / (std::string("cut-") + name)), Error) << name << " " << enc << " cut " << cut;
      }
    }
  }
}

TEST(Malformed, UnknownExtensionAndBadOptionsAreUsageErrors) {
  TempDir dir;
  try {
    read_cloud(dir / "x.foo");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_code(), 2);
  }
  WriteOptions o;
  o.encoding = "zip";
  try {
    write_cloud(dir / "x.pcd", test::random_cloud(3, {0, 0, 0}), o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_code(), 2);
  }
  o = {};
  o.las_point_format = 2;
  EXPECT_THROW(write_cloud(dir / "x.las", test::random_cloud(3, {0, 0, 0}), o), Error);
  EXPECT_EQ(dir.entries(), 0u);
}

TEST(Malformed, InconsistentCloudIsRejectedBeforeWriting) {
  TempDir dir;
  PointCloud c = test::random_cloud(10, {0, 0, 0});
  c.intensity.pop_back();
  EXPECT_THROW(write_cloud(dir / "x.pcd", c), Error);
  EXPECT_THROW(write_cloud(dir / "missing-dir" / "x.pcd", test::random_cloud(3, {0, 0, 0})), Error);
  EXPECT_EQ(dir.entries(), 0u);
}

}  // namespace
}  // namespace wearmap
