// NMEA in Velodyne position packets.
#include "velodyne_position.hpp"

#include <algorithm>
#include <cstdlib>
#include <vector>

namespace wearmap::detail {

namespace {
constexpr size_t kNmeaOffset = 206;
constexpr size_t kNmeaMaxBytes = 128;

std::vector<std::string> split_fields(const std::string& s) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == ',') out.emplace_back();
    else out.back() += c;
  }
  return out;
}

bool to_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

// ddmm.mmmm (latitude) or dddmm.mmmm (longitude) -> degrees.
bool nmea_angle(const std::string& value, const std::string& hemisphere, double& deg) {
  double v = 0;
  if (!to_double(value, v)) return false;
  const double whole = static_cast<int>(v / 100.0);
  deg = whole + (v - whole * 100.0) / 60.0;
  if (hemisphere == "S" || hemisphere == "W") deg = -deg;
  else if (hemisphere != "N" && hemisphere != "E") return false;
  return true;
}
}  // namespace

std::string position_packet_nmea(const uint8_t* payload, size_t size) {
  if (size <= kNmeaOffset) return "";
  const size_t end = std::min(size, kNmeaOffset + kNmeaMaxBytes);
  if (payload[kNmeaOffset] != '$') return "";
  std::string s;
  for (size_t i = kNmeaOffset; i < end; ++i) {
    const char c = static_cast<char>(payload[i]);
    if (c == '\0' || c == '\r' || c == '\n') break;
    if (c < 32 || c > 126) return "";  // not text: no sentence
    s += c;
  }
  return s;
}

std::optional<GprmcFix> parse_gprmc(const std::string& sentence) {
  if (sentence.size() < 7 || sentence[0] != '$' || sentence.compare(3, 3, "RMC") != 0) return std::nullopt;
  std::string body = sentence.substr(1);
  const size_t star = body.find('*');
  if (star != std::string::npos) {
    unsigned sum = 0;
    for (size_t i = 0; i < star; ++i) sum ^= static_cast<unsigned char>(body[i]);
    const unsigned given = static_cast<unsigned>(std::strtoul(body.substr(star + 1, 2).c_str(), nullptr, 16));
    if (given != sum) return std::nullopt;
    body.resize(star);
  }
  const auto f = split_fields(body);
  if (f.size() < 10) return std::nullopt;
  GprmcFix fix;
  double hms = 0;
  if (!to_double(f[1], hms)) return std::nullopt;
  const int hh = static_cast<int>(hms / 10000), mm = static_cast<int>(hms / 100) % 100;
  fix.utc_seconds_of_day = hh * 3600.0 + mm * 60.0 + (hms - hh * 10000.0 - mm * 100.0);
  fix.valid = f[2] == "A";
  if (!nmea_angle(f[3], f[4], fix.latitude_deg) || !nmea_angle(f[5], f[6], fix.longitude_deg)) {
    if (fix.valid) return std::nullopt;  // a valid fix must carry a position
  }
  if (f[9].size() == 6) {
    const int ddmmyy = std::atoi(f[9].c_str());
    fix.day = ddmmyy / 10000;
    fix.month = ddmmyy / 100 % 100;
    fix.year = 2000 + ddmmyy % 100;
  }
  return fix;
}

}  // namespace wearmap::detail
