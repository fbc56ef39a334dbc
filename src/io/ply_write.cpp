// PLY writer: the standard header CloudCompare / MeshLab / Open3D read ('element vertex N',
// 'property float x' or double), body binary_little_endian (default) or ascii.
// Streamed: the body is encoded kChunkPoints at a time and written as it goes (no whole-file copy
// of a multi-million-point map in memory); a ChunkedCloud on disk is read chunk by chunk.
#include <algorithm>

#include "format_columns.hpp"
#include "format_readers.hpp"
#include "wearmap/core/atomic_file.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::io {
namespace {
const char* ply_name(NumType t) {
  static const char* names[] = {"char", "uchar", "short", "ushort", "int", "uint", "int", "uint", "float", "double"};
  return names[static_cast<int>(t)];
}

constexpr size_t kChunkPoints = size_t{1} << 15;

// Points [b, e) of c as a cloud of their own (the column encoders take a whole cloud); dst's
// buffers are reused from chunk to chunk.
void slice(const PointCloud& c, size_t b, size_t e, PointCloud& dst) {
  auto part = [b, e](const auto& src, auto& out) {
    if (src.empty()) out.clear();
    else out.assign(src.begin() + static_cast<std::ptrdiff_t>(b), src.begin() + static_cast<std::ptrdiff_t>(e));
  };
  part(c.xyz, dst.xyz);
  part(c.intensity, dst.intensity);
  part(c.ring, dst.ring);
  part(c.time, dst.time);
  part(c.sweep, dst.sweep);
  dst.extra.resize(c.extra.size());
  for (size_t k = 0; k < c.extra.size(); ++k) {
    dst.extra[k].name = c.extra[k].name;
    part(c.extra[k].values, dst.extra[k].values);
  }
}
}  // namespace

void write_ply(const std::string& path, const ChunkedCloud& cloud, const WriteOptions& options) {
  std::string enc = options.encoding.empty() ? "binary_little_endian" : options.encoding;
  if (enc == "binary") enc = "binary_little_endian";
  if (enc != "ascii" && enc != "binary_little_endian")
    throw usage_error("--encoding", "PLY encoding '" + enc + "' is not ascii or binary_little_endian");
  const bool f8 = options.xyz_double || needs_double_xyz(cloud.bounds());
  std::vector<OutColumn> cols = standard_columns(cloud.prototype(), f8 ? NumType::f64 : NumType::f32);
  for (auto& c : cols)
    if (c.packed_bits) c.type = NumType::u32;  // PLY has no packed-float convention: plain uint
  const size_t n = cloud.size();
  std::string out = "ply\nformat " + enc + " 1.0\ncomment written by wearmap\n";
  if (!options.crs_label.empty()) out += "comment crs " + options.crs_label + "\n";
  out += "element vertex " + std::to_string(n) + "\n";
  size_t rec = 0;
  std::vector<size_t> offsets;
  for (const auto& c : cols) {
    out += std::string("property ") + ply_name(c.type) + " " + c.name + "\n";
    offsets.push_back(rec);
    rec += size_of(c.type);
  }
  out += "end_header\n";
  AtomicFile file(path);
  std::ostream& os = file.stream();
  const auto flush = [&os](const std::string& bytes) { os.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); };
  flush(out);
  out.clear();
  PointCloud part;
  std::vector<uint8_t> body;
  cloud.for_each_chunk([&](const PointCloud& chunk) {
    const size_t m = chunk.size();
    if (enc == "ascii") {
      for (size_t i = 0; i < m; ++i) {
        if (i % kChunkPoints == 0) flush(out), out.clear();
        for (size_t k = 0; k < cols.size(); ++k) {
          if (k) out += ' ';
          append_number(out, column_value(chunk, cols[k], i), cols[k].type);
        }
        out += '\n';
      }
      flush(out), out.clear();
      return;
    }
    for (size_t b = 0; b < m; b += kChunkPoints) {
      const size_t e = std::min(m, b + kChunkPoints);
      slice(chunk, b, e, part);
      body.resize((e - b) * rec);
      for (size_t k = 0; k < cols.size(); ++k) encode_column(part, cols[k], body.data() + offsets[k], rec);
      os.write(reinterpret_cast<const char*>(body.data()), static_cast<std::streamsize>(body.size()));
    }
  });
  file.commit();
}

}  // namespace wearmap::io
