// LAS reader: versions 1.0-1.4, point data formats 0-10 (xyz, intensity, GPS time, point source
// id, RGB). Records are read with the file's record length, so extra bytes are skipped.
#include <cstring>

#include "format_columns.hpp"
#include "format_las.hpp"
#include "format_readers.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::io {
namespace {
template <typename T>
T get(std::string_view b, size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}
}  // namespace

PointCloud read_las(const std::string& path, std::string_view bytes, ReadStats& stats) {
  if (bytes.size() < 4 || bytes.compare(0, 4, "LASF") != 0) throw Error(path + " byte 0", "no 'LASF' signature (not a LAS file)");
  if (bytes.size() < las::kHeader12) throw Error(path + " byte " + std::to_string(bytes.size()), "LAS header is truncated");
  const int major = get<uint8_t>(bytes, las::kVersionMajor), minor = get<uint8_t>(bytes, las::kVersionMinor);
  const size_t header_size = get<uint16_t>(bytes, las::kHeaderSize);
  const size_t data_at = get<uint32_t>(bytes, las::kOffsetToPoints);
  const uint8_t raw_format = get<uint8_t>(bytes, las::kFormat);
  const size_t rec = get<uint16_t>(bytes, las::kRecordLen);
  if (major != 1 || minor > 4) throw Error(path + " byte 24", "unsupported LAS version " + std::to_string(major) + "." + std::to_string(minor));
  if (raw_format & 0xc0) throw Error(path + " byte 104", "LAZ-compressed point data is not supported (decompress with laszip first)");
  const int format = raw_format;
  if (format > 10) throw Error(path + " byte 104", "unknown point data format " + std::to_string(format));
  if (rec < las::kRecordLength[format])
    throw Error(path + " byte 105", "record length " + std::to_string(rec) + " is shorter than format " + std::to_string(format) +
                                        " needs (" + std::to_string(las::kRecordLength[format]) + ")");
  if (header_size < las::kHeader12 || header_size > bytes.size() || data_at < header_size)
    throw Error(path + " byte 94", "header size " + std::to_string(header_size) + " / offset to points " + std::to_string(data_at) + " are inconsistent");
  uint64_t n = get<uint32_t>(bytes, las::kLegacyCount);
  if (minor >= 4 && header_size >= las::kHeader14) {
    const uint64_t n14 = get<uint64_t>(bytes, las::kCount14);
    if (n14 != 0 || format >= 6) n = n14;
  }
  const size_t avail = data_at <= bytes.size() ? bytes.size() - data_at : 0;
  if (data_at > bytes.size() || n > avail / rec)
    throw Error(path + " byte " + std::to_string(bytes.size()),
                "point data is truncated: " + std::to_string(n) + " records of " + std::to_string(rec) + " bytes declared from byte " +
                    std::to_string(data_at) + ", the file has " + std::to_string(bytes.size()));

  // The OGC WKT VLR, if any, among the VLRs between the header and the points (a damaged VLR list
  // only loses the CRS: the points do not depend on it).
  const uint32_t vlrs = get<uint32_t>(bytes, las::kNumVlrs);
  for (size_t at = header_size, k = 0; k < vlrs && at + las::kVlrHeader <= data_at; ++k) {
    const size_t len = get<uint16_t>(bytes, at + 20);
    if (at + las::kVlrHeader + len > data_at) break;
    if (bytes.compare(at + 2, 16, std::string("LASF_Projection\0", 16)) == 0 && get<uint16_t>(bytes, at + 18) == las::kWktRecordId) {
      std::string wkt(bytes.substr(at + las::kVlrHeader, len));
      while (!wkt.empty() && wkt.back() == '\0') wkt.pop_back();
      stats.crs_wkt = wkt;
    }
    at += las::kVlrHeader + len;
  }
  stats.encoding = "LAS " + std::to_string(major) + "." + std::to_string(minor) + " point format " + std::to_string(format);
  stats.points_in_file = n;
  stats.width = n;
  const las::Layout L = las::layout(format);
  const uint8_t* base = reinterpret_cast<const uint8_t*>(bytes.data()) + data_at;
  std::vector<SourceColumn> cols;
  auto add = [&](const char* name, NumType t, size_t off, const char* file_name, double scale = 1, double offset = 0) {
    SourceColumn c;
    c.name = name;
    c.type = t;
    c.base = base + off;
    c.stride = rec;
    c.scale = scale;
    c.offset = offset;
    cols.push_back(c);
    stats.fields.push_back({file_name, pcd_type_name(t), 1});
  };
  const char* axes[] = {"x", "y", "z"};
  const char* file_axes[] = {"X", "Y", "Z"};
  for (int k = 0; k < 3; ++k) {
    const double scale = get<double>(bytes, las::kScale + 8 * k), offset = get<double>(bytes, las::kOffset + 8 * k);
    if (!(scale > 0) && !(scale < 0)) throw Error(path + " byte " + std::to_string(las::kScale + 8 * k), "coordinate scale is 0 or not finite");
    add(axes[k], NumType::i32, 4 * k, file_axes[k], scale, offset);
  }
  add("intensity", NumType::u16, L.intensity, "intensity");
  if (L.gps_time >= 0) add("time", NumType::f64, L.gps_time, "gps_time");
  add("sweep", NumType::u16, L.point_source, "point_source_id");
  if (L.rgb >= 0) {
    add("red", NumType::u16, L.rgb, "red");
    add("green", NumType::u16, L.rgb + 2, "green");
    add("blue", NumType::u16, L.rgb + 4, "blue");
  }
  return assemble_cloud(cols, n, path, &stats.dropped_nonfinite);
}

}  // namespace wearmap::io
