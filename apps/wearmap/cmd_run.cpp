// `wearmap run INPUT --out DIR`: georeference a recording (dataset, PCD folder, pcap, bag) into one
// map + trajectory + report. Exit codes: 0 done, 1 runtime error, 2 usage error, 130 interrupted
// (SIGINT: the run stops after the current sweep and writes the consistent partial outputs).
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <map>

#include "command.hpp"
#include "run_cli.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/mapping/outputs.hpp"
#include "wearmap/mapping/pipeline.hpp"

namespace wearmap::cli {

std::atomic<bool> g_stop{false};

void add_run_options(CLI::App& sub, RunCliOptions& o, bool with_mode) {
  sub.add_option("input", o.input, "dataset folder, PCD folder, .pcap or .bag")->required();
  sub.add_option("--out", o.out, "output folder (must be empty or new)")->required();
  sub.add_option("--config", o.config, "run.yaml with settings (see data/run.yaml)");
  sub.add_flag("--force", o.force, "write into a non-empty --out");
  sub.add_option("--rig", o.rig, "rig.yaml overriding the recording's");
  sub.add_option("--imu-file", o.imu_file, "imu.csv for a pcap");
  sub.add_option("--lidar-topic", o.lidar_topic,
                 "bag: lidar topic(s), a comma list in rig order (default: the rig's `topic:`, by lidar name, or the only one)");
  sub.add_option("--imu-topic", o.imu_topic, "bag: Imu topic (default: the only one)");
  sub.add_option("--port", o.port, "pcap: UDP data port of the first lidar (the others: rig `port:`)")
      ->check(CLI::Range(1, 65535))->capture_default_str();
  sub.add_option("--return", o.returns, "pcap dual-return data: strongest | last | dual")->capture_default_str();
  auto setting = [&](const std::string& flag, const std::string& key, const std::string& help) {
    sub.add_option_function<std::string>(flag, [&o, key](const std::string& v) { o.settings[key] = v; }, help);
  };
  if (with_mode) {
    setting("--mode", "mode", "scan-to-map (default) | scan-to-scan");
    setting("--imu", "imu", "auto | on | off");
  }
  setting("--registration", "registration", "ndt (default) | icp | point-to-plane");
  setting("--imu-mode", "imu_mode", "prealign | prior | both");
  setting("--deskew", "deskew", "auto | on | off");
  setting("--deskew-iterations", "deskew_iterations", "re-deskew + re-register passes");
  setting("--local-map-radius", "local_map_radius_m", "bounded NDT map radius (m), 0 = unbounded");
  setting("--map-voxel", "map_voxel_m", "output map voxel (m), default 0.02");
  setting("--map-formats", "map_formats", "comma list of las, ply, pcd");
  setting("--reg-voxel", "reg_voxel_m", "registration downsampling voxel (m)");
  setting("--resolution", "ndt_resolution_m", "NDT voxel (m)");
  setting("--max-sweeps", "max_sweeps", "stop after this many sweeps (0 = all)");
  setting("--threads", "num_threads", "worker threads");
  setting("--evaluate", "evaluate", "true | false: per-sweep RMSE evaluation");
  sub.add_option("--set", o.set, "any setting of run.yaml: --set key=value (repeatable)");
}

RunConfig resolve_config(const RunCliOptions& o) {
  RunConfig c = o.config.empty() ? RunConfig{} : load_run_config(o.config);
  for (const auto& [k, v] : o.settings) apply_setting(c, k, v);
  for (const auto& kv : o.set) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) throw usage_error("--set", "expected key=value, got '" + kv + "'");
    apply_setting(c, kv.substr(0, eq), kv.substr(eq + 1));
  }
  validate(c);
  return c;
}

RecordingOptions recording_options(const RunCliOptions& o, int num_threads) {
  RecordingOptions r;
  r.num_threads = num_threads;
  if (!o.rig.empty()) r.rig_path = o.rig;
  if (!o.imu_file.empty()) r.imu_path = o.imu_file;
  r.lidar_topic = o.lidar_topic;
  r.imu_topic = o.imu_topic;
  r.pcap_port = o.port;
  r.return_mode = o.returns;
  return r;
}

// The first SIGINT asks the run to stop after the current sweep (and write what it has); the handler
// then restores the default action, so a second Ctrl-C ends the process at once.
void install_sigint() {
  g_stop = false;
  std::signal(SIGINT, [](int) {
    g_stop = true;
    std::signal(SIGINT, SIG_DFL);
  });
}

RunOptions progress_options(const std::string& what) {
  RunOptions ro;
  ro.stop = &g_stop;
  if (stderr_is_tty())
    ro.progress = [what](size_t done, size_t total) {
      if (total) std::fprintf(stderr, "\r%s: sweep %zu / %zu (%3.0f%%)", what.c_str(), done, total, 100.0 * done / total);
      else std::fprintf(stderr, "\r%s: sweep %zu", what.c_str(), done);
      if (total && done == total) std::fprintf(stderr, "\n");
    };
  return ro;
}

}  // namespace wearmap::cli

