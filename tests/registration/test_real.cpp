// Real recordings: hdl32-pair (Velodyne HDL-32E, reference relative.txt, itself ~2 cm uncertain) and
// car-pair (tilting 2D laser, reference from carCloudList.csv).
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "wearmap/core/pose.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/preprocess/filters.hpp"
#include "wearmap/registration/registration.hpp"

namespace wearmap {
namespace {

const std::string kData = WEARMAP_SHARED_DATA;

struct Pair {
  std::vector<Eigen::Vector3d> target, source;
  Eigen::Isometry3d T_ref;  // reference T_target_source
};

const Pair& hdl32() {
  static const Pair p = [] {
    Pair p;
    const std::string d = kData + "/hdl32-pair/";
    p.target = voxel_downsample(read_cloud(d + "251370668.pcd"), 0.1).xyz;
    p.source = voxel_downsample(read_cloud(d + "251371071.pcd"), 0.1).xyz;
    std::ifstream f(d + "relative.txt");
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; ++i) f >> M(i / 4, i % 4);
    EXPECT_TRUE(f.good()) << "relative.txt unreadable";
    p.T_ref = orthonormalized(M);
    return p;
  }();
  return p;
}

const Pair& car() {
  static const Pair p = [] {
    Pair p;
    const std::string d = kData + "/car-pair/";
    p.target = voxel_downsample(read_cloud(d + "car_cloud400.csv"), 0.05).xyz;
    p.source = voxel_downsample(read_cloud(d + "car_cloud401.csv"), 0.05).xyz;
    std::ifstream f(d + "carCloudList.csv");
    std::string line;
    p.T_ref = Eigen::Isometry3d::Identity();
    while (std::getline(f, line)) {
      if (line.rfind("car_cloud401.csv", 0) != 0) continue;
      std::replace(line.begin(), line.end(), ',', ' ');
      std::istringstream in(line.substr(line.find(' ')));
      Eigen::Matrix4d M;
      for (int i = 0; i < 16; ++i) in >> M(i / 4, i % 4);
      p.T_ref = orthonormalized(M);  // T_400_401
    }
    return p;
  }();
  return p;
}

RegistrationSettings ndt_settings(int neighbors) {
  RegistrationSettings s;
  s.resolution_m = 1.0;
  s.neighbors = neighbors;
  // DIRECT27 from (-0.5 m, 5 deg) lands 2.3 deg off without a coarse level; DIRECT1 after a 2 m
  // level stops ~0.35 deg off (a kink of its discontinuous cost), so it runs single-level.
  if (neighbors != 1) s.coarse_resolutions_m = {2.0};
  return s;
}

// The direction of relative.txt, verified: our NDT lands within 4 cm of it and ~1 m from its
// inverse (the two differ by 2 x 0.49 m), so the tests below would fail with the wrong direction.
TEST(Hdl32Pair, ReferenceDirectionIsTargetFromSource) {
  const Pair& p = hdl32();
  const RegistrationResult r = align(p.target, p.source, Eigen::Isometry3d::Identity(), ndt_settings(7));
  EXPECT_LT(translation_error_m(r.T_target_source, p.T_ref), 0.04);
  EXPECT_GT(translation_error_m(r.T_target_source, p.T_ref.inverse()), 0.5);
}

// NDT within 4 cm and 0.25 deg of the reference, from identity and from perturbed guesses
// (+-0.5 m, +-5 deg), for every neighbour mode, and the inverse problem.
class Hdl32Ndt : public testing::TestWithParam<int> {};

TEST_P(Hdl32Ndt, WithinFourCentimetresAndQuarterDegree) {
  const Pair& p = hdl32();
  const RegistrationSettings s = ndt_settings(GetParam());
  std::vector<Eigen::Isometry3d> inits = {Eigen::Isometry3d::Identity()};
  const double d[4][6] = {{0.5, -0.5, 0.2, 5, -5, 5},
                          {-0.5, 0.5, -0.2, -5, 5, -5},
                          {0.5, 0.5, 0.0, 0, 0, 5},
                          {-0.5, -0.5, 0.2, 5, 5, -5}};
  for (const auto& e : d)
    inits.push_back(p.T_ref * pose_from_xyz_rpy_deg({e[0], e[1], e[2]}, {e[3], e[4], e[5]}));
  for (size_t i = 0; i < inits.size(); ++i) {
    const RegistrationResult r = align(p.target, p.source, inits[i], s);
    EXPECT_LT(translation_error_m(r.T_target_source, p.T_ref), 0.04) << "init " << i;
    EXPECT_LT(rotation_error_deg(r.T_target_source, p.T_ref), 0.25) << "init " << i;
    EXPECT_TRUE(r.converged) << "init " << i << " iterations " << r.iterations;
  }
  // Inverse problem: the source as target.
  const RegistrationResult r = align(p.source, p.target, Eigen::Isometry3d::Identity(), s);
  EXPECT_LT(translation_error_m(r.T_target_source, p.T_ref.inverse()), 0.04);
  EXPECT_LT(rotation_error_deg(r.T_target_source, p.T_ref.inverse()), 0.25);
}

INSTANTIATE_TEST_SUITE_P(Neighbours, Hdl32Ndt, testing::Values(1, 7, 27));

// 20 random starts within +-0.5 m / +-0.2 m (z) / +-5 deg of the reference, DIRECT7 with the 2 m
// level and the thinned warm-up (the defaults): every one within 4 cm and 0.25 deg. (The score has
// a false minimum ~0.3 deg off; from 180 such starts, 1 ended there with the warm-up, 2 without.)
TEST(Hdl32Pair, Direct7FromTwentyRandomStartsWithinFourCentimetresAndQuarterDegree) {
  const Pair& p = hdl32();
  const RegistrationSettings s = ndt_settings(7);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d xyz(0.5 * u(rng), 0.5 * u(rng), 0.2 * u(rng));
    const Eigen::Vector3d rpy(5 * u(rng), 5 * u(rng), 5 * u(rng));
    const RegistrationResult r = align(p.target, p.source, p.T_ref * pose_from_xyz_rpy_deg(xyz, rpy), s);
    EXPECT_LT(translation_error_m(r.T_target_source, p.T_ref), 0.04) << "start " << k;
    EXPECT_LT(rotation_error_deg(r.T_target_source, p.T_ref), 0.25) << "start " << k;
    EXPECT_TRUE(r.converged) << "start " << k;
  }
}

