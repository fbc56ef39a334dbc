// PCD reader: ascii, binary (array of structures) and binary_compressed (LZF of the fields stored
// one after another). All three end as strided typed columns handed to assemble_cloud().
#include <cmath>
#include <cstring>
#include <limits>

#include "format_pcd.hpp"
#include "format_readers.hpp"
#include "lzf.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::io {
namespace {

std::string at_byte(const std::string& path, size_t byte) { return path + " byte " + std::to_string(byte); }

size_t checked_bytes(const std::string& path, const PcdHeader& h) {
  if (h.point_size != 0 && h.points > std::numeric_limits<size_t>::max() / h.point_size)
    throw Error(path, "POINTS " + std::to_string(h.points) + " is too large");
  return h.points * h.point_size;
}

std::vector<uint8_t> parse_ascii(const std::string& path, std::string_view bytes, const PcdHeader& h) {
  size_t values_per_point = 0;
  for (const auto& f : h.fields) values_per_point += f.count;
  std::vector<uint8_t> aos;
  aos.resize(checked_bytes(path, h));
  std::vector<std::string_view> tok;
  size_t pos = h.data_offset, point = 0;
  int line_no = h.data_line;
  while (pos < bytes.size()) {
    size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    std::string_view line(bytes.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    split_ws(line, tok);
    if (tok.empty()) continue;
    const std::string where = path + ":" + std::to_string(line_no);
    if (point >= h.points) throw Error(where, "more data lines than the header's POINTS " + std::to_string(h.points));
    if (tok.size() != values_per_point)
      throw Error(where, "expected " + std::to_string(values_per_point) + " values, found " + std::to_string(tok.size()));
    uint8_t* dst = aos.data() + point * h.point_size;
    size_t k = 0;
    for (const auto& f : h.fields) {
      for (int c = 0; c < f.count; ++c, ++k) {
        if (!store_text_value(tok[k], f.type, dst + f.offset + c * size_of(f.type)))
          throw Error(where, "field '" + f.name + "': '" + std::string(tok[k]) + "' is not a valid " +
                                 pcd_type_name(f.type) + " value");
      }
    }
    ++point;
  }
  if (point != h.points)
    throw Error(path + ":" + std::to_string(line_no), "data has " + std::to_string(point) +
                                                          " points, the header declares " + std::to_string(h.points));
  return aos;
}

uint32_t u32_at(std::string_view bytes, size_t at) {
  uint32_t v;
  std::memcpy(&v, bytes.data() + at, 4);
  return v;
}

}  // namespace

PointCloud read_pcd(const std::string& path, std::string_view bytes, ReadStats& stats) {
  const PcdHeader h = parse_pcd_header(path, bytes);
  stats.encoding = h.data;
  stats.points_in_file = h.points;
  stats.width = h.width;
  stats.height = h.height;
  for (const auto& f : h.fields) stats.fields.push_back({f.name, pcd_type_name(f.type), f.count});

  const size_t need = checked_bytes(path, h);
  const size_t avail = bytes.size() - h.data_offset;
  const uint8_t* data = reinterpret_cast<const uint8_t*>(bytes.data()) + h.data_offset;
  std::vector<uint8_t> buffer;
  bool field_major = false;  // binary_compressed: all values of a field, then the next field
  if (h.data == "ascii") {
    buffer = parse_ascii(path, bytes, h);
    data = buffer.data();
  } else if (h.data == "binary") {
    if (avail < need)
      throw Error(at_byte(path, bytes.size()), "binary data is truncated: " + std::to_string(h.points) + " points of " +
                                                   std::to_string(h.point_size) + " bytes need " + std::to_string(need) +
                                                   " bytes, the file has " + std::to_string(avail) + " after the header");
  } else if (h.points > 0 || avail >= 8) {
    if (avail < 8) throw Error(at_byte(path, bytes.size()), "binary_compressed data is truncated (no size words)");
    const uint32_t comp = u32_at(bytes, h.data_offset), raw = u32_at(bytes, h.data_offset + 4);
    if (raw != need)
      throw Error(at_byte(path, h.data_offset + 4), "binary_compressed uncompressed size " + std::to_string(raw) +
                                                        " differs from POINTS x point size = " + std::to_string(need));
    if (comp > avail - 8)
      throw Error(at_byte(path, h.data_offset), "binary_compressed data is truncated: " + std::to_string(comp) +
                                                    " compressed bytes declared, " + std::to_string(avail - 8) + " present");
    if (need > 0 && comp == 0) throw Error(at_byte(path, h.data_offset), "binary_compressed size is 0 for a non-empty cloud");
    // Decode into a per-thread buffer reused across reads (sweep after sweep): first-touch page
    // faults on a fresh buffer cost more than the LZF decoding itself. Big clouds get their own.
    thread_local std::vector<uint8_t> scratch;
    std::vector<uint8_t>& out = need <= (size_t{256} << 20) ? scratch : buffer;
    if (out.size() < need) out.resize(need);
    std::string why;
    if (!lzf_decompress(data + 8, comp, out.data(), need, &why))
      throw Error(path, why + " (data starts at file byte " + std::to_string(h.data_offset + 8) + ")");
    data = out.data();
    field_major = true;
  }

  std::vector<SourceColumn> cols;
  for (const auto& f : h.fields) {
    SourceColumn c;
    c.name = f.name;
    c.type = f.type;
    c.count = f.count;
    c.base = data + (field_major ? h.points * f.offset : f.offset);
    c.stride = field_major ? f.bytes() : h.point_size;
    cols.push_back(std::move(c));
  }
  return assemble_cloud(cols, h.points, path, &stats.dropped_nonfinite);
}

}  // namespace wearmap::io
