// Site files (YAML) and the exact reference values computed from the geometry.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "wearmap/core/atomic_file.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/sim/site.hpp"

namespace wearmap::sim {
namespace {

std::string where(const std::string& file, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? file + ":" + std::to_string(m.line + 1) : file;
}

void check_keys(const std::string& file, const YAML::Node& map, const std::set<std::string>& allowed,
                const std::string& context) {
  if (!map.IsMap()) throw Error(where(file, map), context + " must be a mapping");
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (!allowed.count(key)) throw Error(where(file, kv.first), "unknown key '" + key + "' in " + context);
  }
}

double to_double(const std::string& file, const YAML::Node& n, const std::string& what) {
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) throw Error(where(file, n), what + " is not finite");
    return v;
  } catch (const YAML::Exception&) {
    throw Error(where(file, n), what + " must be a number");
  }
}

template <int N>
Eigen::Matrix<double, N, 1> to_vec(const std::string& file, const YAML::Node& n, const std::string& what) {
  if (!n.IsSequence() || n.size() != N)
    throw Error(where(file, n), what + " must be a list of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = to_double(file, n[i], what);
  return v;
}

const YAML::Node& require(const std::string& file, const YAML::Node& map, const char* key,
                          const std::string& context, YAML::Node& holder) {
  holder = map[key];
  if (!holder) throw Error(where(file, map), context + " needs '" + key + "'");
  return holder;
}

Box to_box(const std::string& file, const YAML::Node& n, const std::string& context) {
  check_keys(file, n, {"min", "max"}, context);
  YAML::Node h;
  Box b;
  b.min = to_vec<3>(file, require(file, n, "min", context, h), context + " min");
  b.max = to_vec<3>(file, require(file, n, "max", context, h), context + " max");
  if (!(b.min.array() < b.max.array()).all()) throw Error(where(file, n), context + ": min must be below max");
  return b;
}

}  // namespace

void validate_site(const Site& site, const std::string& w) {
  if (site.boxes.empty()) throw Error(w, "site has no boxes");
  for (size_t i = 0; i < site.boxes.size(); ++i) {
    const SiteBox& b = site.boxes[i];
    if (!(b.min.array() < b.max.array()).all() || !b.min.allFinite() || !b.max.allFinite())
      throw Error(w, "box " + std::to_string(i) + " is empty or not finite (min must be below max)");
    if (!(b.reflectivity >= 0.0 && b.reflectivity <= 1.0))
      throw Error(w, "box " + std::to_string(i) + " reflectivity must be in [0, 1]");
  }
  if (site.route.size() < 3) throw Error(w, "route needs at least 3 waypoints (a closed loop)");
  for (size_t i = 0; i < site.route.size(); ++i)
    if ((site.route[i] - site.route[(i + 1) % site.route.size()]).norm() < 0.05)
      throw Error(w, "route waypoints " + std::to_string(i) + " and the next coincide");
}

