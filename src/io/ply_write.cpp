// PLY writer: the standard header CloudCompare / MeshLab / Open3D read ('element vertex N',
// 'property float x' or double), body binary_little_endian (default) or ascii.
#include "format_columns.hpp"
#include "format_readers.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::io {
namespace {
const char* ply_name(NumType t) {
  static const char* names[] = {"char", "uchar", "short", "ushort", "int", "uint", "int", "uint", "float", "double"};
  return names[static_cast<int>(t)];
}
}  // namespace

void write_ply(const std::string& path, const PointCloud& cloud, const WriteOptions& options) {
  std::string enc = options.encoding.empty() ? "binary_little_endian" : options.encoding;
  if (enc == "binary") enc = "binary_little_endian";
  if (enc != "ascii" && enc != "binary_little_endian")
    throw usage_error("--encoding", "PLY encoding '" + enc + "' is not ascii or binary_little_endian");
  const bool f8 = options.xyz_double || needs_double_xyz(cloud);
  std::vector<OutColumn> cols = standard_columns(cloud, f8 ? NumType::f64 : NumType::f32);
  for (auto& c : cols)
    if (c.packed_bits) c.type = NumType::u32;  // PLY has no packed-float convention: plain uint
  const size_t n = cloud.size();
  std::string out = "ply\nformat " + enc + " 1.0\ncomment written by wearmap\nelement vertex " + std::to_string(n) + "\n";
  size_t rec = 0;
  std::vector<size_t> offsets;
  for (const auto& c : cols) {
    out += std::string("property ") + ply_name(c.type) + " " + c.name + "\n";
    offsets.push_back(rec);
    rec += size_of(c.type);
  }
  out += "end_header\n";
  if (enc == "ascii") {
    for (size_t i = 0; i < n; ++i) {
      for (size_t k = 0; k < cols.size(); ++k) {
        if (k) out += ' ';
        append_number(out, column_value(cloud, cols[k], i), cols[k].type);
      }
      out += '\n';
    }
  } else {
    const size_t head = out.size();
    out.resize(head + n * rec);
    uint8_t* base = reinterpret_cast<uint8_t*>(out.data()) + head;
    for (size_t k = 0; k < cols.size(); ++k) encode_column(cloud, cols[k], base + offsets[k], rec);
  }
  commit_bytes(path, out);
}

}  // namespace wearmap::io
