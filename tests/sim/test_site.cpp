// Sites: reference values follow from the geometry, files are strict, the route stays clear of walls.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "wearmap/core/error.hpp"
#include "wearmap/sim/site.hpp"
#include "wearmap/sim/walk.hpp"

using namespace wearmap;
using namespace wearmap::sim;
namespace fs = std::filesystem;

TEST(SimSite, BuiltinReferencesHoldExactlyOneSurfaceAndMatchGeometry) {
  for (const std::string& name : builtin_site_names()) {
    const Site site = builtin_site(name);
    ASSERT_GE(site.references.size(), 4u) << name;
    for (const auto& r : site.references) {
      // reference_value throws unless each box encloses exactly one face of the geometry.
      EXPECT_NEAR(reference_value(site, r), r.value_m, 1e-12) << name << ": " << r.name;
    }
  }
}

// Horizontal distance from p to a (possibly yawed) box.
static double distance_xy(const SiteBox& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d c = 0.5 * (b.min + b.max).head<2>(), h = 0.5 * (b.max - b.min).head<2>();
  const double cs = std::cos(b.yaw_rad), sn = std::sin(b.yaw_rad);
  const Eigen::Vector2d q = p - c;
  const Eigen::Vector2d l(cs * q.x() + sn * q.y(), -sn * q.x() + cs * q.y());
  return (l.cwiseAbs() - h).cwiseMax(0.0).norm();
}

TEST(SimSite, WalkKeepsTheWearerClearOfEveryBox_5cm) {
  for (const std::string& name : builtin_site_names()) {
    const Site site = builtin_site(name);
    const Walk walk(site.route, site.floor_z, WalkConfig{});
    double worst = 1e9;
    for (double t = 0.0; t < walk.loop_duration_s(); t += 0.05) {
      Eigen::Vector2d p, v;
      walk.smoothed_xy(t, p, v);
      for (const SiteBox& b : site.boxes) {
        if (b.max.z() <= site.floor_z + 0.02 || b.min.z() >= site.floor_z + 1.8) continue;  // floor, ceiling
        worst = std::min(worst, distance_xy(b, p));
      }
    }
    EXPECT_GT(worst, 0.25 + 0.05) << name << ": the 0.25 m body would touch furniture or a wall";
  }
}

TEST(SimSite, ExampleFileLoadsAndComputesMissingValues) {
  const Site site = load_site(fs::path(WEARMAP_SOURCE_DIR) / "data/sites/office.yaml");
  EXPECT_EQ(site.name, "office");
  ASSERT_EQ(site.references.size(), 3u);
  EXPECT_NEAR(site.references[0].value_m, 7.6, 1e-12);  // office.yaml: walls at x = 0 and 7.6
  EXPECT_NEAR(site.references[1].value_m, 5.4, 1e-12);  // y = 0 and 5.4
  EXPECT_NEAR(site.references[2].value_m, 2.9, 1e-12);  // floor 0, ceiling 2.9
}

TEST(SimSite, YamlRoundTripKeepsTheSite) {
  const Site a = builtin_site("university-floor");
  const fs::path p = fs::temp_directory_path() / "wearmap_sim_site_roundtrip.yaml";
  std::ofstream(p) << site_to_yaml(a);
  const Site b = load_site(p);
  fs::remove(p);
  ASSERT_EQ(a.boxes.size(), b.boxes.size());
  for (size_t i = 0; i < a.boxes.size(); ++i) {
    EXPECT_NEAR((a.boxes[i].min - b.boxes[i].min).norm(), 0.0, 1e-9);
    EXPECT_NEAR((a.boxes[i].max - b.boxes[i].max).norm(), 0.0, 1e-9);
    EXPECT_NEAR(a.boxes[i].yaw_rad, b.boxes[i].yaw_rad, 1e-9);
  }
  ASSERT_EQ(a.route.size(), b.route.size());
  ASSERT_EQ(a.references.size(), b.references.size());
  for (size_t i = 0; i < a.references.size(); ++i) EXPECT_NEAR(a.references[i].value_m, b.references[i].value_m, 1e-9);
}

static std::string load_error(const std::string& text) {
  const fs::path p = fs::temp_directory_path() / "wearmap_sim_bad_site.yaml";
  std::ofstream(p) << text;
  try {
    load_site(p);
  } catch (const Error& e) {
    fs::remove(p);
    return e.what();
  }
  fs::remove(p);
  return "";
}

TEST(SimSite, BadFilesAreErrorsNamingFileAndKey) {
  const std::string ok_boxes = "boxes:\n  - {min: [0, 0, 0], max: [1, 1, 1]}\nroute: [[0, 0], [1, 0], [1, 1]]\n";
  EXPECT_EQ(load_error(ok_boxes), "");
  std::string e = load_error(ok_boxes + "colour: red\n");
  EXPECT_NE(e.find("wearmap_sim_bad_site.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("colour"), std::string::npos) << e;
  e = load_error("boxes:\n  - {min: [0, 0, 0], max: [1, 1, 1], colour: 3}\nroute: [[0, 0], [1, 0], [1, 1]]\n");
  EXPECT_NE(e.find("colour"), std::string::npos) << e;
  EXPECT_NE(e.find(":2"), std::string::npos) << "line number expected: " << e;
  e = load_error("boxes:\n  - {min: [0, 0, 0], max: [1, 1]}\nroute: [[0, 0], [1, 0], [1, 1]]\n");
  EXPECT_NE(e.find("3 numbers"), std::string::npos) << e;
  e = load_error("boxes:\n  - {min: [0, 0, 0], max: [1, -1, 1]}\nroute: [[0, 0], [1, 0], [1, 1]]\n");
  EXPECT_NE(e.find("min must be below max"), std::string::npos) << e;
  e = load_error(ok_boxes + "references:\n  - {name: r, between: [{min: [-5, -5, -5], max: [5, 5, 5]}, "
                            "{min: [0.9, 0.2, 0.2], max: [1.1, 0.8, 0.8]}]}\n");
  EXPECT_NE(e.find("surfaces"), std::string::npos) << e;
  e = load_error("boxes: [\n");
  EXPECT_NE(e.find("YAML"), std::string::npos) << e;
  EXPECT_THROW(builtin_site("moon-base"), Error);
}
