// Placeholder until the ROS1 bag reader lands (issue 6).
#include "recording_internal.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::detail {
Recording open_bag_recording(const std::filesystem::path& bag, const RecordingOptions&) {
  throw Error(bag.string(), "bag input is not supported yet");
}
void describe_bag(const std::filesystem::path& bag, std::ostream&) {
  throw Error(bag.string(), "bag input is not supported yet");
}
}  // namespace wearmap::detail
