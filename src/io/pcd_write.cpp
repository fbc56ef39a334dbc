// PCD writer in PCL's layout: VERSION 0.7 header, DATA ascii / binary / binary_compressed.
// x y z are F4 unless a coordinate exceeds 1e5 m (then F8: PCL tools read both).
#include <cstring>
#include <limits>

#include "format_pcd.hpp"
#include "format_readers.hpp"
#include "lzf.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::io {

void write_pcd(const std::string& path, const PointCloud& cloud, const WriteOptions& options) {
  const std::string enc = options.encoding.empty() ? "binary" : options.encoding;
  if (enc != "ascii" && enc != "binary" && enc != "binary_compressed")
    throw usage_error("--encoding", "PCD encoding '" + enc + "' is not ascii, binary or binary_compressed");
  const bool f8 = options.xyz_double || needs_double_xyz(cloud);
  const std::vector<OutColumn> cols = standard_columns(cloud, f8 ? NumType::f64 : NumType::f32);
  const size_t n = cloud.size();

  std::string out = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const auto& c : cols) out += " " + c.name;
  out += "\nSIZE";
  for (const auto& c : cols) (out += ' ') += std::to_string(size_of(c.type));
  out += "\nTYPE";
  for (const auto& c : cols) (out += ' ') += pcd_type_name(c.type).substr(0, 1);
  out += "\nCOUNT";
  for (size_t k = 0; k < cols.size(); ++k) out += " 1";
  out += "\nWIDTH " + std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
         "\nDATA " + enc + "\n";

  std::vector<size_t> offsets;
  size_t point_size = 0;
  for (const auto& c : cols) {
    offsets.push_back(point_size);
    point_size += size_of(c.type);
  }
  if (enc == "ascii") {
    out.reserve(out.size() + n * cols.size() * 12);
    for (size_t i = 0; i < n; ++i) {
      for (size_t k = 0; k < cols.size(); ++k) {
        if (k) out += ' ';
        double v = column_value(cloud, cols[k], i);
        if (cols[k].packed_bits && cols[k].type == NumType::f32) {  // PCL prints packed rgb as its float
          const uint32_t bits = static_cast<uint32_t>(v);
          float f;
          std::memcpy(&f, &bits, 4);
          v = f;
        }
        append_number(out, v, cols[k].type);
      }
      out += '\n';
    }
  } else {
    std::vector<uint8_t> data(n * point_size);
    for (size_t k = 0; k < cols.size(); ++k) {
      if (enc == "binary") encode_column(cloud, cols[k], data.data() + offsets[k], point_size);
      else encode_column(cloud, cols[k], data.data() + n * offsets[k], size_of(cols[k].type));
    }
    if (enc == "binary") {
      out.append(reinterpret_cast<const char*>(data.data()), data.size());
    } else {
      const std::vector<uint8_t> comp = lzf_compress(data.data(), data.size());
      if (data.size() > std::numeric_limits<uint32_t>::max())
        throw Error(path, "cloud too large for PCD binary_compressed (4 GiB of point data)");
      const uint32_t sizes[2] = {static_cast<uint32_t>(comp.size()), static_cast<uint32_t>(data.size())};
      out.append(reinterpret_cast<const char*>(sizes), 8);
      out.append(reinterpret_cast<const char*>(comp.data()), comp.size());
    }
  }
  commit_bytes(path, out);
}

}  // namespace wearmap::io
