// report.html of one run: settings, summary, per-sweep RMSE graph, map views, accuracy, health.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <future>
#include <nlohmann/json.hpp>
#include <vector>

#include "wearmap/mapping/outputs.hpp"
#include "wearmap/report/html.hpp"
#include "wearmap/report/render.hpp"

namespace fs = std::filesystem;

namespace wearmap {
namespace {

constexpr double kFloorPlanCutAboveTrajectoryM = 1.0;

// Floor-plan cut (like the paper's figures): indoors a plain top view shows only the ceiling.
double floor_plan_cut_z(const RunResult& r) {
  double z_traj = 0.0;
  for (const auto& p : r.trajectory.poses()) z_traj += p.T.translation().z();
  if (!r.trajectory.empty()) z_traj /= double(r.trajectory.size());
  return z_traj + kFloorPlanCutAboveTrajectoryM;
}

}  // namespace

std::vector<std::function<void()>> run_report_view_tasks(const RunResult& r, const fs::path& out) {
  if (r.map.empty()) return {};
  const double z_cut = floor_plan_cut_z(r);
  auto top = [&r, out, z_cut] {
    RenderOptions o;
    o.view = View::Top;
    o.trajectory = &r.trajectory;
    // The cut is drawn in place (no copy of the points below it); nothing below: the whole map.
    if (r.map.bounds().min().z() <= z_cut) o.max_z = z_cut;
    render_png(out / "map_top.png", r.map, o);
  };
  auto side = [&r, out] {
    RenderOptions o;
    o.view = View::Side;
    render_png(out / "map_side.png", r.map, o);
  };
  return {top, side};
}

void write_run_report(const RunResult& r, const fs::path& out) {
  // The two views are independent: the top view renders on its own thread when num_threads >= 2.
  std::vector<std::function<void()>> views = run_report_view_tasks(r, out);
  if (!views.empty()) {
    std::future<void> top = std::async(r.config.num_threads >= 2 ? std::launch::async : std::launch::deferred, views[0]);
    views[1]();
    top.get();
  }
  write_run_report_html(r, out);
}

void write_run_report_html(const RunResult& r, const fs::path& out) {
  const RunStats& s = r.stats;
  HtmlReport h("wearmap run: " + r.input);  // the title is the page's only h1
  h.paragraph("Input: " + r.input + " (" + r.input_kind + "). Mode " + r.config.mode + ", registration " +
              r.config.registration + ", IMU " + r.config.imu + " (" + r.config.imu_mode + "), deskew " +
              r.config.deskew + ".");
  if (r.interrupted)
    h.paragraph("INTERRUPTED: the run was stopped early; the outputs cover the sweeps registered so far.");
  h.heading("Summary");
  const double n = s.registered ? double(s.registered) : 1.0;
  h.table({"measure", "value"},
          {{"sweeps read / registered / skipped", std::to_string(s.sweeps) + " / " + std::to_string(s.registered) +
                                                      " / " + std::to_string(s.skipped)},
           {"flagged / recovered / fallback", std::to_string(s.flagged) + " / " + std::to_string(s.recovered) + " / " +
                                                  std::to_string(s.fallback)},
           {"average RMSE (m)", format_fixed(s.avg_rmse_m)},
           {"min RMSE (m)", format_fixed(s.min_rmse_m)},
           {"average RMSE vs previous sweep (m)", format_fixed(s.avg_rmse_prev_m)},
           {"average inlier RMSE (m) / fitness", format_fixed(s.avg_inlier_rmse_m) + " / " + format_fixed(s.avg_fitness, 3)},
           {"recording (s) / wall (s)", format_fixed(s.recording_s, 2) + " / " + format_fixed(s.wall_s, 2)},
           {"registration per sweep (ms)", format_fixed(1000.0 * s.registration_s / n, 2)},
           {"evaluation total (s)", format_fixed(s.eval_s, 2)},
           {"realtime factor", format_fixed(s.realtime_factor, 1)},
           {"peak memory (MB)", format_fixed(s.peak_rss_mb, 1)},
           {"map points", std::to_string(s.map_points)},
           {"output map in memory (MiB) / spilled to disk", format_fixed(s.output_map_memory_mb, 1) + " / " +
                                                               (s.map_spills ? std::to_string(s.map_spills) + " times, " +
                                                                                   format_fixed(s.map_spilled_mb, 0) + " MiB"
                                                                             : std::string("no"))},
           {"other-LiDAR sweeps merged / dropped", std::to_string(s.secondary_sweeps - s.secondary_skipped) + " / " +
                                                        std::to_string(s.secondary_skipped)}});
  ChartSeries rmse{"RMSE to the " + std::string(r.config.mode == "scan-to-map" ? "map" : "previous sweep"), {}, {}};
  ChartSeries prev{"RMSE to the previous sweep", {}, {}};
  for (const auto& f : r.frames) {
    if (!std::isnan(f.rmse_m)) rmse.x.push_back(double(f.index)), rmse.y.push_back(f.rmse_m);
    if (!std::isnan(f.rmse_prev_m)) prev.x.push_back(double(f.index)), prev.y.push_back(f.rmse_prev_m);
  }
  h.heading("Per-sweep RMSE");
  h.line_chart("RMSE per sweep", "sweep", "RMSE (m)", {rmse, prev});

  if (!r.map.empty()) {
    const double z_cut = floor_plan_cut_z(r);
    h.heading("Map");
    h.image("map_top.png", "Top view (height colours) with the trajectory: floor-plan cut, only points up to " +
                               format_fixed(kFloorPlanCutAboveTrajectoryM, 1) + " m above the mean trajectory height (z <= " +
                               format_fixed(z_cut, 2) + " m), so walls show instead of the ceiling");
    h.image("map_side.png", "Side view");
  }
  const RunEvaluation& e = r.evaluation;
  if (e.has_reference) {
    h.heading("Reference distances (absolute accuracy)");
    if (e.reference_via_groundtruth)
      h.paragraph("No rig.initial_pose: the map was placed in the reference frame with the SE(3) trajectory alignment.");
    std::vector<std::vector<std::string>> rows;
    for (const auto& c : e.reference.checks)
      rows.push_back({c.name, format_fixed(c.reference_m), c.ok ? format_fixed(c.measured_m) : "-", c.ok ? format_fixed(c.error_m) : "-",
                      format_fixed(c.a.rms_m) + " / " + format_fixed(c.b.rms_m)});
    rows.push_back({"RMSE", "", "", format_fixed(e.reference.rmse_m), ""});
    h.table({"distance", "reference (m)", "measured (m)", "error (m)", "wall thickness rms (m)"}, rows);
  }
  if (e.has_groundtruth) {
    h.heading("Trajectory accuracy");
    h.table({"measure", "RMSE (m)", "max (m)", "rotation RMSE (deg)"},
            {{"ATE (SE(3)-aligned)", format_fixed(e.ate_aligned.rmse_m), format_fixed(e.ate_aligned.max_m), format_fixed(e.ate_aligned.rot_rmse_deg, 3)},
             {"ATE (unaligned)", format_fixed(e.ate_raw.rmse_m), format_fixed(e.ate_raw.max_m), format_fixed(e.ate_raw.rot_rmse_deg, 3)}});
    std::vector<std::vector<std::string>> rows;
    for (const auto& p : e.rpe)
      rows.push_back({format_fixed(p.delta_m, 1), std::to_string(p.pairs), format_fixed(p.trans_rmse_m), format_fixed(p.trans_percent, 3),
                      format_fixed(p.rot_rmse_deg, 3)});
    h.table({"RPE over (m)", "pairs", "translation RMSE (m)", "translation (%)", "rotation RMSE (deg)"}, rows);
  }
  h.heading("Flagged sweeps");
  std::vector<std::vector<std::string>> flagged;
  for (const auto& f : r.frames)
    if (!f.flags.empty())
      flagged.push_back({std::to_string(f.index), format_fixed(f.t, 3), f.flags, format_fixed(f.rmse_m), std::to_string(f.iterations)});
  if (flagged.empty()) h.paragraph("None.");
  else h.table({"sweep", "time (s)", "flags", "RMSE (m)", "iterations"}, flagged);
  for (const auto& w : r.warnings) h.paragraph("Warning: " + w);
  h.heading("Settings");
  const nlohmann::ordered_json cfg = nlohmann::ordered_json::parse(to_json(r.config));
  std::vector<std::vector<std::string>> rows;
  for (const auto& [k, v] : cfg.items()) rows.push_back({k, v.dump()});
  h.table({"setting", "value"}, rows);
  h.write(out / "report.html");
}

}  // namespace wearmap
