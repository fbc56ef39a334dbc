#include "yaml_util.hpp"

#include <cmath>

#include "wearmap/core/atomic_file.hpp"
#include "wearmap/core/pose.hpp"

namespace wearmap::detail {

void check_keys(const std::string& file, const YAML::Node& map, std::initializer_list<const char*> allowed,
                const std::string& context) {
  if (!map.IsMap()) throw Error(yaml_where(file, map), context + " must be a mapping");
  for (const auto& kv : map) {
    // A complex key ('? [a, b]' or '? k: v') would make as<std::string>() throw a raw YAML error.
    if (!kv.first.IsScalar()) throw Error(yaml_where(file, kv.first), "keys in " + context + " must be plain names");
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw Error(yaml_where(file, kv.first), "unknown key '" + key + "' in " + context + " (allowed: " + list + ")");
    }
  }
}

double get_double(const std::string& file, const YAML::Node& node, const std::string& what) {
  double v;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    throw Error(yaml_where(file, node), what + " must be a number");
  }
  if (!std::isfinite(v)) throw Error(yaml_where(file, node), what + " must be finite");
  return v;
}

Eigen::Vector3d get_vec3(const std::string& file, const YAML::Node& node, const std::string& what) {
  if (!node.IsSequence() || node.size() != 3)
    throw Error(yaml_where(file, node), what + " must be a list of 3 numbers");
  return {get_double(file, node[0], what), get_double(file, node[1], what), get_double(file, node[2], what)};
}

Eigen::Isometry3d get_pose(const std::string& file, const YAML::Node& node, const std::string& what) {
  check_keys(file, node, {"xyz", "rpy_deg"}, what);
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero();
  if (node["xyz"]) xyz = get_vec3(file, node["xyz"], what + ".xyz");
  if (node["rpy_deg"]) rpy = get_vec3(file, node["rpy_deg"], what + ".rpy_deg");
  return pose_from_xyz_rpy_deg(xyz, rpy);
}

YAML::Node load_yaml_file(const std::string& file) {
  const std::string text = read_file(file);
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw Error(file + ":" + std::to_string(e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
}

}  // namespace wearmap::detail
