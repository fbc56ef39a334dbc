// libFuzzer target: decode_vlp16_packet() + SweepSplitter on raw UDP payloads (no pcap framing).
// The input is a sequence of 1206-byte payloads; the first byte picks the decoder settings.
#include <algorithm>

#include "fuzz_common.hpp"
#include "wearmap/io/velodyne.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  wearmap::VelodyneConfig config;
  const uint8_t mode = data[0];
  config.returns = static_cast<wearmap::ReturnSelection>(mode % 3);
  config.frame = (mode & 4) ? wearmap::VelodyneFrame::VeloView : wearmap::VelodyneFrame::Ros;
  config.per_laser_azimuth = (mode & 8) != 0;
  config.split_azimuth_deg = (mode >> 4) * 22.5;
  ++data;
  --size;
  wearmap::fuzz::expect_error_or_success([&] {
    wearmap::SweepSplitter splitter(config.split_azimuth_deg);
    std::vector<wearmap::LidarSweep> done;
    wearmap::VelodynePacket packet;
    size_t number = 0;
    for (size_t off = 0; off < size; off += wearmap::kVelodyneDataBytes, ++number) {
      const size_t n = std::min(wearmap::kVelodyneDataBytes, size - off);
      try {
        wearmap::decode_vlp16_packet(data + off, n, config, packet);
      } catch (const wearmap::Error&) {
        continue;  // the pcap reader skips (and counts) such packets
      }
      splitter.add(packet, number, done);
    }
    wearmap::LidarSweep last;
    if (splitter.finish(last)) done.push_back(std::move(last));
    for (const auto& sweep : done) wearmap::fuzz::check_cloud(sweep.cloud);
  });
  return 0;
}
