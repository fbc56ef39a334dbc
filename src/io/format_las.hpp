#pragma once
// Internal: ASPRS LAS point record layouts (LAS 1.4 R15, tables 7-17). All values little-endian.
#include <cstddef>

namespace wearmap::io::las {

constexpr size_t kHeader12 = 227;  // LAS 1.2 public header block
constexpr size_t kHeader14 = 375;  // LAS 1.4 public header block

// Minimum record length of point data formats 0..10.
constexpr size_t kRecordLength[11] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

struct Layout {
  size_t intensity = 12;
  size_t point_source = 18;
  int gps_time = -1;  // byte offset, -1 when the format has no GPS time
  int rgb = -1;       // byte offset of red (green, blue follow), -1 when none
};

inline Layout layout(int format) {
  Layout l;
  if (format >= 6) {
    l.point_source = 20;
    l.gps_time = 22;
    if (format == 7 || format == 8 || format == 10) l.rgb = 30;
  } else {
    if (format == 1 || format == 3 || format == 4 || format == 5) l.gps_time = 20;
    if (format == 2) l.rgb = 20;
    if (format == 3 || format == 5) l.rgb = 28;
  }
  return l;
}

// Header offsets shared by 1.2 and 1.4.
constexpr size_t kVersionMajor = 24, kVersionMinor = 25, kHeaderSize = 94, kOffsetToPoints = 96,
                 kNumVlrs = 100, kFormat = 104, kRecordLen = 105, kLegacyCount = 107, kLegacyByReturn = 111,
                 kScale = 131, kOffset = 155, kBounds = 179, kCount14 = 247, kByReturn14 = 255;
// Variable length records: a 54-byte header (user id "LASF_Projection", record id 2112: OGC WKT).
constexpr size_t kVlrHeader = 54;
constexpr uint16_t kWktRecordId = 2112;

}  // namespace wearmap::io::las
