#pragma once
// The options `wearmap run` and `wearmap compare` share (defined in cmd_run.cpp).
#include <atomic>
#include <map>
#include <string>
#include <vector>

#include "command.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/mapping/pipeline.hpp"

namespace wearmap::cli {

struct RunCliOptions {
  std::string input, out, config, rig, imu_file;
  std::string lidar_topic, imu_topic;  // bag topics (--lidar-topic: a comma list, in rig order)
  int port = 2368;                     // pcap: the first lidar's data port
  std::string returns = "strongest";   // pcap: dual-return data
  bool force = false;
  std::map<std::string, std::string> settings;  // key -> text, applied over the config file
  std::vector<std::string> set;                 // --set key=value
};

extern std::atomic<bool> g_stop;
void add_run_options(CLI::App& sub, RunCliOptions& o, bool with_mode);
RunConfig resolve_config(const RunCliOptions& o);
RecordingOptions recording_options(const RunCliOptions& o, int num_threads);
void install_sigint();
RunOptions progress_options(const std::string& what);

}  // namespace wearmap::cli
