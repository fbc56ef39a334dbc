#pragma once
// Internal: the NMEA sentence of a Velodyne position packet (512-byte payload on port 8308; VLP-16
// manual 9.3.2: the sentence from the GPS receiver starts at byte 206, up to 128 bytes).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace wearmap::detail {

// The sentence ("$GPRMC,...") without line end, or "" when the packet carries none (no GPS).
std::string position_packet_nmea(const uint8_t* payload, size_t size);

struct GprmcFix {
  bool valid = false;          // status 'A'
  double utc_seconds_of_day = 0.0;
  int year = 0, month = 0, day = 0;
  double latitude_deg = 0.0, longitude_deg = 0.0;  // + north / + east
};
// Decodes $GPRMC / $GNRMC (checksum verified when present); nullopt for other or broken sentences.
std::optional<GprmcFix> parse_gprmc(const std::string& sentence);

}  // namespace wearmap::detail
