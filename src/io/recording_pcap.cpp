// Placeholder until the VLP-16 pcap reader lands (issue 6).
#include "recording_internal.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::detail {
Recording open_pcap_recording(const std::filesystem::path& pcap, const RecordingOptions&) {
  throw Error(pcap.string(), "pcap input is not supported yet");
}
void describe_pcap(const std::filesystem::path& pcap, std::ostream&) {
  throw Error(pcap.string(), "pcap input is not supported yet");
}
}  // namespace wearmap::detail
