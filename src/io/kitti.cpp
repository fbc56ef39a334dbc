// KITTI velodyne .bin: a bare array of float32 x y z reflectance records (16 bytes each).
#include <cstring>

#include "format_columns.hpp"
#include "format_readers.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::io {

PointCloud read_kitti(const std::string& path, std::string_view bytes, ReadStats& stats) {
  if (bytes.size() % 16 != 0)
    throw Error(path + " byte " + std::to_string(bytes.size() - bytes.size() % 16),
                "KITTI .bin size " + std::to_string(bytes.size()) + " is not a multiple of 16 (float32 x y z intensity)");
  const size_t n = bytes.size() / 16;
  stats.encoding = "binary";
  stats.points_in_file = n;
  stats.width = n;
  const char* names[] = {"x", "y", "z", "intensity"};
  std::vector<SourceColumn> cols;
  for (int k = 0; k < 4; ++k) {
    stats.fields.push_back({names[k], "F4", 1});
    SourceColumn c;
    c.name = names[k];
    c.type = NumType::f32;
    c.base = reinterpret_cast<const uint8_t*>(bytes.data()) + 4 * k;
    c.stride = 16;
    cols.push_back(c);
  }
  return assemble_cloud(cols, n, path, &stats.dropped_nonfinite);
}

void write_kitti(const std::string& path, const PointCloud& cloud, const WriteOptions&) {
  using S = OutColumn::Src;
  const std::vector<OutColumn> cols = {{"x", NumType::f32, S::x},
                                       {"y", NumType::f32, S::y},
                                       {"z", NumType::f32, S::z},
                                       {"intensity", NumType::f32, cloud.has_intensity() ? S::intensity : S::zero}};
  std::string out(cloud.size() * 16, '\0');
  for (int k = 0; k < 4; ++k) encode_column(cloud, cols[k], reinterpret_cast<uint8_t*>(out.data()) + 4 * k, 16);
  commit_bytes(path, out);
}

}  // namespace wearmap::io
