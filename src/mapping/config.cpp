// RunConfig <-> YAML / JSON through one field table, so the three stay 1:1.
#include "wearmap/mapping/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "wearmap/core/error.hpp"
#include "wearmap/io/crs.hpp"

namespace wearmap {
namespace {

template <class Config, class Visitor>
void visit_fields(Config& c, Visitor&& v) {
  v("mode", c.mode);
  v("registration", c.registration);
  v("imu", c.imu);
  v("imu_mode", c.imu_mode);
  v("imu_heading_prior", c.imu_heading_prior);
  v("imu_fusion_time_constant_s", c.imu_fusion_time_constant_s);
  v("deskew", c.deskew);
  v("deskew_iterations", c.deskew_iterations);
  v("deskew_redo_deg", c.deskew_redo_deg);
  v("min_range_m", c.min_range_m);
  v("max_range_m", c.max_range_m);
  v("body_box_min_m", c.body_box_min_m);
  v("body_box_max_m", c.body_box_max_m);
  v("min_points", c.min_points);
  v("reg_voxel_m", c.reg_voxel_m);
  v("ndt_resolution_m", c.ndt_resolution_m);
  v("ndt_min_points_per_voxel", c.ndt_min_points_per_voxel);
  v("ndt_neighbors", c.ndt_neighbors);
  v("max_iterations", c.max_iterations);
  v("recovery_resolution_m", c.recovery_resolution_m);
  v("local_map_radius_m", c.local_map_radius_m);
  v("ndt_fine_resolution_m", c.ndt_fine_resolution_m);
  v("ndt_fine_neighbors", c.ndt_fine_neighbors);
  v("ndt_fine_guess_check_m", c.ndt_fine_guess_check_m);
  v("ndt_fine_guess_margin", c.ndt_fine_guess_margin);
  v("ndt_first_stage_stride", c.ndt_first_stage_stride);
  v("icp_max_correspondence_m", c.icp_max_correspondence_m);
  v("icp_map_voxel_m", c.icp_map_voxel_m);
  v("icp_target_radius_m", c.icp_target_radius_m);
  v("map_voxel_m", c.map_voxel_m);
  v("map_formats", c.map_formats);
  v("map_memory_mb", c.map_memory_mb);
  v("map_spill_dir", c.map_spill_dir);
  v("crs", c.crs);
  v("evaluate", c.evaluate);
  v("eval_voxel_m", c.eval_voxel_m);
  v("eval_radius_m", c.eval_radius_m);
  v("eval_max_correspondence_m", c.eval_max_correspondence_m);
  v("health_min_fitness", c.health_min_fitness);
  v("health_jump_m", c.health_jump_m);
  v("health_jump_deg", c.health_jump_deg);
  v("health_imu_disagree_deg", c.health_imu_disagree_deg);
  v("health_min_eigenvalue", c.health_min_eigenvalue);
  v("max_sweeps", c.max_sweeps);
  v("num_threads", c.num_threads);
}

std::string where_of(const std::string& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? file + ":" + std::to_string(m.line + 1) : file;
}

struct YamlReader {
  const std::string& file;
  const YAML::Node& root;
  std::set<std::string> known;

