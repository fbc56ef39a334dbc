// LZF: hand-assembled streams from the format description, round trips, corrupt data, and a
// cross-check against lzfjs (a port of liblzf, the library PCL uses) in both directions.
#include <random>

#include "../../src/io/lzf.hpp"
#include "io_test_util.hpp"

namespace wearmap {
namespace {

std::string decode(const std::string& in, size_t n, std::string* error = nullptr) {
  std::string out(n, '\0');
  std::string e;
  const bool ok = io::lzf_decompress(reinterpret_cast<const uint8_t*>(in.data()), in.size(),
                                     reinterpret_cast<uint8_t*>(out.data()), n, &e);
  if (error) *error = e;
  return ok ? out : "<failed: " + e + ">";
}
std::string encode(const std::string& in) {
  const auto v = io::lzf_compress(reinterpret_cast<const uint8_t*>(in.data()), in.size());
  return std::string(v.begin(), v.end());
}

TEST(Lzf, DecodesHandAssembledStreams) {
  // literal run "abc" (ctrl 2), back-reference length 3 (code 1) distance 3 (off 2): "abcabc"
  EXPECT_EQ(decode(std::string("\x02" "abc" "\x20\x02", 6), 6), "abcabc");
  // literal "a", then a long back-reference: code 7 + extra byte 1 = 8, length 10, distance 1:
  // an overlapping copy repeats the byte.
  EXPECT_EQ(decode(std::string("\x00" "a" "\xe0\x01\x00", 5), 11), std::string(11, 'a'));
}

TEST(Lzf, RoundTripsRandomStructuredAndEmptyData) {
  std::mt19937 rng(3);
  std::string random(100000, '\0');
  for (char& c : random) c = static_cast<char>(rng());
  std::string structured;
  for (int i = 0; i < 50000; ++i) structured += test::raw(float(i % 700) * 0.01f);
  for (const std::string& in : {random, structured, std::string(), std::string("ab"), std::string(70000, 'z')}) {
    const std::string c = encode(in);
    EXPECT_LE(c.size(), in.size() + in.size() / 32 + 1);
    EXPECT_EQ(decode(c, in.size()), in);
  }
  EXPECT_LT(encode(structured).size(), structured.size() / 2);
}

TEST(Lzf, RejectsCorruptData) {
  std::string err;
  decode(std::string("\x20\x05", 2), 4, &err);  // reference before any output
  EXPECT_NE(err.find("before the start"), std::string::npos) << err;
  decode(std::string("\x05" "ab", 3), 6, &err);  // literal run cut short
  EXPECT_NE(err.find("past the end"), std::string::npos) << err;
  decode(std::string("\x02" "abc", 4), 5, &err);  // decodes to fewer bytes than declared
  EXPECT_NE(err.find("fewer"), std::string::npos) << err;
  decode(std::string("\x02" "abc", 4), 2, &err);  // more
  EXPECT_NE(err.find("more"), std::string::npos) << err;
  decode(std::string("\x00" "a" "\xe0", 3), 11, &err);  // long reference without its bytes
  EXPECT_NE(err.find("cut short"), std::string::npos) << err;
}

TEST(Lzf, InteroperatesWithLiblzfPortLzfjs) {
  const std::string why = test::node_missing();
  if (!why.empty()) GTEST_SKIP() << why;
  test::TempDir dir;
  std::string data;
  std::mt19937 rng(5);
  for (int i = 0; i < 40000; ++i) data += test::raw(float(rng() % 1000) * 0.5f) + test::raw(uint16_t(i % 16));
  test::write_bytes(dir / "raw.bin", data);
  test::write_bytes(dir / "ours.lzf", encode(data));
  const std::string js = "node " + test::js_dir() + "/lzf.mjs ";
  auto r = test::run(js + "decompress " + (dir / "ours.lzf").string() + " " + (dir / "theirs.out").string(), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(test::read_bytes(dir / "theirs.out") == data) << "lzfjs cannot decode our LZF";
  r = test::run(js + "compress " + (dir / "raw.bin").string() + " " + (dir / "theirs.lzf").string(), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(decode(test::read_bytes(dir / "theirs.lzf"), data.size()), data) << "we cannot decode liblzf's LZF";
}

}  // namespace
}  // namespace wearmap