Site load_site(const std::filesystem::path& path) {
  const std::string file = path.string();
  YAML::Node root;
  try {
    root = YAML::Load(read_file(path));
  } catch (const YAML::Exception& e) {
    throw Error(file + ":" + std::to_string(e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
  check_keys(file, root, {"name", "floor_z", "boxes", "route", "references"}, "site");
  Site site;
  site.name = root["name"] ? root["name"].as<std::string>() : path.stem().string();
  if (root["floor_z"]) site.floor_z = to_double(file, root["floor_z"], "floor_z");
  const YAML::Node boxes = root["boxes"];
  if (!boxes || !boxes.IsSequence()) throw Error(file, "site needs a list 'boxes'");
  for (const auto& n : boxes) {
    check_keys(file, n, {"min", "max", "yaw_deg", "reflectivity"}, "box");
    SiteBox b;
    YAML::Node h;
    b.min = to_vec<3>(file, require(file, n, "min", "box", h), "box min");
    b.max = to_vec<3>(file, require(file, n, "max", "box", h), "box max");
    if (!(b.min.array() < b.max.array()).all()) throw Error(where(file, n), "box: min must be below max");
    if (n["yaw_deg"]) b.yaw_rad = to_double(file, n["yaw_deg"], "yaw_deg") * M_PI / 180.0;
    if (n["reflectivity"]) b.reflectivity = to_double(file, n["reflectivity"], "reflectivity");
    site.boxes.push_back(b);
  }
  const YAML::Node route = root["route"];
  if (!route || !route.IsSequence()) throw Error(file, "site needs a list 'route' of [x, y] waypoints");
  for (const auto& n : route) site.route.push_back(to_vec<2>(file, n, "route waypoint"));
  if (const YAML::Node refs = root["references"]) {
    if (!refs.IsSequence()) throw Error(where(file, refs), "references must be a list");
    for (const auto& n : refs) {
      check_keys(file, n, {"name", "value", "between"}, "reference");
      ReferenceDistance r;
      YAML::Node h;
      r.name = require(file, n, "name", "reference", h).as<std::string>();
      const YAML::Node between = require(file, n, "between", "reference", h);
      if (!between.IsSequence() || between.size() != 2)
        throw Error(where(file, between), "reference '" + r.name + "': between must list two boxes");
      r.between = {to_box(file, between[0], "reference box"), to_box(file, between[1], "reference box")};
      site.references.push_back(r);
      if (n["value"]) {
        site.references.back().value_m = to_double(file, n["value"], "value");
      } else {
        try {
          site.references.back().value_m = reference_value(site, r);
        } catch (const Error& e) {
          throw Error(where(file, n), e.what());
        }
      }
    }
  }
  validate_site(site, file);
  return site;
}

Site site_from_arg(const std::string& arg) {
  const std::filesystem::path p(arg);
  if (p.extension() == ".yaml" || p.extension() == ".yml") return load_site(p);
  return builtin_site(arg);
}

std::string site_to_yaml(const Site& site) {
  std::ostringstream o;
  o << std::setprecision(10);
  auto v3 = [&](const Eigen::Vector3d& v) { o << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]"; };
  o << "# wearmap simulator site (see include/wearmap/sim/site.hpp)\n";
  o << "name: " << site.name << "\nfloor_z: " << site.floor_z << "\nboxes:\n";
  for (const SiteBox& b : site.boxes) {
    o << "  - {min: ";
    v3(b.min);
    o << ", max: ";
    v3(b.max);
    if (b.yaw_rad != 0.0) o << ", yaw_deg: " << b.yaw_rad * 180.0 / M_PI;
    o << ", reflectivity: " << b.reflectivity << "}\n";
  }
  o << "route:\n";
  for (const auto& w : site.route) o << "  - [" << w.x() << ", " << w.y() << "]\n";
  if (!site.references.empty()) o << "references:\n";
  for (const ReferenceDistance& r : site.references) {
    o << "  - name: " << r.name << "\n    value: " << r.value_m << "\n    between:\n";
    for (const Box& b : r.between) {
      o << "      - {min: ";
      v3(b.min);
      o << ", max: ";
      v3(b.max);
      o << "}\n";
    }
  }
  return o.str();
}

double reference_value(const Site& site, const ReferenceDistance& ref) {
  double coord[2];
  int axis_of[2];
  for (int k = 0; k < 2; ++k) {
    const Box& rb = ref.between[k];
    const Eigen::Vector3d ext = rb.max - rb.min;
    int axis = 0;
    for (int i = 1; i < 3; ++i)
      if (ext[i] < ext[axis]) axis = i;
    std::set<double> faces;
    for (const SiteBox& b : site.boxes) {
      bool overlaps = true;
      for (int i = 0; i < 3; ++i)
        if (i != axis && (b.max[i] <= rb.min[i] || b.min[i] >= rb.max[i])) overlaps = false;
      if (!overlaps) continue;
      for (double c : {b.min[axis], b.max[axis]}) {
        if (c <= rb.min[axis] || c >= rb.max[axis]) continue;
        if (b.yaw_rad != 0.0)
          throw Error(ref.name, "a rotated box crosses reference box " + std::to_string(k + 1));
        faces.insert(c);
      }
    }
    if (faces.size() != 1)
      throw Error(ref.name, "reference box " + std::to_string(k + 1) + " holds " + std::to_string(faces.size()) +
                                " surfaces across its thinnest axis (needs exactly one)");
    coord[k] = *faces.begin();
    axis_of[k] = axis;
  }
  if (axis_of[0] != axis_of[1]) throw Error(ref.name, "the two reference surfaces are not parallel");
  return std::abs(coord[1] - coord[0]);
}

}  // namespace wearmap::sim
