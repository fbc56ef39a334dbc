// LAS writer: LAS 1.4 point formats 6 / 7 (default 6), or LAS 1.2 formats 1 / 3 for readers that
// predate 1.4. Coordinates are scaled integers X = round((x - offset) / scale); the default offset
// is floor(min) per axis so UTM-sized maps keep millimetres in an int32.
// Attribute mapping: GPS time = cloud.time (seconds, as stored), point source id = sweep (clamped
// to uint16), intensity = round(intensity) clamped to 0..65535 (not rescaled: VLP-16 0..255 stays
// 0..255), every point is return 1 of 1, classification 0 (never classified), RGB from extras
// red / green / blue when present, else 0.
// Streamed: the records are encoded into a buffer of kChunkPoints and written chunk by chunk, the
// header (its bounds are those of the stored values) is written last over the placeholder, so a
// map of millions of points needs no whole-file copy in memory; a ChunkedCloud on disk is read
// chunk by chunk (the offset comes from its bounds).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>

#include "format_columns.hpp"
#include "format_las.hpp"
#include "format_readers.hpp"
#include "wearmap/core/atomic_file.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/core/rounding.hpp"

namespace wearmap::io {
namespace {
template <typename T>
void put(std::string& b, size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof(T));
}
template <typename T>
void put_rec(uint8_t* p, size_t at, T v) {
  std::memcpy(p + at, &v, sizeof(T));
}
constexpr size_t kChunkPoints = size_t{1} << 15;
uint16_t u16_clamped(double v) {
  if (!(v > 0)) return 0;
  return v >= 65535.0 ? 65535 : static_cast<uint16_t>(round_half_away(v));
}
}  // namespace

