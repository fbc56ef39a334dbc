// libFuzzer target: a .bag file through open_recording() (rosbag_storage + wearmap's topic
// selection and message decoding) with every sweep read, and describe_recording() (`wearmap info`,
// which also scans the chunk records itself, src/io/bag_scan.cpp). Exceptions thrown by
// rosbag_storage must reach the caller as wearmap::Error.
#include <sstream>

#include "fuzz_common.hpp"
#include "wearmap/io/recording.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static wearmap::fuzz::InputFile file("bag", ".bag");
  const auto& path = file.write(data, size);
  wearmap::fuzz::expect_error_or_success([&] {
    wearmap::Recording rec = wearmap::open_recording(path);
    for (auto& stream : rec.lidars) {
      wearmap::Sweep sweep;
      while (stream->next(sweep)) wearmap::fuzz::check_cloud(sweep.cloud);
    }
  });
  wearmap::fuzz::expect_error_or_success([&] {
    std::ostringstream out;
    (void)wearmap::describe_recording(path, out);
  });
  return 0;
}