TEST(Hdl32Pair, PointToPlaneIcpBaselineWithinFourCentimetresAndQuarterDegree) {
  const Pair& p = hdl32();
  RegistrationSettings s;
  s.method = RegistrationMethod::PointToPlane;
  const RegistrationResult r = align(p.target, p.source, Eigen::Isometry3d::Identity(), s);
  EXPECT_LT(translation_error_m(r.T_target_source, p.T_ref), 0.04);
  EXPECT_LT(rotation_error_deg(r.T_target_source, p.T_ref), 0.25);
}

// car-pair: 401 (source) to 400 (target), from identity (the true motion is ~20 cm / ~11 deg),
// tolerance 5 cm / 0.5 deg (a converged GICP lands 3 cm / 0.3 deg from the reference). Measured:
// NDT lands 4.4 cm / 0.42 deg from it at 0.7 m (5.2 cm / 0.37 deg at 0.5 m, 5.4 cm / 0.58 deg at 0.3 m).
TEST(CarPair, NdtWithinFiveCentimetresAndHalfDegree) {
  const Pair& p = car();
  ASSERT_GT(p.source.size(), 1000u);
  RegistrationSettings s = ndt_settings(7);
  s.resolution_m = 0.7;
  s.coarse_resolutions_m = {1.5, 1.0};
  const RegistrationResult r = align(p.target, p.source, Eigen::Isometry3d::Identity(), s);
  EXPECT_LT(translation_error_m(r.T_target_source, p.T_ref), 0.05);
  EXPECT_LT(rotation_error_deg(r.T_target_source, p.T_ref), 0.5);
  EXPECT_GT(translation_error_m(r.T_target_source, p.T_ref.inverse()), 0.1);
}

// Point-to-plane from identity needs wide correspondences here: with 0.5 m it converges 14.5 deg
// off, with 1 m 4.1 deg off; with 2 m it lands 6.6 cm / 0.29 deg away: asserted at 7 cm / 0.5 deg.
TEST(CarPair, PointToPlaneWithSevenCentimetresAndHalfDegree) {
  const Pair& p = car();
  RegistrationSettings s;
  s.method = RegistrationMethod::PointToPlane;
  s.max_correspondence_m = 2.0;
  s.max_iterations = 80;
  const RegistrationResult r = align(p.target, p.source, Eigen::Isometry3d::Identity(), s);
  EXPECT_LT(translation_error_m(r.T_target_source, p.T_ref), 0.07);
  EXPECT_LT(rotation_error_deg(r.T_target_source, p.T_ref), 0.5);
}

}  // namespace
}  // namespace wearmap
