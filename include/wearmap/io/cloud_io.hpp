#pragma once
// Reading and writing point-cloud files, format chosen by extension:
// .pcd (PCL: ascii / binary / binary_compressed), .ply (ascii / binary_little_endian; reads
// big-endian too), .las (writes 1.4 point format 6/7 or 1.2 format 1/3; reads 1.0-1.4 formats
// 0-10), .bin (KITTI float32 x y z intensity), .csv / .xyz / .txt (text, shortest round-trip digits).
// Non-finite points are dropped on read and counted in ReadStats.
// Field mapping on read: x y z; intensity (or scalar_intensity); ring; time (seconds) or t (integer
// t = nanoseconds, Ouster); sweep; other scalar fields -> extra (rgb / rgba as the packed 32-bit
// integer); '_' padding and COUNT > 1 fields are skipped. LAS: GPS time -> time, point source id
// -> sweep, RGB -> extras red / green / blue. Writers store x y z as float unless a |coordinate|
// exceeds 1e5 m (or WriteOptions::xyz_double), intensity float, ring uint16, time double, sweep
// uint32, extras double. LAS stores round(intensity) clamped to 0..65535 (no rescaling).
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "wearmap/core/chunked_cloud.hpp"
#include "wearmap/core/point_cloud.hpp"

namespace wearmap {

struct FieldInfo {
  std::string name;
  std::string type;  // e.g. "F4", "U2" (PCD's TYPE+SIZE), "double"
  int count = 1;
};

struct ReadStats {
  std::string format;            // "pcd", "ply", "las", "kitti", "csv"
  std::string encoding;          // "ascii", "binary", "binary_compressed", "binary_little_endian", ...
  size_t points_in_file = 0;     // as declared / found in the file
  size_t dropped_nonfinite = 0;  // NaN/Inf points dropped on read
  size_t width = 0, height = 1;  // PCD organization
  std::vector<FieldInfo> fields; // fields as the file declares them
  std::string crs_wkt;           // LAS: the OGC WKT VLR's text; PLY: a "comment crs" line's text
};

struct WriteOptions {
  std::string encoding;  // "" = format default: pcd binary, ply binary_little_endian
  // LAS: coordinates are stored as integers X = (x - offset) / scale. Default offset: the cloud's
  // minimum rounded down to a whole metre, so UTM-sized coordinates keep millimetres.
  std::optional<Eigen::Vector3d> las_offset;
  double las_scale_m = 0.001;
  int las_point_format = 6;  // 6 or 7 (LAS 1.4; 7 adds RGB), or 1 / 3 (LAS 1.2 for older readers)
  // PCD / PLY: x y z are float unless a |coordinate| > 1e5 m; true forces double (exact round trip).
  bool xyz_double = false;
  // The cloud's CRS (resolve_crs): LAS gets crs_wkt as an OGC WKT VLR ("LASF_Projection" 2112),
  // PLY a header line "comment crs <crs_label>". PCD has no place for it.
  std::string crs_wkt, crs_label;
};

PointCloud read_cloud(const std::filesystem::path& path, ReadStats* stats = nullptr);
void write_cloud(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options = {});
// The same from a cloud that may be on disk: LAS and PLY are streamed chunk by chunk (the same
// bytes as from the whole cloud); the other formats load it whole first.
void write_cloud(const std::filesystem::path& path, const ChunkedCloud& cloud, const WriteOptions& options = {});

// "pcd", "ply", "las", "kitti", "csv" from the extension; throws usage_error for unknown ones.
std::string format_from_extension(const std::filesystem::path& path);

}  // namespace wearmap
