#include "wearmap/mapping/outputs.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <functional>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>
#include <thread>
#include <vector>

#include "wearmap/core/atomic_file.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/crs.hpp"
#include "wearmap/io/tum.hpp"

namespace fs = std::filesystem;

namespace wearmap {

CreatedDirGuard::~CreatedDirGuard() {
  if (!created_) return;
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

bool prepare_output_dir(const fs::path& out, bool force) {
  std::error_code ec;
  const bool existed = fs::exists(out, ec);
  if (existed) {
    if (!fs::is_directory(out, ec)) throw usage_error(out.string(), "--out exists and is not a directory");
    if (!fs::is_empty(out, ec) && !force)
      throw usage_error(out.string(), "--out exists and is not empty (use --force to write into it)");
  }
  fs::create_directories(out, ec);
  if (ec) throw Error(out.string(), "cannot create the output directory: " + ec.message());
  return !existed;
}

void write_cloud_atomic(const fs::path& path, const PointCloud& cloud, const WriteOptions& options) {
  write_cloud_atomic(path, ChunkedCloud::borrow(cloud), options);
}

void write_cloud_atomic(const fs::path& path, const ChunkedCloud& cloud, const WriteOptions& options) {
  const fs::path tmp = path.parent_path() / (".tmp-" + path.stem().string() + path.extension().string());
  try {
    write_cloud(tmp, cloud, options);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(path.string(), "cannot rename the written map into place");
  }
}

std::string frames_csv(const RunResult& r) {
  std::ostringstream o;
  o << "index,time,rmse_m,rmse_prev_m,inlier_rmse_m,fitness,iterations,converged,score,min_eigenvalue,"
       "condition_number,ms,read_ms,eval_ms,map_ms,points,flags\n";
  auto num = [&](double v, int prec) {
    if (std::isnan(v)) o << "";
    else o << std::setprecision(prec) << v;
  };
  for (const auto& f : r.frames) {
    o << f.index << ',' << std::fixed << std::setprecision(6) << f.t << std::defaultfloat << ',';
    num(f.rmse_m, 6); o << ',';
    num(f.rmse_prev_m, 6); o << ',';
    num(f.inlier_rmse_m, 6); o << ',';
    num(f.fitness, 5); o << ',';
    o << f.iterations << ',' << (f.converged ? 1 : 0) << ',';
    num(f.score, 6); o << ',';
    num(f.min_eigenvalue, 6); o << ',';
    num(f.condition_number, 6); o << ',';
    num(f.ms, 4); o << ',';
    num(f.read_ms, 4); o << ',';
    num(f.eval_ms, 4); o << ',';
    num(f.map_ms, 4); o << ',';
    o << f.points << ',' << f.flags << '\n';
  }
  return o.str();
}

namespace {
nlohmann::ordered_json ate_json(const AteResult& a) {
  return {{"pairs", a.pairs}, {"rmse_m", a.rmse_m}, {"mean_m", a.mean_m}, {"median_m", a.median_m},
          {"max_m", a.max_m}, {"rot_rmse_deg", a.rot_rmse_deg}};
}
}  // namespace

std::string summary_json(const RunResult& r) {
  using J = nlohmann::ordered_json;
  const RunStats& s = r.stats;
  J j;
  j["input"] = r.input;
  j["input_kind"] = r.input_kind;
  j["interrupted"] = r.interrupted;
  j["config"] = J::parse(to_json(r.config));
  j["sweeps"] = {{"read", s.sweeps}, {"registered", s.registered}, {"skipped", s.skipped},
                 {"flagged", s.flagged}, {"recovered", s.recovered}, {"fallback", s.fallback},
                 {"secondary_merged", s.secondary_sweeps - s.secondary_skipped},
                 {"secondary_dropped", s.secondary_skipped}};
  j["relative_accuracy"] = {{"avg_rmse_m", s.avg_rmse_m}, {"min_rmse_m", s.min_rmse_m},
                            {"avg_rmse_prev_m", s.avg_rmse_prev_m}, {"min_rmse_prev_m", s.min_rmse_prev_m},
                            {"avg_inlier_rmse_m", s.avg_inlier_rmse_m}, {"avg_fitness", s.avg_fitness}};
  const double n = s.registered ? double(s.registered) : 1.0;
  j["timing"] = {{"recording_s", s.recording_s}, {"wall_s", s.wall_s}, {"registration_s", s.registration_s},
                 {"registration_ms_per_sweep", 1000.0 * s.registration_s / n},
                 {"registration_cpu_s", s.registration_cpu_s},
                 {"read_s", s.read_s}, {"map_s", s.map_s}, {"eval_s", s.eval_s},
                 {"wall_ms_per_sweep", 1000.0 * s.wall_s / (s.sweeps ? s.sweeps : 1)},
                 {"realtime_factor", s.realtime_factor},
                 {"process_wall_s", s.process_wall_s}, {"process_cpu_s", s.process_cpu_s},
                 {"realtime_factor_process", s.recording_s / s.process_wall_s}};
  j["memory"] = {{"peak_rss_mb", s.peak_rss_mb}, {"ndt_voxels", s.ndt_voxels}, {"ndt_memory_mb", s.ndt_memory_mb},
                 {"output_map_memory_mb", s.output_map_memory_mb}, {"eval_memory_mb", s.eval_memory_mb},
                 {"map_spills", s.map_spills}, {"map_spilled_mb", s.map_spilled_mb}};
  j["map_points"] = s.map_points;
  const RunEvaluation& e = r.evaluation;
  if (e.has_groundtruth) {
    J rpe = J::array();
    for (const auto& p : e.rpe)
      rpe.push_back({{"delta_m", p.delta_m}, {"pairs", p.pairs}, {"trans_rmse_m", p.trans_rmse_m},
                     {"trans_percent", p.trans_percent}, {"rot_rmse_deg", p.rot_rmse_deg}});
    j["trajectory_accuracy"] = {{"ate_se3_aligned", ate_json(e.ate_aligned)}, {"ate_unaligned", ate_json(e.ate_raw)},
                                {"rpe", rpe}};
  }
  if (e.has_reference) {
    J checks = J::array();
    for (const auto& c : e.reference.checks)
      checks.push_back({{"name", c.name}, {"reference_m", c.reference_m}, {"measured_m", c.measured_m},
                        {"error_m", c.error_m}, {"ok", c.ok}, {"wall_rms_a_m", c.a.rms_m}, {"wall_rms_b_m", c.b.rms_m}});
    j["reference_accuracy"] = {{"rmse_m", e.reference.rmse_m}, {"max_abs_m", e.reference.max_abs_m},
                               {"ok", e.reference.ok_count}, {"via_groundtruth_alignment", e.reference_via_groundtruth},
                               {"checks", checks}};
  }
  J flagged = J::array();
  for (const auto& f : r.frames)
    if (!f.flags.empty()) flagged.push_back({{"index", f.index}, {"flags", f.flags}});
  j["flagged_sweeps"] = flagged;
  j["warnings"] = r.warnings;
  return j.dump(2) + "\n";
}

namespace {

// Runs each task once on at most `threads` threads (the caller's among them), taken in list order
// as threads come free; when all have ended, rethrows the error of the first failed task.
void run_tasks(const std::vector<std::function<void()>>& tasks, int threads) {
  std::vector<std::exception_ptr> errors(tasks.size());
  std::atomic<size_t> next{0};
  const auto work = [&] {
    for (size_t i; (i = next.fetch_add(1)) < tasks.size();) {
      try {
        tasks[i]();
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const size_t n = std::clamp<size_t>(static_cast<size_t>(std::max(threads, 1)), 1, std::max<size_t>(tasks.size(), 1));
  std::vector<std::thread> helpers;
  for (size_t j = 1; j < n; ++j) helpers.emplace_back(work);
  work();
  for (auto& h : helpers) h.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

// The files only read the result (evaluate, when set, fills result.evaluation: only report.html
// and summary.json show it, and they are written after all tasks). The tasks run on num_threads
// threads, the longest first as far as known (65 s walk, thread CPU: top view 0.17 s, side view
// 0.12 s, evaluation 0.12 s, map.las 0.11 s, map.ply 0.06 s, the text files < 0.01 s).
// finish (when set) runs after the tasks, before report.html and summary.json.
void write_outputs(const RunResult& r, const fs::path& out, const std::function<void()>& evaluate,
                   const std::function<void()>& finish = {}) {
  std::vector<std::function<void()>> maps;
  std::stringstream ss(r.config.map_formats);
  std::string fmt;
  WriteOptions wo;
  if (!r.config.crs.empty()) {
    const Crs crs = resolve_crs(r.config.crs);
    wo.crs_wkt = crs.wkt;
    wo.crs_label = crs.label();
  }
  while (std::getline(ss, fmt, ','))
    maps.push_back([&r, wo, path = out / ("map." + fmt)] {
      write_cloud_atomic(path, r.map, wo);
    });
  std::vector<std::function<void()>> tasks = run_report_view_tasks(r, out);
  if (evaluate) tasks.push_back(evaluate);
  tasks.insert(tasks.end(), maps.begin(), maps.end());
  tasks.push_back([&r, &out] {
    write_tum(out / "trajectory.tum", r.trajectory);
    write_file_atomic(out / "frames.csv", frames_csv(r));
  });
  run_tasks(tasks, r.config.num_threads);
  if (finish) finish();
  write_run_report_html(r, out);
  write_file_atomic(out / "summary.json", summary_json(r));  // last: its presence marks a complete run
}

}  // namespace

void write_run_outputs(const RunResult& r, const fs::path& out) { write_outputs(r, out, {}); }

void write_run_outputs_evaluating(RunResult& r, const Recording& rec, const fs::path& out) {
  // One task among the writers: its own threads would oversubscribe the num_threads.
  // The peak memory again once the evaluation (beside the writers, after run_pipeline read it) is done.
  write_outputs(
      r, out, [&r, &rec] { evaluate_run_threads(r, rec, 1); },
      [&r] {
        r.stats.peak_rss_mb = std::max(r.stats.peak_rss_mb, process_peak_rss_mb());
        const ProcessTimes p = process_times();  // all but report.html and summary.json (~1 ms)
        r.stats.process_wall_s = p.wall_s;
        r.stats.process_cpu_s = p.cpu_s;
      });
}

}  // namespace wearmap
