// `wearmap convert IN OUT`: reads any supported cloud, optionally voxel-downsamples it, writes it in
// the format of OUT's extension (atomically: an error leaves no OUT behind).
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "command.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/crs.hpp"
#include "wearmap/preprocess/filters.hpp"

namespace {

struct ConvertOptions {
  std::string input, output, encoding, crs;
  double voxel_m = 0.0;
  int las_format = 6;
  double las_scale_m = 0.001;
  int num_threads = 1;
};

wearmap::cli::Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<ConvertOptions>();
  sub.add_option("input", opt->input, "input cloud (.pcd .ply .las .bin .csv .xyz .txt)")->required();
  sub.add_option("output", opt->output, "output cloud; the format follows the extension")->required();
  sub.add_option("--voxel", opt->voxel_m, "voxel-grid downsampling edge, metres (0 = keep all points)");
  sub.add_option("--encoding", opt->encoding,
                 "pcd: ascii | binary | binary_compressed (default binary); ply: ascii | binary_little_endian");
  sub.add_option("--las-format", opt->las_format, "LAS point data format: 6 or 7 (LAS 1.4), 1 or 3 (LAS 1.2)");
  sub.add_option("--las-scale", opt->las_scale_m, "LAS coordinate resolution, metres");
  sub.add_option("--threads", opt->num_threads, "threads for the voxel grid");
  sub.add_option("--crs", opt->crs, "the cloud's CRS for LAS / PLY (e.g. EPSG:25832; default: the input's, if any)");
  return [opt] {
    if (opt->voxel_m < 0) throw wearmap::usage_error("--voxel", "must be >= 0 m");
    if (opt->num_threads < 1) throw wearmap::usage_error("--threads", "must be >= 1");
    wearmap::format_from_extension(opt->output);  // reject an unknown output type before reading
    std::optional<wearmap::Crs> crs;
    if (!opt->crs.empty()) crs = wearmap::resolve_crs(opt->crs, "--crs");
    wearmap::ReadStats st;
    wearmap::PointCloud cloud = wearmap::read_cloud(opt->input, &st);
    const size_t read = cloud.size();
    if (opt->voxel_m > 0 && !cloud.empty()) cloud = wearmap::voxel_downsample(cloud, opt->voxel_m, opt->num_threads);
    wearmap::WriteOptions wo;
    wo.encoding = opt->encoding;
    wo.las_point_format = opt->las_format;
    wo.las_scale_m = opt->las_scale_m;
    // The input's CRS goes along: a LAS WKT as it is, a PLY "comment crs ID (name)" through PROJ;
    // one PROJ cannot read is left out with a warning (the points do not depend on it).
    if (!crs && !st.crs_wkt.empty()) {
      const std::string text = st.format == "las" ? st.crs_wkt : st.crs_wkt.substr(0, st.crs_wkt.find(' '));
      try {
        crs = wearmap::resolve_crs(text, opt->input);
        if (st.format == "las") crs->wkt = st.crs_wkt;
      } catch (const wearmap::Error& e) {
        std::cerr << "wearmap: warning: " << opt->input << ": its CRS is not carried over: " << e.reason() << "\n";
      }
    }
    if (crs) {
      wo.crs_wkt = crs->wkt;
      wo.crs_label = crs->label();
    }
    wearmap::write_cloud(opt->output, cloud, wo);
    std::cout << opt->input << ": " << read << " points (" << st.dropped_nonfinite << " non-finite dropped)";
    if (opt->voxel_m > 0) std::cout << ", voxel " << opt->voxel_m << " m -> " << cloud.size() << " points";
    std::cout << " -> " << opt->output << "\n";
    return 0;
  };
}

const bool registered = wearmap::cli::register_command({"convert", "Convert point clouds between formats", setup});

}  // namespace