namespace {
using namespace wearmap;

cli::Runner setup(CLI::App& sub) {
  auto o = std::make_shared<cli::RunCliOptions>();
  cli::add_run_options(sub, *o, true);
  return [o] {
    const RunConfig config = cli::resolve_config(*o);
    if (!std::filesystem::exists(o->input)) throw wearmap::Error(o->input, "input does not exist");
    wearmap::CreatedDirGuard out_dir(o->out, wearmap::prepare_output_dir(o->out, o->force));
    Recording rec = open_recording(o->input, cli::recording_options(*o, config.num_threads));
    cli::install_sigint();
    // The whole-run evaluation (ATE / RPE, the reference check) runs beside the map writers
    // (write_run_outputs_evaluating), not at the end of run_pipeline.
    RunOptions options = cli::progress_options("wearmap run");
    options.evaluate = false;
    options.spill_dir = o->out;  // a map past map_memory_mb is spilled beside its outputs
    RunResult r;
    try {
      r = run_pipeline(rec, config, options);
    } catch (const wearmap::Error&) {
      if (!cli::g_stop) throw;
      // Interrupted before the first sweep was done: there is nothing consistent to write.
      if (cli::stderr_is_tty()) std::fprintf(stderr, "\n");
      std::fprintf(stderr, "wearmap: interrupted before the first sweep: nothing written to %s\n", o->out.c_str());
      return 130;
    }
    if (cli::stderr_is_tty()) std::fprintf(stderr, "\n");
    // A walk where no sweep could be registered has no map: an error, not an empty "successful" run.
    if (r.stats.registered == 0 && !r.interrupted)
      throw wearmap::Error(o->input, "no sweep could be registered (" + std::to_string(r.stats.sweeps) + " sweeps, " +
                                         std::to_string(r.stats.skipped) + " skipped: too few points)");
    // Counted skips and fallbacks are warnings on stderr (all of them are also in summary.json).
    std::vector<std::string> warnings = rec.warnings;
    if (!rec.imu.empty() && r.config.imu != "off") {  // IMU data that does not cover the walk
      size_t outside = 0;
      for (const auto& f : r.frames) outside += (f.t < rec.imu.front().t || f.t > rec.imu.back().t) ? 1 : 0;
      if (outside)
        warnings.push_back(std::to_string(outside) + " of " + std::to_string(r.frames.size()) +
                           " sweeps lie outside the IMU time span [" + std::to_string(rec.imu.front().t) + ", " +
                           std::to_string(rec.imu.back().t) + "] s: no IMU orientation for them");
    }
    warnings.insert(warnings.end(), r.warnings.begin(), r.warnings.end());
    for (size_t i = 0; i < warnings.size() && i < 20; ++i) std::fprintf(stderr, "wearmap: warning: %s\n", warnings[i].c_str());
    if (warnings.size() > 20) std::fprintf(stderr, "wearmap: warning: %zu more warnings in summary.json\n", warnings.size() - 20);
    write_run_outputs_evaluating(r, rec, o->out);
    out_dir.keep();
    const RunStats& s = r.stats;
    std::printf("%zu sweeps (%zu flagged, %zu skipped) in %.2f s (%.1fx real time), avg RMSE %.4f m, map %zu points\n",
                s.sweeps, s.flagged, s.skipped, s.wall_s, s.realtime_factor, s.avg_rmse_m, s.map_points);
    if (std::isfinite(s.process_wall_s))  // start-up, reading, the loop, the evaluation and every output
      std::printf("end to end %.2f s (%.1fx real time), %.2f s CPU\n", s.process_wall_s,
                  s.recording_s / s.process_wall_s, s.process_cpu_s);
    if (r.evaluation.has_groundtruth)
      std::printf("ATE %.4f m (SE(3)-aligned), %.4f m (unaligned)\n", r.evaluation.ate_aligned.rmse_m,
                  r.evaluation.ate_raw.rmse_m);
    if (r.evaluation.has_reference)
      std::printf("reference distances RMSE %.4f m (%zu checks)\n", r.evaluation.reference.rmse_m,
                  r.evaluation.reference.ok_count);
    std::printf("outputs in %s\n", o->out.c_str());
    if (r.interrupted) {
      std::fprintf(stderr, "wearmap: interrupted after %zu sweeps: wrote their partial outputs (%zu poses) to %s\n",
                   s.sweeps, r.trajectory.size(), o->out.c_str());
      return 130;
    }
    return 0;
  };
}
const bool registered = cli::register_command({"run", "Georeference a recording: map + trajectory + report", setup});
}  // namespace
