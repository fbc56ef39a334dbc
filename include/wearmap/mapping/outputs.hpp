#pragma once
// The files of `wearmap run --out DIR`: trajectory.tum, map.{las,ply,pcd}, frames.csv,
// summary.json, report.html (+ map_top.png, map_side.png). Every file is written atomically.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "wearmap/io/cloud_io.hpp"
#include "wearmap/mapping/pipeline.hpp"

namespace wearmap {

// Creates `out`; throws usage_error when it exists and is not an empty directory, unless force.
// Returns whether it created the folder.
bool prepare_output_dir(const std::filesystem::path& out, bool force);

// An output folder a command created (prepare_output_dir returned true) is removed again, with
// whatever is in it, when the guard goes out of scope before keep(): a failed run leaves nothing.
class CreatedDirGuard {
 public:
  CreatedDirGuard(std::filesystem::path dir, bool created) : dir_(std::move(dir)), created_(created) {}
  ~CreatedDirGuard();
  CreatedDirGuard(const CreatedDirGuard&) = delete;
  CreatedDirGuard& operator=(const CreatedDirGuard&) = delete;
  void keep() { created_ = false; }

 private:
  std::filesystem::path dir_;
  bool created_;
};

std::string frames_csv(const RunResult& result);
std::string summary_json(const RunResult& result);
void write_run_outputs(const RunResult& result, const std::filesystem::path& out);
// write_run_outputs with the whole-run evaluation: evaluate_run(result, recording) runs as one of the
// writers' tasks (it fills result.evaluation, which only report.html and summary.json show, both
// written after it). For a result of run_pipeline with RunOptions::evaluate = false (`wearmap run`
// and `wearmap compare` do this).
void write_run_outputs_evaluating(RunResult& result, const Recording& recording, const std::filesystem::path& out);
void write_run_report(const RunResult& result, const std::filesystem::path& out);  // report.html + PNGs
// The parts of write_run_report: the two map views (map_top.png, map_side.png) as independent
// tasks (none for an empty map), and report.html (it shows the evaluation and names the views).
std::vector<std::function<void()>> run_report_view_tasks(const RunResult& result, const std::filesystem::path& out);
void write_run_report_html(const RunResult& result, const std::filesystem::path& out);
// evaluate_run on at most `threads` threads (evaluate_run uses result.config.num_threads).
void evaluate_run_threads(RunResult& result, const Recording& recording, int threads);

// Atomic write of a point cloud: written beside the target under a temporary name, then renamed.
void write_cloud_atomic(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options = {});
void write_cloud_atomic(const std::filesystem::path& path, const ChunkedCloud& cloud, const WriteOptions& options = {});

}  // namespace wearmap
