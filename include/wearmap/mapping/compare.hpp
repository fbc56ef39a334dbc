#pragma once
// `wearmap compare`: the paper's four cases (scan-to-scan / scan-to-map x IMU off / on) on the same
// recording; Table 4 (average RMSE, min RMSE, running time) plus ATE and reference-distance RMSE when
// the truth exists.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "wearmap/io/recording.hpp"
#include "wearmap/mapping/pipeline.hpp"

namespace wearmap {

struct CompareCase {
  std::string name;  // folder name, e.g. "scan-to-map_imu-on"
  std::string mode;  // scan-to-scan | scan-to-map
  bool imu = false;
};
std::vector<CompareCase> paper_cases(bool has_imu);  // without IMU data: the two IMU-off cases

struct CompareRow {
  CompareCase c;
  RunStats stats;
  RunEvaluation evaluation;
  std::vector<double> rmse;  // per sweep (NaN when not evaluated)
  bool interrupted = false;
};

// Runs each case (opening the recording anew) into out/<case>/ and writes table.md, table.csv and
// report.html into out. `open` opens the recording; `base` holds the shared settings.
std::vector<CompareRow> run_compare(const std::function<Recording()>& open, const RunConfig& base,
                                    const std::filesystem::path& out, const RunOptions& options);
std::string compare_table_md(const std::vector<CompareRow>& rows);
std::string compare_table_csv(const std::vector<CompareRow>& rows);

}  // namespace wearmap