void write_las(const std::string& path, const ChunkedCloud& cloud, const WriteOptions& options) {
  const int format = options.las_point_format;
  if (format != 1 && format != 3 && format != 6 && format != 7)
    throw usage_error("las_point_format", "LAS point format " + std::to_string(format) + " is not 1, 3, 6 or 7");
  const double scale = options.las_scale_m;
  if (!(scale > 0) || !std::isfinite(scale)) throw usage_error("las_scale_m", "LAS scale must be > 0");
  const bool v14 = format >= 6;
  const size_t header_only = v14 ? las::kHeader14 : las::kHeader12;
  // The CRS: one OGC WKT VLR after the header (null-terminated text). LAS 1.4 flags it in the
  // global encoding; 1.2 defines GeoTIFF keys instead, but readers (PDAL, LAStools) take the WKT.
  const std::string wkt = options.crs_wkt.empty() ? "" : options.crs_wkt + '\0';
  if (wkt.size() > 65535) throw Error(path, "the CRS WKT is longer than a LAS VLR holds (65535 bytes)");
  const size_t vlr = wkt.empty() ? 0 : las::kVlrHeader + wkt.size();
  const size_t header = header_only + vlr;
  const size_t rec = las::kRecordLength[format];
  const size_t n = cloud.size();
  if (!v14 && n > std::numeric_limits<uint32_t>::max())
    throw Error(path, "LAS 1.2 holds at most 2^32-1 points; use point format 6");

  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  if (options.las_offset) {
    offset = *options.las_offset;
  } else if (n > 0) {
    offset = cloud.bounds().min().array().floor().matrix();
    if (!offset.allFinite()) throw Error(path, "cloud has non-finite coordinates");
  }

  const las::Layout L = las::layout(format);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  AtomicFile file(path);
  std::ostream& os = file.stream();
  std::string out(header, '\0');
  os.write(out.data(), static_cast<std::streamsize>(header));  // placeholder, rewritten at the end
  // Zeroed once: every chunk writes the same fields of its records, the unused ones (classification,
  // ...) stay 0 (was a fill of the whole chunk per chunk: 160 MB of stores for the 65 s walk's map).
  std::vector<uint8_t> chunk(std::min(n, kChunkPoints) * rec, uint8_t{0});
  size_t base = 0;  // index of the source chunk's first point
  cloud.for_each_chunk([&](const PointCloud& part) {
    const ExtraField* rgb[3] = {part.find_extra("red"), part.find_extra("green"), part.find_extra("blue")};
    const size_t m = part.size();
    for (size_t c0 = 0; c0 < m; c0 += kChunkPoints) {
      const size_t c1 = std::min(m, c0 + kChunkPoints);
      for (size_t i = c0; i < c1; ++i) {
        uint8_t* r = chunk.data() + (i - c0) * rec;
        for (int k = 0; k < 3; ++k) {
          const double q = round_half_away((part.xyz[i][k] - offset[k]) / scale);
          if (!(q >= std::numeric_limits<int32_t>::min() && q <= std::numeric_limits<int32_t>::max()))
            throw Error(path, "point " + std::to_string(base + i) + ": coordinate " + std::to_string(part.xyz[i][k]) +
                                  " does not fit a LAS int32 with scale " + std::to_string(scale) + " and offset " +
                                  std::to_string(offset[k]) + " (use a larger scale or another offset)");
          put_rec(r, 4 * k, static_cast<int32_t>(q));
          const double stored = q * scale + offset[k];  // the header bounds describe the stored values
          lo[k] = std::min(lo[k], stored);
          hi[k] = std::max(hi[k], stored);
        }
        put_rec(r, L.intensity, part.has_intensity() ? u16_clamped(part.intensity[i]) : uint16_t{0});
        if (v14) put_rec(r, 14, uint8_t{0x11});  // return 1 of 1 (4 bits each)
        else put_rec(r, 14, uint8_t{0x09});      // return 1 of 1 (3 bits each)
        const uint16_t source = part.has_sweep() ? static_cast<uint16_t>(std::min<uint32_t>(part.sweep[i], 65535)) : 0;
        put_rec(r, L.point_source, source);
        put_rec(r, static_cast<size_t>(L.gps_time), part.has_time() ? part.time[i] : 0.0);
        if (L.rgb >= 0)
          for (int c = 0; c < 3; ++c)
            put_rec(r, static_cast<size_t>(L.rgb + 2 * c), rgb[c] ? u16_clamped(rgb[c]->values[i]) : uint16_t{0});
      }
      os.write(reinterpret_cast<const char*>(chunk.data()), static_cast<std::streamsize>((c1 - c0) * rec));
    }
    base += m;
  });
  if (n == 0) lo = hi = Eigen::Vector3d::Zero();

  std::memcpy(out.data(), "LASF", 4);
  put<uint16_t>(out, 6, v14 ? 0x10 : 0);  // global encoding bit 4: CRS (if any) as WKT, required for formats >= 6
  put<uint8_t>(out, las::kVersionMajor, 1);
  put<uint8_t>(out, las::kVersionMinor, v14 ? 4 : 2);
  std::memcpy(out.data() + 26, "OTHER", 5);           // system identifier
  std::memcpy(out.data() + 58, "wearmap 0.1.0", 13);  // generating software
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  put<uint16_t>(out, 90, static_cast<uint16_t>(utc.tm_yday + 1));
  put<uint16_t>(out, 92, static_cast<uint16_t>(utc.tm_year + 1900));
  put<uint16_t>(out, las::kHeaderSize, static_cast<uint16_t>(header_only));
  put<uint32_t>(out, las::kOffsetToPoints, static_cast<uint32_t>(header));
  put<uint32_t>(out, las::kNumVlrs, vlr ? 1 : 0);
  if (vlr) {
    const size_t at = header_only;  // reserved (2), user id (16), record id (2), length (2), description (32)
    std::memcpy(out.data() + at + 2, "LASF_Projection", 15);
    put<uint16_t>(out, at + 18, las::kWktRecordId);
    put<uint16_t>(out, at + 20, static_cast<uint16_t>(wkt.size()));
    std::memcpy(out.data() + at + 22, "OGC WKT", 7);
    std::memcpy(out.data() + at + las::kVlrHeader, wkt.data(), wkt.size());
  }
  put<uint8_t>(out, las::kFormat, static_cast<uint8_t>(format));
  put<uint16_t>(out, las::kRecordLen, static_cast<uint16_t>(rec));
  // LAS 1.4: the legacy counts must be 0 for formats 6-10 (readers use the 64-bit counts).
  put<uint32_t>(out, las::kLegacyCount, v14 ? 0 : static_cast<uint32_t>(n));
  put<uint32_t>(out, las::kLegacyByReturn, v14 ? 0 : static_cast<uint32_t>(n));
  for (int k = 0; k < 3; ++k) {
    put<double>(out, las::kScale + 8 * k, scale);
    put<double>(out, las::kOffset + 8 * k, offset[k]);
    put<double>(out, las::kBounds + 16 * k, hi[k]);
    put<double>(out, las::kBounds + 16 * k + 8, lo[k]);
  }
  if (v14) {
    put<uint64_t>(out, las::kCount14, n);
    put<uint64_t>(out, las::kByReturn14, n);
  }
  os.seekp(0);
  os.write(out.data(), static_cast<std::streamsize>(header));
  file.commit();
}

}  // namespace wearmap::io
