// libFuzzer target: the bag reader's message decoding (src/io/bag_msgs.hpp, wearmap/io/bag.hpp):
// serialized sensor_msgs/PointCloud2 -> parse_pointcloud2 -> cloud_from_pointcloud2, and
// serialized sensor_msgs/Imu -> parse_imu. First input byte: even = PointCloud2, odd = Imu; the
// rest is the message as a bag stores it.
#include <cmath>

#include "bag_msgs.hpp"
#include "fuzz_common.hpp"
#include "wearmap/io/bag.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const bool imu = data[0] & 1;
  const std::vector<uint8_t> bytes(data + 1, data + size);
  wearmap::fuzz::expect_error_or_success([&] {
    if (imu) {
      wearmap::detail::ImuMessage msg;
      wearmap::detail::parse_imu(bytes, msg);
      return;
    }
    wearmap::detail::RosHeader header;
    wearmap::Cloud2View view;
    wearmap::detail::parse_pointcloud2(bytes, header, view);
    if (view.data < bytes.data() || view.data + view.size > bytes.data() + bytes.size())
      wearmap::fuzz::fail("Cloud2View points outside the message bytes");
    const wearmap::Cloud2Result r = wearmap::cloud_from_pointcloud2(view);
    wearmap::fuzz::check_cloud(r.cloud);
    for (const auto& p : r.cloud.xyz)
      if (!p.allFinite()) wearmap::fuzz::fail("cloud_from_pointcloud2 kept a non-finite point");
  });
  return 0;
}
