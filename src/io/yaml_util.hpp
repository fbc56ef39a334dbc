#pragma once
// Internal helpers for strict YAML reading: every error names the file, the line and the key.
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <initializer_list>
#include <string>

#include "wearmap/core/error.hpp"

namespace wearmap::detail {

inline std::string yaml_where(const std::string& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? file + ":" + std::to_string(m.line + 1) : file;
}

// Throws naming the first key of `map` that is not in `allowed`.
void check_keys(const std::string& file, const YAML::Node& map, std::initializer_list<const char*> allowed,
                const std::string& context);
double get_double(const std::string& file, const YAML::Node& node, const std::string& what);
Eigen::Vector3d get_vec3(const std::string& file, const YAML::Node& node, const std::string& what);
// {xyz: [x,y,z], rpy_deg: [r,p,y]} -> pose
Eigen::Isometry3d get_pose(const std::string& file, const YAML::Node& node, const std::string& what);
YAML::Node load_yaml_file(const std::string& file);  // throws wearmap::Error on syntax errors

}  // namespace wearmap::detail
