// `wearmap eval`: judge a trajectory against ground truth (ATE, RPE) or a map against reference
// distances (plane-to-plane, the paper's Table 5). Works on any tool's TUM / LAS / PLY / PCD output.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/eval/reference_check.hpp"
#include "wearmap/eval/trajectory_metrics.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/dataset.hpp"
#include "wearmap/io/tum.hpp"

namespace {

using nlohmann::json;

struct Options {
  std::string trajectory, groundtruth, map, reference;
  bool align = true;
  std::vector<double> rpe_deltas{1.0, 5.0, 10.0};
  bool json = false;
};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

// A plain text table: columns padded to their widest cell, right-aligned except a name column.
void print_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                 bool name_column = false) {
  std::vector<size_t> w(header.size());
  for (size_t c = 0; c < header.size(); ++c) w[c] = header[c].size();
  for (const auto& r : rows)
    for (size_t c = 0; c < r.size() && c < w.size(); ++c) w[c] = std::max(w[c], r[c].size());
  auto line = [&](const std::vector<std::string>& cells) {
    std::string s;
    for (size_t c = 0; c < w.size(); ++c) {
      const std::string& v = c < cells.size() ? cells[c] : std::string();
      const std::string pad(w[c] - v.size(), ' ');
      s += (c == 0 ? "" : "  ") + (c == 0 && name_column ? v + pad : pad + v);
    }
    std::cout << "  " << s << "\n";
  };
  line(header);
  std::string rule;
  for (size_t c = 0; c < w.size(); ++c) rule += std::string(w[c], '-') + (c + 1 < w.size() ? "  " : "");
  std::cout << "  " << rule << "\n";
  for (const auto& r : rows) line(r);
}

int eval_trajectory(const Options& o) {
  const wearmap::Trajectory est = wearmap::read_tum(o.trajectory);
  const wearmap::Trajectory gt = wearmap::read_tum(o.groundtruth);
  const wearmap::AteResult ate = wearmap::compute_ate(est, gt, o.align);
  const std::vector<wearmap::RpeResult> rpe = wearmap::compute_rpe(est, gt, o.rpe_deltas);
  if (o.json) {
    json j;
    j["estimate"] = o.trajectory;
    j["groundtruth"] = o.groundtruth;
    j["estimate_poses"] = est.size();
    j["groundtruth_poses"] = gt.size();
    const Eigen::Matrix4d M = ate.T_gt_est.matrix();
    std::vector<std::vector<double>> T(4, std::vector<double>(4));
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) T[r][c] = M(r, c);
    j["ate"] = {{"aligned_se3", o.align}, {"pairs", ate.pairs},   {"rmse_m", ate.rmse_m},
                {"mean_m", ate.mean_m},    {"median_m", ate.median_m}, {"max_m", ate.max_m},
                {"rot_rmse_deg", ate.rot_rmse_deg}, {"T_gt_est", T}};
    j["rpe"] = json::array();
    for (const auto& r : rpe)
      j["rpe"].push_back({{"delta_m", r.delta_m}, {"pairs", r.pairs}, {"trans_rmse_m", r.trans_rmse_m},
                          {"trans_percent", r.trans_percent}, {"rot_rmse_deg", r.rot_rmse_deg},
                          {"rot_deg_per_m", r.rot_deg_per_m}});
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "estimate:     " << o.trajectory << " (" << est.size() << " poses)\n"
            << "ground truth: " << o.groundtruth << " (" << gt.size() << " poses)\n\n";
  std::cout << "ATE (" << (o.align ? "after SE(3) alignment" : "no alignment") << ", " << ate.pairs
            << " matched poses)\n";
  print_table({"rmse [m]", "mean [m]", "median [m]", "max [m]", "rot rmse [deg]"},
              {{fmt("%.4f", ate.rmse_m), fmt("%.4f", ate.mean_m), fmt("%.4f", ate.median_m), fmt("%.4f", ate.max_m),
                fmt("%.3f", ate.rot_rmse_deg)}});
  if (o.align) {
    const Eigen::Vector3d t = ate.T_gt_est.translation();
    std::cout << "  alignment T_gt_est: t = (" << fmt("%.4f", t.x()) << ", " << fmt("%.4f", t.y()) << ", "
              << fmt("%.4f", t.z()) << ") m, rotation "
              << fmt("%.3f", Eigen::AngleAxisd(ate.T_gt_est.linear()).angle() * 180.0 / M_PI) << " deg\n";
  }
  std::cout << "\nRPE (KITTI-style, over travelled distance)\n";
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : rpe)
    rows.push_back({fmt("%g", r.delta_m), std::to_string(r.pairs), fmt("%.4f", r.trans_rmse_m),
                    fmt("%.3f", r.trans_percent), fmt("%.3f", r.rot_rmse_deg), fmt("%.4f", r.rot_deg_per_m)});
  print_table({"delta [m]", "pairs", "trans rmse [m]", "trans [%]", "rot rmse [deg]", "rot [deg/m]"}, rows);
  for (const auto& r : rpe)
    if (r.pairs == 0) std::cout << "  note: no pose pair " << fmt("%g", r.delta_m) << " m apart (path too short)\n";
  return 0;
}

