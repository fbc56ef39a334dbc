// `wearmap register SOURCE TARGET`: one registration (NDT or an ICP baseline); prints
// T_target_source (maps source points into the target frame), iterations, convergence, score, time.
#include <nanoflann.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "wearmap/core/atomic_file.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/mapping/health.hpp"
#include "wearmap/preprocess/filters.hpp"
#include "wearmap/registration/registration.hpp"

namespace {

using namespace wearmap;

struct Options {
  std::string source, target, method = "ndt", init, init_file;
  double resolution_m = 1.0, voxel_m = 0.1, max_distance_m = 1.0;
  int neighbors = 7, threads = 1, max_iterations = 40;
  bool json = false;
};

Eigen::Isometry3d parse_init(const std::string& text) {
  std::istringstream in(text);
  double v[6];
  for (double& x : v)
    if (!(in >> x) || !std::isfinite(x))
      throw usage_error("--init", "expected \"x y z roll pitch yaw\" (metres, degrees), got \"" + text + "\"");
  std::string rest;
  if (in >> rest) throw usage_error("--init", "expected 6 numbers, got more: \"" + text + "\"");
  return pose_from_xyz_rpy_deg({v[0], v[1], v[2]}, {v[3], v[4], v[5]});
}

Eigen::Isometry3d read_init_file(const std::string& path) {
  std::istringstream in(read_file(path));
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i)
    if (!(in >> M(i / 4, i % 4)) || !std::isfinite(M(i / 4, i % 4)))
      throw Error(path, "expected a 4x4 matrix (16 numbers), failed at number " + std::to_string(i + 1));
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-6) throw Error(path, "last row must be 0 0 0 1");
  return orthonormalized(M);
}

// Fitness (share of source points with a target point within max_m) and RMSE of those distances.
struct PointsAdaptor {
  const std::vector<Eigen::Vector3d>* pts;
  size_t kdtree_get_point_count() const { return pts->size(); }
  double kdtree_get_pt(size_t i, size_t d) const { return (*pts)[i][d]; }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};
