// libFuzzer target: a .pcap through open_recording() (libpcap -> UDP -> VLP-16 decoder -> sweep
// splitter), every sweep read, then the `wearmap info` summary of the same file.
#include <sstream>

#include "fuzz_common.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/io/velodyne.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static wearmap::fuzz::InputFile file("pcap", ".pcap");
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
