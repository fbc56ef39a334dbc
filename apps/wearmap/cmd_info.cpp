// `wearmap info FILE...`: what a point-cloud file holds (format, encoding, counts, declared fields,
// bounds, per-attribute ranges); .bag / .pcap recordings are described by the recording reader.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "command.hpp"
#include "wearmap/io/crs.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/recording.hpp"

namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

template <typename V>
void print_range(const std::string& name, const V& values) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& v : values) {
    lo = std::min(lo, static_cast<double>(v));
    hi = std::max(hi, static_cast<double>(v));
  }
  std::cout << "    " << name << ": " << (values.empty() ? std::string("-") : "[" + num(lo) + ", " + num(hi) + "]") << "\n";
}

void describe_cloud(const std::filesystem::path& path) {
  wearmap::ReadStats st;
  const wearmap::PointCloud cloud = wearmap::read_cloud(path, &st);
  std::cout << path.string() << "\n";
  std::cout << "  format: " << st.format << " (" << st.encoding << ")\n";
  std::cout << "  points: " << cloud.size() << " read, " << st.points_in_file << " in file, " << st.dropped_nonfinite
            << " dropped as non-finite\n";
  if (st.format == "pcd") std::cout << "  organization: width " << st.width << " x height " << st.height << "\n";
  if (!st.crs_wkt.empty()) {
    const std::string d = st.format == "las" ? wearmap::describe_crs_wkt(st.crs_wkt) : st.crs_wkt;
    std::cout << "  crs: " << (d.empty() ? "(a WKT PROJ cannot read)" : d) << "\n";
  }
  std::cout << "  fields:";
  for (const auto& f : st.fields) {
    std::cout << " " << f.name << ":" << f.type;
    if (f.count != 1) std::cout << "x" << f.count;
  }
  std::cout << "\n";
  if (cloud.empty()) {
    std::cout << "  bounds: - (no points)\n";
    return;
  }
  Eigen::Vector3d lo = cloud.xyz[0], hi = cloud.xyz[0];
  for (const auto& p : cloud.xyz) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d size = hi - lo;
  std::cout << "  bounds: min (" << num(lo.x()) << ", " << num(lo.y()) << ", " << num(lo.z()) << ") max (" << num(hi.x())
            << ", " << num(hi.y()) << ", " << num(hi.z()) << ") size " << num(size.x()) << " x " << num(size.y()) << " x "
            << num(size.z()) << " m\n";
  std::cout << "  ranges:\n";
  std::vector<double> axis(cloud.size());
  for (int k = 0; k < 3; ++k) {
    for (size_t i = 0; i < cloud.size(); ++i) axis[i] = cloud.xyz[i][k];
    print_range(std::string(1, static_cast<char>('x' + k)), axis);
  }
  if (cloud.has_intensity()) print_range("intensity", cloud.intensity);
  if (cloud.has_ring()) print_range("ring", cloud.ring);
  if (cloud.has_time()) print_range("time", cloud.time);
  if (cloud.has_sweep()) print_range("sweep", cloud.sweep);
  for (const auto& e : cloud.extra) print_range(e.name, e.values);
}

struct InfoOptions {
  std::vector<std::string> files;
};

wearmap::cli::Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<InfoOptions>();
  sub.add_option("files", opt->files, "point-cloud files (.pcd .ply .las .bin .csv .xyz .txt) or recordings (.bag .pcap)")
      ->required();
  return [opt] {
    for (size_t k = 0; k < opt->files.size(); ++k) {
      const std::filesystem::path path = opt->files[k];
      if (k) std::cout << "\n";
      std::string ext = path.extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
      if (ext == ".bag" || ext == ".pcap" || ext == ".pcapng") {
        if (!wearmap::describe_recording(path, std::cout))
          throw wearmap::Error(path.string(), "not a recording wearmap can read");
        continue;
      }
      describe_cloud(path);
    }
    return 0;
  };
}

const bool registered = wearmap::cli::register_command({"info", "Describe point-cloud files and recordings", setup});

}  // namespace
