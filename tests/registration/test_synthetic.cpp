// Accuracy on synthetic scenes with exact ground truth: every method x neighbour mode x thread
// count, forward and inverse, from random initial errors of 0.25..0.5 m and 5..10 deg.
// Tolerance: 5 mm and 0.05 deg, except two measured, stated exceptions (see tolerance()).
#include <gtest/gtest.h>

#include "scenes.hpp"
#include "wearmap/core/pose.hpp"
#include "wearmap/registration/registration.hpp"

namespace wearmap {
namespace {

constexpr double kTolM = 0.005, kTolDeg = 0.05;

struct Case {
  const char* scene;
  RegistrationMethod method;
  int neighbors;
  int threads;
  bool inverse;
};

std::string name_of(const testing::TestParamInfo<Case>& info) {
  const Case& c = info.param;
  std::string m = to_string(c.method);
  for (auto& ch : m)
    if (ch == '-') ch = '_';
  return std::string(c.scene) + "_" + m + (c.method == RegistrationMethod::Ndt ? "_n" + std::to_string(c.neighbors) : "") +
         "_t" + std::to_string(c.threads) + (c.inverse ? "_inverse" : "_forward");
}

// Target and source of one scene with T_target_source = T_true. "room" and "corridor": two
// independent samplings; "vlp16": a dense room map as target and a 16-ring sweep as source
// (scan-to-map), the sweep taken at T_nominal * T_delta while the guess is T_nominal.
struct Problem {
  std::vector<Eigen::Vector3d> target, source;
  Eigen::Isometry3d T_true, T_init;
};

Problem make_problem(const std::string& scene, const Eigen::Isometry3d& T_delta, uint32_t seed) {
  Problem p;
  if (scene == "vlp16") {
    const test::Scene s = test::room_scene();
    Eigen::Isometry3d T_nominal = Eigen::Isometry3d::Identity();
    T_nominal.translation() = Eigen::Vector3d(-1.5, -0.8, 0.2);
    p.target = test::sample_scene(s, 150.0, 0.002, seed);  // ~8 cm spacing, like a voxel map
    p.T_true = T_nominal * T_delta;
    p.source = test::vlp16_sweep(s, p.T_true, 900, 0.002, seed + 1);
    p.T_init = T_nominal;
  } else {
    const test::Scene s = scene == "room" ? test::room_scene() : test::corridor_scene();
    p.target = test::sample_scene(s, 40.0, 0.002, seed);
    p.T_true = T_delta;
    p.source = test::transform(T_delta.inverse(), test::sample_scene(s, 40.0, 0.002, seed + 1));
    p.T_init = Eigen::Isometry3d::Identity();
  }
  return p;
}

// Exceptions, measured (up to 3 trials each), with 1.5 cm and 0.15 deg instead: NDT with only the
// own voxel (DIRECT1, discontinuous at voxel faces) ends up to 3 mm / 0.075 deg off; point-to-point
// ICP, whose nearest neighbours on a sparse sampling (16 cm spacing) are biased and which slides
// slowly along planes, up to 9 mm / 0.11 deg.
std::pair<double, double> tolerance(const Case& c) {
  if ((c.method == RegistrationMethod::Ndt && c.neighbors == 1) || c.method == RegistrationMethod::Icp)
    return {0.015, 0.15};
  return {kTolM, kTolDeg};
}

class Synthetic : public testing::TestWithParam<Case> {};

TEST_P(Synthetic, WithinFiveMillimetresAndFiveHundredthsOfADegree) {
  const Case& c = GetParam();
  RegistrationSettings s;
  s.method = c.method;
  s.neighbors = c.neighbors;
  s.num_threads = c.threads;
  s.resolution_m = 0.5;
  s.coarse_resolutions_m = {1.5};
  s.max_correspondence_m = 1.5;
  s.max_iterations = 60;
  // Point-to-point ICP converges linearly: 1 mm steps are not the end yet, and on the sparse sweep
  // it needed more than 100 iterations to meet the 1e-5 m step (measured in a clean CI build).
  if (c.method == RegistrationMethod::Icp) {
    s.translation_eps_m = 1e-5, s.rotation_eps_rad = 1e-6, s.max_iterations = 400;
  }
  const auto [tol_m, tol_deg] = tolerance(c);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 2; ++trial) {
    const Eigen::Isometry3d T_delta = test::random_motion(rng, 0.5, 10.0);
    Problem p = make_problem(c.scene, T_delta, 100 + trial);
    if (c.inverse) {
      std::swap(p.target, p.source);
      p.T_true = p.T_true.inverse();
      p.T_init = p.T_init.inverse();
    }
    const RegistrationResult r = align(p.target, p.source, p.T_init, s);
    const double et = translation_error_m(r.T_target_source, p.T_true);
    const double er = rotation_error_deg(r.T_target_source, p.T_true);
    EXPECT_LT(et, tol_m) << "trial " << trial << " iterations " << r.iterations;
    EXPECT_LT(er, tol_deg) << "trial " << trial << " iterations " << r.iterations;
    EXPECT_TRUE(r.converged) << "trial " << trial << " iterations " << r.iterations;
    EXPECT_GT(r.iterations, 1);
  }
}

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (const char* scene : {"room", "corridor", "vlp16"})
    // The sweep is registered to the map only (scan-to-map); registering a dense map to a single
    // sweep is not a use case, so "vlp16" has no inverse.
    for (bool inverse : {false, true})
      for (int threads : {1, 2}) {
        if (inverse && std::string(scene) == "vlp16") continue;
        for (int n : {1, 7, 27}) cases.push_back({scene, RegistrationMethod::Ndt, n, threads, inverse});
        cases.push_back({scene, RegistrationMethod::Icp, 7, threads, inverse});
        cases.push_back({scene, RegistrationMethod::PointToPlane, 7, threads, inverse});
      }
  return cases;
}

INSTANTIATE_TEST_SUITE_P(AllMethods, Synthetic, testing::ValuesIn(all_cases()), name_of);

}  // namespace
}  // namespace wearmap