  template <class T>
  void operator()(const char* key, T& value) {
    known.insert(key);
    const YAML::Node node = root[key];
    if (!node) return;
    try {
      if constexpr (std::is_same_v<T, std::array<double, 3>>) {
        if (!node.IsSequence() || node.size() != 3) throw YAML::Exception(node.Mark(), "expected [x, y, z]");
        for (int i = 0; i < 3; ++i) value[i] = node[i].as<double>();
      } else {
        if (!node.IsScalar()) throw YAML::Exception(node.Mark(), "expected a scalar");
        value = node.as<T>();
      }
    } catch (const YAML::Exception&) {
      throw Error(where_of(file, node), std::string("bad value for '") + key + "'");
    }
  }
};

}  // namespace

RunConfig load_run_config(const std::filesystem::path& path, const RunConfig& base) {
  const std::string file = path.string();
  YAML::Node root;
  std::error_code ec;  // LoadFile reads a directory as an empty file: defaults, silently
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(file, "cannot read the config file (not a file)");
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw Error(file, "cannot read the config file");
  } catch (const YAML::Exception& e) {
    throw Error(file + ":" + std::to_string(e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
  RunConfig c = base;
  if (root.IsNull()) return c;
  if (!root.IsMap()) throw Error(file, "expected a mapping of settings");
  YamlReader reader{file, root, {}};
  visit_fields(c, reader);
  for (const auto& kv : root) {
    // A non-scalar key ('? [a, b]') would make as<std::string>() throw a YAML exception.
    if (!kv.first.IsScalar()) throw Error(where_of(file, kv.first), "setting names must be plain words");
    const std::string key = kv.first.as<std::string>();
    if (!reader.known.count(key)) throw Error(where_of(file, kv.first), "unknown key '" + key + "'");
  }
  return c;
}

void apply_setting(RunConfig& c, const std::string& key, const std::string& value) {
  YAML::Node root;
  try {
    root[key] = YAML::Load(value);
  } catch (const YAML::Exception&) {
    throw usage_error(key, "bad value '" + value + "'");
  }
  YamlReader reader{key, root, {}};
  try {
    visit_fields(c, reader);
  } catch (const Error& e) {
    throw usage_error(key, "bad value '" + value + "'");
  }
  if (!reader.known.count(key)) throw usage_error(key, "unknown setting");
}

void validate(const RunConfig& c) {
  auto choice = [](const std::string& key, const std::string& v, std::initializer_list<const char*> ok) {
    for (const char* o : ok)
      if (v == o) return;
    std::string list;
    for (const char* o : ok) {
      if (!list.empty()) list += '|';
      list += o;
    }
    throw usage_error(key, "'" + v + "' is not one of " + list);
  };
  auto positive = [](const std::string& key, double v) {
    if (!(v > 0.0)) throw usage_error(key, "must be > 0");
  };
  choice("mode", c.mode, {"scan-to-map", "scan-to-scan"});
  choice("registration", c.registration, {"ndt", "icp", "point-to-plane"});
  choice("imu", c.imu, {"auto", "on", "off"});
  choice("imu_mode", c.imu_mode, {"prealign", "prior", "both"});
  choice("deskew", c.deskew, {"auto", "on", "off"});
  positive("reg_voxel_m", c.reg_voxel_m);
  positive("ndt_resolution_m", c.ndt_resolution_m);
  positive("recovery_resolution_m", c.recovery_resolution_m);
  positive("map_voxel_m", c.map_voxel_m);
  positive("eval_voxel_m", c.eval_voxel_m);
  positive("icp_map_voxel_m", c.icp_map_voxel_m);
  positive("icp_max_correspondence_m", c.icp_max_correspondence_m);
  positive("eval_max_correspondence_m", c.eval_max_correspondence_m);
  positive("eval_radius_m", c.eval_radius_m);  // the cap of a nearest-neighbour distance
  if (c.min_range_m < 0 || c.max_range_m <= c.min_range_m) throw usage_error("max_range_m", "must exceed min_range_m >= 0");
  if (!(c.imu_fusion_time_constant_s >= 0.0 && std::isfinite(c.imu_fusion_time_constant_s)))
    throw usage_error("imu_fusion_time_constant_s", "must be >= 0 s (0 = the reported orientations)");
  if (!(c.map_memory_mb >= 0.0 && std::isfinite(c.map_memory_mb)))
    throw usage_error("map_memory_mb", "must be >= 0 MiB (0 = no budget)");
  if (c.local_map_radius_m < 0) throw usage_error("local_map_radius_m", "must be >= 0");
  if (!(c.ndt_fine_resolution_m >= 0.0)) throw usage_error("ndt_fine_resolution_m", "must be >= 0 (0 = off)");
  if (c.ndt_neighbors != 1 && c.ndt_neighbors != 7 && c.ndt_neighbors != 27)
    throw usage_error("ndt_neighbors", "must be 1, 7 or 27");
  if (c.ndt_fine_neighbors != 1 && c.ndt_fine_neighbors != 7 && c.ndt_fine_neighbors != 27)
    throw usage_error("ndt_fine_neighbors", "must be 1, 7 or 27");
  if (!(c.ndt_fine_guess_check_m >= 0.0)) throw usage_error("ndt_fine_guess_check_m", "must be >= 0 (0 = off)");
  if (!(c.ndt_fine_guess_margin >= 0.0 && c.ndt_fine_guess_margin < 1.0))
    throw usage_error("ndt_fine_guess_margin", "must be in [0, 1)");
  if (c.ndt_first_stage_stride < 1) throw usage_error("ndt_first_stage_stride", "must be >= 1");
  if (c.max_iterations < 1) throw usage_error("max_iterations", "must be >= 1");
  if (c.num_threads < 1) throw usage_error("num_threads", "must be >= 1");
  if (!(c.deskew_redo_deg >= 0.0)) throw usage_error("deskew_redo_deg", "must be >= 0 deg (0 = off)");
  if (c.deskew_iterations < 0 || c.deskew_iterations > 5) throw usage_error("deskew_iterations", "must be 0..5");
  if (c.max_sweeps < 0) throw usage_error("max_sweeps", "must be >= 0");
  std::stringstream ss(c.map_formats);
  std::string f;
  while (std::getline(ss, f, ','))
    if (f != "las" && f != "ply" && f != "pcd") throw usage_error("map_formats", "'" + f + "' is not las, ply or pcd");
  if (!c.crs.empty()) resolve_crs(c.crs, "crs");  // throws for a CRS PROJ does not know
}

std::string to_yaml(const RunConfig& config) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  visit_fields(config, [&](const char* key, const auto& value) {
    out << YAML::Key << key << YAML::Value;
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, std::array<double, 3>>)
      out << YAML::Flow << YAML::BeginSeq << value[0] << value[1] << value[2] << YAML::EndSeq;
    else
      out << value;
  });
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string to_json(const RunConfig& config) {
  nlohmann::ordered_json j;
  visit_fields(config, [&](const char* key, const auto& value) { j[key] = value; });
  return j.dump(2);
}

}  // namespace wearmap
