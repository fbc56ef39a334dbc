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

// The sweep layout of the simulator and most drivers, binary (array of structures): x y z as F4 or
// F8, optionally intensity F4, ring U2, time F8, nothing else. Decoded in one pass over the
// records, non-finite points skipped on the way: the same cloud assemble_cloud() builds from the
// same fields (six strided column passes, the ring through double and std::round, then a select),
// bit for bit (tested). -1 when the layout is another one.
struct FastLayout {
  int x = -1, y = -1, z = -1, intensity = -1, ring = -1, time = -1;  // byte offsets
  bool xyz_double = false;
};

bool fast_layout(const PcdHeader& h, FastLayout& L) {
  for (const auto& f : h.fields) {
    if (f.count != 1) return false;
    int* slot = nullptr;
    NumType want = NumType::f32;
    if (f.name == "x" || f.name == "y" || f.name == "z") {
      slot = f.name == "x" ? &L.x : f.name == "y" ? &L.y : &L.z;
      want = f.type == NumType::f64 ? NumType::f64 : NumType::f32;
      if (f.type == NumType::f64) L.xyz_double = true;
    } else if (f.name == "intensity") {
      slot = &L.intensity;
    } else if (f.name == "ring") {
      slot = &L.ring, want = NumType::u16;
    } else if (f.name == "time") {
      slot = &L.time, want = NumType::f64;
    } else {
      return false;
    }
    if (*slot >= 0 || f.type != want) return false;
    *slot = static_cast<int>(f.offset);
  }
  if (L.x < 0 || L.y < 0 || L.z < 0) return false;
  for (const auto& f : h.fields)  // x, y and z of one type
    if ((f.name == "x" || f.name == "y" || f.name == "z") && (f.type == NumType::f64) != L.xyz_double) return false;
  return true;
}

template <typename T>
T load_at(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// kAll: intensity, ring and time all present (the simulator's and most drivers' layout): the loop
// without a test per attribute and point.
template <typename XyzT, bool kAll>
PointCloud decode_layout(const FastLayout& L, const uint8_t* data, size_t n, size_t stride, size_t* dropped) {
  PointCloud c;
  const bool has_i = kAll || L.intensity >= 0, has_r = kAll || L.ring >= 0, has_t = kAll || L.time >= 0;
  c.xyz.resize(n);
  if (has_i) c.intensity.resize(n);
  if (has_r) c.ring.resize(n);
  if (has_t) c.time.resize(n);
  Eigen::Vector3d* xyz = c.xyz.data();
  float* in = c.intensity.data();
  uint16_t* ring = c.ring.data();
  double* time = c.time.data();
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* p = data + i * stride;
    const Eigen::Vector3d v(static_cast<double>(load_at<XyzT>(p + L.x)), static_cast<double>(load_at<XyzT>(p + L.y)),
                            static_cast<double>(load_at<XyzT>(p + L.z)));
    if (!v.allFinite()) continue;
    xyz[k] = v;
    if (has_i) in[k] = load_at<float>(p + L.intensity);
    if (has_r) ring[k] = load_at<uint16_t>(p + L.ring);
    if (has_t) time[k] = load_at<double>(p + L.time);
    ++k;
  }
  *dropped = n - k;
  c.xyz.resize(k);
  if (has_i) c.intensity.resize(k);
  if (has_r) c.ring.resize(k);
  if (has_t) c.time.resize(k);
  return c;
}

template <typename XyzT>
PointCloud decode_fast(const FastLayout& L, const uint8_t* data, size_t n, size_t stride, size_t* dropped) {
  return L.intensity >= 0 && L.ring >= 0 && L.time >= 0 ? decode_layout<XyzT, true>(L, data, n, stride, dropped)
                                                        : decode_layout<XyzT, false>(L, data, n, stride, dropped);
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
    FastLayout L;
    if (fast_layout(h, L))
      return L.xyz_double ? decode_fast<double>(L, data, h.points, h.point_size, &stats.dropped_nonfinite)
                          : decode_fast<float>(L, data, h.points, h.point_size, &stats.dropped_nonfinite);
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
