#pragma once
// A simulated site: solid boxes (walls with thickness, floors, ceilings, furniture), the walking
// route through it and the reference measurements (total-station-like distances) it defines.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "wearmap/io/dataset.hpp"

namespace wearmap::sim {

struct SiteBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // metres; world frame, or the box's own frame
  Eigen::Vector3d max = Eigen::Vector3d::Zero();  //   before the yaw rotation about its centre
  double yaw_rad = 0.0;        // rotation about the vertical through the box centre
  double reflectivity = 0.5;   // 0..1, drives the simulated intensity
};

struct Site {
  std::string name;
  std::vector<SiteBox> boxes;
  // Closed loop of waypoints (x, y in metres) the body walks through, starting at route[0]
  // towards route[1]; after the last waypoint it returns to route[0].
  std::vector<Eigen::Vector2d> route;
  double floor_z = 0.0;  // height of the floor under the route (m)
  std::vector<ReferenceDistance> references;
};

// Built-in sites: "university-floor" (the paper's floor: lecture room, labs, corridor, stair)
// and "lab-corridor" (two labs off a corridor).
std::vector<std::string> builtin_site_names();
Site builtin_site(const std::string& name);  // throws usage_error for unknown names

// YAML site file:
//   name: my-floor
//   floor_z: 0.0
//   boxes:
//     - {min: [x, y, z], max: [x, y, z], yaw_deg: 0, reflectivity: 0.5}
//   route: [[x, y], [x, y], ...]
//   references:
//     - {name: Room length, value: 6.2, between: [{min: [...], max: [...]}, {min: [...], max: [...]}]}
// yaw_deg, reflectivity, floor_z, references and value are optional: a missing value is computed
// from the geometry (reference_value). Unknown keys are errors naming the key and the file.
Site load_site(const std::filesystem::path& path);
// A built-in name, or a path to a .yaml/.yml file.
Site site_from_arg(const std::string& name_or_file);
// The same site as YAML text that load_site reads back (exports a built-in site as an example).
std::string site_to_yaml(const Site& site);

// Exact plane-to-plane distance of a reference: inside each of its boxes exactly one axis-aligned
// face of the site's (unrotated) boxes must lie across the box's thinnest axis; throws
// wearmap::Error (where = the reference's name) when a box holds no face or several.
double reference_value(const Site& site, const ReferenceDistance& ref);

// Throws wearmap::Error(where, ...) for empty/degenerate boxes, a route with < 3 waypoints, ...
void validate_site(const Site& site, const std::string& where);

}  // namespace wearmap::sim
