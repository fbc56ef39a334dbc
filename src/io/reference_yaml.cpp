// reference.yaml (DATASET.md): total-station distances between planar surfaces, each enclosed by a box.
#include <iomanip>
#include <sstream>

#include "wearmap/core/atomic_file.hpp"
#include "wearmap/io/dataset.hpp"
#include "yaml_util.hpp"

namespace wearmap {
using detail::check_keys;
using detail::get_double;
using detail::get_vec3;
using detail::yaml_where;

std::vector<ReferenceDistance> read_reference(const std::filesystem::path& path) {
  const std::string file = path.string();
  YAML::Node root = detail::load_yaml_file(file);
  if (!root || root.IsNull()) throw Error(file, "empty reference file");
  check_keys(file, root, {"distances"}, "reference");
  const YAML::Node list = root["distances"];
  if (!list || !list.IsSequence()) throw Error(file, "reference needs a list 'distances'");
  std::vector<ReferenceDistance> out;
  try {
    for (const auto& d : list) {
      check_keys(file, d, {"name", "value", "between"}, "distances entry");
      ReferenceDistance r;
      r.name = d["name"] ? d["name"].as<std::string>() : "distance " + std::to_string(out.size() + 1);
      if (!d["value"]) throw Error(yaml_where(file, d), "distance '" + r.name + "' has no value");
      r.value_m = get_double(file, d["value"], "value");
      const YAML::Node b = d["between"];
      if (!b || !b.IsSequence() || b.size() != 2)
        throw Error(yaml_where(file, d), "distance '" + r.name + "': 'between' must list exactly 2 boxes");
      for (int i = 0; i < 2; ++i) {
        check_keys(file, b[i], {"min", "max"}, "box");
        if (!b[i]["min"] || !b[i]["max"]) throw Error(yaml_where(file, b[i]), "box needs min and max");
        r.between[i].min = get_vec3(file, b[i]["min"], "min");
        r.between[i].max = get_vec3(file, b[i]["max"], "max");
        if ((r.between[i].max.array() <= r.between[i].min.array()).any())
          throw Error(yaml_where(file, b[i]), "box max must exceed min on every axis");
      }
      out.push_back(r);
    }
  } catch (const YAML::Exception& e) {
    throw Error(file + ":" + std::to_string(e.mark.line + 1), e.msg);
  }
  return out;
}

void write_reference(const std::filesystem::path& path, const std::vector<ReferenceDistance>& refs) {
  std::ostringstream s;
  s << std::setprecision(10) << "distances:\n";
  auto vec = [&](const Eigen::Vector3d& v) { s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]"; };
  for (const auto& r : refs) {
    s << "  - name: \"" << r.name << "\"\n    value: " << r.value_m << "\n    between:\n";
    for (const auto& b : r.between) {
      s << "      - {min: ";
      vec(b.min);
      s << ", max: ";
      vec(b.max);
      s << "}\n";
    }
  }
  write_file_atomic(path, s.str());
}

}  // namespace wearmap
