#pragma once
// The files of `wearmap run --out DIR`: trajectory.tum, map.{las,ply,pcd}, frames.csv,
// summary.json, report.html (+ map_top.png, map_side.png). Every file is written atomically.
#include <filesystem>
#include <string>

#include "wearmap/mapping/pipeline.hpp"

namespace wearmap {

// Creates `out`; throws usage_error when it exists and is not an empty directory, unless force.
void prepare_output_dir(const std::filesystem::path& out, bool force);

std::string frames_csv(const RunResult& result);
std::string summary_json(const RunResult& result);
void write_run_outputs(const RunResult& result, const std::filesystem::path& out);
void write_run_report(const RunResult& result, const std::filesystem::path& out);  // report.html + PNGs

// Atomic write of a point cloud: written beside the target under a temporary name, then renamed.
void write_cloud_atomic(const std::filesystem::path& path, const PointCloud& cloud);

}  // namespace wearmap
