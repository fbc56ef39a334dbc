#pragma once
// Internal: the chunk records of a ROS1 bag (v2.0 format, wiki.ros.org/Bags/Format/2.0), read
// directly for what rosbag's API does not expose: the compression of each chunk.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

namespace wearmap::detail {

struct BagChunkSummary {
  std::string version;                        // "2.0" from the "#ROSBAG V2.0" line
  std::map<std::string, size_t> chunks;       // compression ("none", "bz2", "lz4") -> chunk count
  uint64_t compressed_bytes = 0, uncompressed_bytes = 0;
  bool complete = true;                       // false when the file ends inside a record
  // false when a record header holds a field running past the header's end (rosbag's
  // ros::Header::parse trusts field lengths and reads past its buffer: found by fuzz_bag)
  bool headers_ok = true;
};

// Throws wearmap::Error naming the file when it is not a bag.
BagChunkSummary scan_bag_chunks(const std::filesystem::path& bag);

}  // namespace wearmap::detail