json plane_json(const wearmap::PlaneFit& p) {
  return {{"points", p.points}, {"ok", p.ok}, {"rms_m", p.rms_m},
          {"normal", {p.normal.x(), p.normal.y(), p.normal.z()}},
          {"centroid", {p.centroid.x(), p.centroid.y(), p.centroid.z()}}};
}

int eval_map(const Options& o) {
  const wearmap::PointCloud map = wearmap::read_cloud(o.map);
  const std::vector<wearmap::ReferenceDistance> refs = wearmap::read_reference(o.reference);
  const wearmap::ReferenceSummary s = wearmap::check_reference(map, refs);
  if (o.json) {
    json j;
    j["map"] = o.map;
    j["reference"] = o.reference;
    j["map_points"] = map.size();
    j["checks"] = json::array();
    for (const auto& c : s.checks)
      j["checks"].push_back({{"name", c.name}, {"reference_m", c.reference_m}, {"measured_m", c.measured_m},
                             {"error_m", c.error_m}, {"angle_deg", c.angle_deg}, {"ok", c.ok},
                             {"warning", c.warning}, {"a", plane_json(c.a)}, {"b", plane_json(c.b)}});
    j["summary"] = {{"ok_count", s.ok_count}, {"count", s.checks.size()}, {"rmse_m", s.rmse_m},
                    {"max_abs_m", s.max_abs_m}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "map:       " << o.map << " (" << map.size() << " points)\n"
            << "reference: " << o.reference << " (" << refs.size() << " distances)\n\n";
  std::vector<std::vector<std::string>> rows;
  for (const auto& c : s.checks)
    rows.push_back({c.name, fmt("%.4f", c.reference_m), c.ok ? fmt("%.4f", c.measured_m) : "-",
                    c.ok ? fmt("%+.4f", c.error_m) : "-", std::to_string(c.a.points) + "/" + std::to_string(c.b.points),
                    fmt("%.4f", c.a.rms_m) + "/" + fmt("%.4f", c.b.rms_m), c.ok ? fmt("%.2f", c.angle_deg) : "-",
                    c.ok ? "ok" : c.warning});
  print_table({"name", "reference [m]", "measured [m]", "error [m]", "points", "plane rms [m]", "angle [deg]", "status"},
              rows, true);
  std::cout << "\n" << s.ok_count << " of " << s.checks.size() << " distances measured; error RMSE "
            << fmt("%.4f", s.rmse_m) << " m, max |error| " << fmt("%.4f", s.max_abs_m) << " m\n";
  return 0;
}

wearmap::cli::Runner setup(CLI::App& sub) {
  auto o = std::make_shared<Options>();
  sub.add_option("--trajectory", o->trajectory, "Estimated trajectory (TUM: t tx ty tz qx qy qz qw)");
  sub.add_option("--groundtruth", o->groundtruth, "Ground-truth trajectory (TUM)");
  sub.add_flag("--align,!--no-align", o->align, "SE(3) Umeyama alignment (no scale) before the ATE (default: on)");
  sub.add_option("--rpe-deltas", o->rpe_deltas, "RPE travelled distances in metres, e.g. 1,5,10")->delimiter(',');
  sub.add_option("--map", o->map, "Map point cloud in the world frame (.las/.ply/.pcd/...)");
  sub.add_option("--reference", o->reference, "reference.yaml with the reference distances");
  sub.add_flag("--json", o->json, "Print JSON instead of tables");
  sub.footer(
      "Modes:\n  wearmap eval --trajectory EST.tum --groundtruth GT.tum [--align|--no-align] [--rpe-deltas 1,5,10]\n"
      "  wearmap eval --map MAP.las --reference reference.yaml");
  return [o] {
    const bool traj = !o->trajectory.empty() || !o->groundtruth.empty();
    const bool map = !o->map.empty() || !o->reference.empty();
    if (traj == map)
      throw wearmap::usage_error("eval", "give either --trajectory and --groundtruth, or --map and --reference");
    if (traj) {
      if (o->trajectory.empty() || o->groundtruth.empty())
        throw wearmap::usage_error("eval", "--trajectory and --groundtruth go together");
      return eval_trajectory(*o);
    }
    if (o->map.empty() || o->reference.empty()) throw wearmap::usage_error("eval", "--map and --reference go together");
    return eval_map(*o);
  };
}

const bool registered = wearmap::cli::register_command({"eval", "Evaluate a trajectory (ATE/RPE) or a map (reference distances)", setup});

}  // namespace
