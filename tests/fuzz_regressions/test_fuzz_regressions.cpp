// Every input a fuzz target once crashed on (tests/data/fuzz_regressions/<target>/) is fed to the
// same parser in the normal build: it must throw wearmap::Error or succeed, nothing else (no other
// exception type, no crash; the ASan build `make test-asan` also catches memory errors here).
// The seed corpora (fuzz/corpus/<target>/) are real files cut down: they must parse.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../../src/io/bag_msgs.hpp"  // internal decoder (no public API decodes raw messages)
#include "wearmap/core/error.hpp"
#include "wearmap/io/bag.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/dataset.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/io/tum.hpp"
#include "wearmap/io/velodyne.hpp"
#include "wearmap/mapping/config.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kSource = WEARMAP_SOURCE_DIR;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The input as a file with the extension the target uses (parsers choose the format by it).
fs::path as_file(const fs::path& input, const std::string& ext) {
  const fs::path dir = fs::temp_directory_path() / ("wearmap-fuzz-regr-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / (input.filename().string() + ext);
  std::ofstream(p, std::ios::binary) << slurp(input);
  return p;
}

void read_all(const fs::path& p) {
  wearmap::Recording rec = wearmap::open_recording(p);
  for (auto& s : rec.lidars) {
    wearmap::Sweep sweep;
    while (s->next(sweep)) sweep.cloud.check_consistent();
  }
  std::ostringstream out;
  wearmap::describe_recording(p, out);
}

void decode_packets(const std::string& b) {
  if (b.empty()) return;
  wearmap::VelodyneConfig c;
  c.returns = static_cast<wearmap::ReturnSelection>(uint8_t(b[0]) % 3);
  c.frame = (b[0] & 4) ? wearmap::VelodyneFrame::VeloView : wearmap::VelodyneFrame::Ros;
  c.per_laser_azimuth = (b[0] & 8) != 0;
  c.split_azimuth_deg = (uint8_t(b[0]) >> 4) * 22.5;
  wearmap::SweepSplitter splitter(c.split_azimuth_deg);
  std::vector<wearmap::LidarSweep> done;
  wearmap::VelodynePacket packet;
  const auto* data = reinterpret_cast<const uint8_t*>(b.data()) + 1;
  const size_t size = b.size() - 1;
  for (size_t off = 0, k = 0; off < size; off += wearmap::kVelodyneDataBytes, ++k) {
    try {
      wearmap::decode_vlp16_packet(data + off, std::min(wearmap::kVelodyneDataBytes, size - off), c, packet);
    } catch (const wearmap::Error&) {
      continue;
    }
    splitter.add(packet, k, done);
  }
  wearmap::LidarSweep last;
  splitter.finish(last);
}

void decode_bag_msg(const std::string& b) {
  if (b.empty()) return;
  const std::vector<uint8_t> bytes(b.begin() + 1, b.end());
  if (b[0] & 1) {
    wearmap::detail::ImuMessage m;
    wearmap::detail::parse_imu(bytes, m);
    return;
  }
  wearmap::detail::RosHeader h;
  wearmap::Cloud2View v;
  wearmap::detail::parse_pointcloud2(bytes, h, v);
  wearmap::cloud_from_pointcloud2(v).cloud.check_consistent();
}

using Parser = std::function<void(const fs::path& input)>;

Parser file_parser(const std::string& ext, std::function<void(const fs::path&)> f) {
  return [ext, f](const fs::path& input) { f(as_file(input, ext)); };
}
Parser cloud(const std::string& ext) {
  return file_parser(ext, [](const fs::path& p) { wearmap::read_cloud(p).check_consistent(); });
}

// fuzz target -> the parser it drives (same as fuzz/fuzz_<target>.cpp).
const std::map<std::string, Parser>& parsers() {
  static const std::map<std::string, Parser> m = {
      {"fuzz_pcd", cloud(".pcd")},
      {"fuzz_ply", cloud(".ply")},
      {"fuzz_las", cloud(".las")},
      {"fuzz_kitti", cloud(".bin")},
      {"fuzz_csv", cloud(".csv")},
      {"fuzz_rig", file_parser(".yaml", [](const fs::path& p) { wearmap::read_rig(p); })},
      {"fuzz_reference", file_parser(".yaml", [](const fs::path& p) { wearmap::read_reference(p); })},
      {"fuzz_imu", file_parser(".csv", [](const fs::path& p) { wearmap::read_imu_csv(p); })},
      {"fuzz_times", file_parser(".txt", [](const fs::path& p) { wearmap::read_times(p); })},
      {"fuzz_tum", file_parser(".tum", [](const fs::path& p) { wearmap::read_tum(p); })},
      {"fuzz_run_config", file_parser(".yaml", [](const fs::path& p) { wearmap::validate(wearmap::load_run_config(p)); })},
      {"fuzz_pcap", file_parser(".pcap", read_all)},
#ifdef WEARMAP_WITH_ROS
      {"fuzz_bag", file_parser(".bag", read_all)},
#endif
      {"fuzz_vlp16_packet", [](const fs::path& p) { decode_packets(slurp(p)); }},
      {"fuzz_bag_msg", [](const fs::path& p) { decode_bag_msg(slurp(p)); }},
  };
  return m;
}

std::vector<fs::path> inputs_of(const fs::path& dir) {
  std::vector<fs::path> v;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string()[0] != '.') v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

// "error" when it threw wearmap::Error, "ok" when it parsed; anything else fails the test.
std::string outcome(const std::string& target, const fs::path& input) {
  try {
    parsers().at(target)(input);
    return "ok";
  } catch (const wearmap::Error& e) {
    EXPECT_FALSE(e.reason().empty()) << input;
    return "error";
  } catch (const std::exception& e) {
    ADD_FAILURE() << input << ": non-wearmap exception " << typeid(e).name() << ": " << e.what();
    return "other";
  }
}

}  // namespace

class FuzzRegressions : public ::testing::Test {
 protected:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("wearmap-fuzz-regr-" + std::to_string(::getpid())), ec);
  }
};

TEST_F(FuzzRegressions, StoredCrashInputsThrowWearmapErrorOrParse) {
  const fs::path root = kSource / "tests/data/fuzz_regressions";
  size_t n = 0;
  for (const auto& dir : fs::directory_iterator(root)) {
    if (!dir.is_directory()) continue;
    const std::string target = dir.path().filename().string();
    if (!parsers().count(target)) {
      EXPECT_EQ(target, "fuzz_bag") << "no parser known for " << dir.path();  // bags: WEARMAP_WITH_ROS only
      continue;
    }
    for (const fs::path& input : inputs_of(dir.path())) {
      SCOPED_TRACE(input.string());
      const std::string r = outcome(target, input);
      EXPECT_TRUE(r == "ok" || r == "error") << r;
      ++n;
    }
  }
  std::cout << n << " stored fuzz findings replayed\n";
}

// Each target's parser accepts the real seeds it is fuzzed from (so a target is not fuzzing an
// always-failing path), except seeds made to exercise an error path (none so far).
TEST_F(FuzzRegressions, SeedCorporaParse) {
  size_t n = 0;
  for (const auto& [target, parser] : parsers()) {
    for (const fs::path& input : inputs_of(kSource / "fuzz/corpus" / target)) {
      SCOPED_TRACE(input.string());
      EXPECT_EQ(outcome(target, input), "ok");
      ++n;
    }
  }
  EXPECT_GT(n, 20u);
}
