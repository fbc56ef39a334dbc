#pragma once
// Internal: the input kinds behind open_recording() / describe_recording().
#include <iosfwd>

#include "wearmap/io/recording.hpp"

namespace wearmap::detail {

Recording open_pcap_recording(const std::filesystem::path& pcap, const RecordingOptions& options);
void describe_pcap(const std::filesystem::path& pcap, std::ostream& out);

// Only when built with WEARMAP_WITH_ROS.
Recording open_bag_recording(const std::filesystem::path& bag, const RecordingOptions& options);
void describe_bag(const std::filesystem::path& bag, std::ostream& out);

}  // namespace wearmap::detail