std::pair<double, double> fitness_rmse(const std::vector<Eigen::Vector3d>& target,
                                       const std::vector<Eigen::Vector3d>& source, const Eigen::Isometry3d& T,
                                       double max_m) {
  if (target.empty() || source.empty()) return {0.0, 0.0};
  PointsAdaptor a{&target};
  nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>, PointsAdaptor, 3, size_t>
      tree(3, a, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  size_t inliers = 0;
  double sum_sq = 0.0;
  for (const auto& p : source) {
    const Eigen::Vector3d q = T * p;
    size_t idx;
    double sq;
    nanoflann::KNNResultSet<double, size_t> rs(1);
    rs.init(&idx, &sq);
    tree.findNeighbors(rs, q.data(), nanoflann::SearchParams());
    if (rs.size() == 1 && sq <= max_m * max_m) ++inliers, sum_sq += sq;
  }
  return {double(inliers) / double(source.size()), inliers ? std::sqrt(sum_sq / double(inliers)) : 0.0};
}

int run(const Options& o) {
  RegistrationSettings s;
  s.method = method_from_string(o.method);
  if (o.neighbors != 1 && o.neighbors != 7 && o.neighbors != 27)
    throw usage_error("--neighbors", "must be 1, 7 or 27, got " + std::to_string(o.neighbors));
  if (!(o.resolution_m > 0)) throw usage_error("--resolution", "must be positive");
  if (!(o.voxel_m >= 0)) throw usage_error("--voxel", "must be >= 0 (0 = no downsampling)");
  if (o.threads < 1) throw usage_error("--threads", "must be >= 1");
  if (o.max_iterations < 1) throw usage_error("--max-iterations", "must be >= 1");
  if (!o.init.empty() && !o.init_file.empty()) throw usage_error("--init", "give either --init or --init-file");
  s.resolution_m = o.resolution_m;
  s.neighbors = o.neighbors;
  s.num_threads = o.threads;
  s.max_iterations = o.max_iterations;
  const Eigen::Isometry3d T_init = !o.init.empty()        ? parse_init(o.init)
                                   : !o.init_file.empty() ? read_init_file(o.init_file)
                                                          : Eigen::Isometry3d::Identity();
  PointCloud source = read_cloud(o.source), target = read_cloud(o.target);
  if (o.voxel_m > 0) {
    source = voxel_downsample(source, o.voxel_m, o.threads);
    target = voxel_downsample(target, o.voxel_m, o.threads);
  }
  // A pose has 6 degrees of freedom: fewer points cannot determine it (a 1-point cloud used to
  // "register" to identity with exit 0).
  constexpr size_t kMinPoints = 6;
  if (source.size() < kMinPoints)
    throw Error(o.source, std::to_string(source.size()) + " points (finite, after --voxel): registration needs at least 6");
  if (target.size() < kMinPoints)
    throw Error(o.target, std::to_string(target.size()) + " points (finite, after --voxel): registration needs at least 6");
  double target_ms = 0.0;
  const RegistrationResult r = align(target.xyz, source.xyz, T_init, s, &target_ms);
  const auto [fitness, rmse] = fitness_rmse(target.xyz, source.xyz, r.T_target_source, o.max_distance_m);
  if (!r.converged)
    std::cerr << "wearmap: warning: " << o.source << ": registration did not converge in " << r.iterations
              << " iterations\n";
  // Same judgement as `wearmap run`'s degenerate flag (mapping/health.hpp).
  const double conditioning = translation_conditioning(r);
  if (conditioning < kDegenerateConditioning)
    std::cerr << "wearmap: warning: " << o.source << ": degenerate geometry: a direction of translation is barely "
              << "constrained (translation conditioning " << conditioning << " < " << kDegenerateConditioning << ")\n";
  const Eigen::Matrix4d M = r.T_target_source.matrix();
  if (o.json) {
    nlohmann::json j;
    j["T_target_source"] = nlohmann::json::array();
    for (int i = 0; i < 4; ++i) j["T_target_source"].push_back({M(i, 0), M(i, 1), M(i, 2), M(i, 3)});
    j["method"] = to_string(s.method);
    j["iterations"] = r.iterations;
    j["converged"] = r.converged;
    j["score"] = r.score;
    j["score_per_point"] = r.score_per_point;
    j["time_ms"] = r.time_ms;
    j["target_ms"] = target_ms;
    j["fitness"] = fitness;
    j["rmse_m"] = rmse;
    j["source_points"] = source.size();
    j["target_points"] = target.size();
    j["min_eigenvalue"] = r.min_eigenvalue;
    j["condition_number"] = std::isfinite(r.condition_number) ? nlohmann::json(r.condition_number) : nlohmann::json();
    j["settings"] = {{"resolution_m", s.resolution_m}, {"voxel_m", o.voxel_m},     {"neighbors", s.neighbors},
                     {"threads", s.num_threads},       {"max_iterations", s.max_iterations}};
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "T_target_source:\n" << std::setprecision(9);
  for (int i = 0; i < 4; ++i)
    std::cout << "  " << M(i, 0) << " " << M(i, 1) << " " << M(i, 2) << " " << M(i, 3) << "\n";
  std::cout << std::setprecision(6) << "method: " << to_string(s.method) << " (resolution " << s.resolution_m
            << " m, neighbors " << s.neighbors << ", voxel " << o.voxel_m << " m, threads " << s.num_threads << ")\n"
            << "points: source " << source.size() << ", target " << target.size() << "\n"
            << "iterations: " << r.iterations << "\nconverged: " << (r.converged ? "true" : "false")
            << "\nscore: " << r.score << " (" << r.score_per_point << " per point)\n"
            << "fitness: " << fitness << " (within " << o.max_distance_m << " m), rmse: " << rmse << " m\n"
            << "time: " << r.time_ms << " ms (target build " << target_ms << " ms)\n";
  return 0;
}

wearmap::cli::Runner setup(CLI::App& sub) {
  auto o = std::make_shared<Options>();
  sub.add_option("SOURCE", o->source, "Source cloud (its points are mapped into the target frame)")->required();
  sub.add_option("TARGET", o->target, "Target cloud")->required();
  sub.add_option("--method", o->method, "ndt | icp | point-to-plane")->capture_default_str();
  sub.add_option("--resolution", o->resolution_m, "NDT voxel edge [m]")->capture_default_str();
  sub.add_option("--voxel", o->voxel_m, "Downsampling voxel for both clouds [m], 0 = none")->capture_default_str();
  sub.add_option("--neighbors", o->neighbors, "NDT voxels searched per point: 1, 7 or 27")->capture_default_str();
  sub.add_option("--init", o->init, "Initial T_target_source \"x y z roll pitch yaw\" [m, deg]");
  sub.add_option("--init-file", o->init_file, "Initial T_target_source as a 4x4 text matrix");
  sub.add_option("--threads", o->threads, "Threads")->capture_default_str();
  sub.add_option("--max-iterations", o->max_iterations, "Optimizer iterations")->capture_default_str();
  sub.add_option("--max-distance", o->max_distance_m, "Inlier distance for fitness / rmse [m]")->capture_default_str();
  sub.add_flag("--json", o->json, "Print one JSON object");
  return [o] { return run(*o); };
}

const bool registered =
    wearmap::cli::register_command({"register", "Register SOURCE to TARGET (NDT or ICP), print T_target_source", setup});

}  // namespace
