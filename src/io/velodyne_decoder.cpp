// VLP-16 data packet -> points (VLP-16 user manual ch. 9, and VeloView's VLP-16 interpreter for
// the azimuth of the second firing sequence).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "wearmap/core/error.hpp"
#include "wearmap/io/velodyne.hpp"

namespace wearmap {

namespace {
constexpr double kElevationDeg[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
constexpr double kPi = 3.14159265358979323846;
constexpr double kDistanceUnitM = 0.002;
constexpr int kBlocks = 12;
constexpr size_t kBlockBytes = 100;

uint16_t u16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }

struct ElevationTable {
  double cos_el[16], sin_el[16];
  ElevationTable() {
    for (int l = 0; l < 16; ++l) {
      cos_el[l] = std::cos(kElevationDeg[l] * kPi / 180.0);
      sin_el[l] = std::sin(kElevationDeg[l] * kPi / 180.0);
    }
  }
};
const ElevationTable& elevations() {
  static const ElevationTable table;
  return table;
}

// Median of the azimuth steps between consecutive firing groups (wrap-aware, 0.01 deg), as
// VeloView does: robust to one odd block and defined for the packet's last group too.
double median_step(const std::array<uint16_t, 12>& az, int stride) {
  int steps[12];
  int n = 0;
  for (int b = 0; b + stride < kBlocks; b += stride)
    steps[n++] = (36000 + 18000 + az[b + stride] - az[b]) % 36000 - 18000;
  std::sort(steps, steps + n);
  return steps[n / 2];
}
}  // namespace

double vlp16_elevation_deg(int laser) { return kElevationDeg[laser & 15]; }

uint16_t vlp16_ring(int laser) {
  // Lasers alternate below / above the horizon: even ids are the lower half in order.
  laser &= 15;
  return static_cast<uint16_t>(laser % 2 == 0 ? laser / 2 : 8 + laser / 2);
}

ReturnSelection return_selection_from_string(const std::string& name) {
  if (name == "strongest") return ReturnSelection::Strongest;
  if (name == "last") return ReturnSelection::Last;
  if (name == "dual") return ReturnSelection::Dual;
  throw usage_error("--return", "unknown return selection '" + name + "' (strongest, last, dual)");
}

std::string to_string(ReturnSelection s) {
  switch (s) {
    case ReturnSelection::Strongest: return "strongest";
    case ReturnSelection::Last: return "last";
    case ReturnSelection::Dual: return "dual";
  }
  return "?";
}

VelodyneFrame velodyne_frame_from_string(const std::string& name) {
  if (name == "ros") return VelodyneFrame::Ros;
  if (name == "veloview") return VelodyneFrame::VeloView;
  throw usage_error("--frame", "unknown frame '" + name + "' (ros, veloview)");
}

std::string return_mode_name(uint8_t mode) {
  switch (mode) {
    case 0x37: return "strongest";
    case 0x38: return "last";
    case 0x39: return "dual";
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "unknown (0x%02x)", mode);
  return buf;
}

std::string product_name(uint8_t id) {
  switch (id) {
    case 0x21: return "HDL-32E id (also reported by early VLP-16 firmware)";
    case 0x22: return "VLP-16";
    case 0x24: return "Puck Hi-Res";
    case 0x28: return "VLP-32C";
    case 0x31: return "Velarray";
    case 0xa1: return "VLS-128";
  }
  return "unknown";
}

void decode_vlp16_packet(const uint8_t* data, size_t size, const VelodyneConfig& config, VelodynePacket& out) {
  if (size != kVelodyneDataBytes)
    throw Error("", "data packet of " + std::to_string(size) + " bytes (a VLP-16 data packet has 1206)");
  out.points.clear();
  out.no_return = 0;
  for (int b = 0; b < kBlocks; ++b) {
    const uint8_t* blk = data + b * kBlockBytes;
    if (blk[0] != 0xFF || blk[1] != 0xEE)
      throw Error("", "block " + std::to_string(b) + " does not start with the flag 0xFFEE");
    out.azimuth[b] = u16(blk + 2);
    // 36000 (= 360.00 deg) occurs in real captures just before the wrap; more is corrupt.
    if (out.azimuth[b] > 36000)
      throw Error("", "block " + std::to_string(b) + " has azimuth " + std::to_string(out.azimuth[b]) + " (> 36000)");
  }
  std::memcpy(&out.toh_us, data + kBlocks * kBlockBytes, 4);  // little-endian hosts (x86, ARM)
  out.return_mode = data[1204];
  out.product_id = data[1205];
  const bool dual = out.return_mode == 0x39;
  const int stride = dual ? 2 : 1;
  const double step = median_step(out.azimuth, stride);  // 0.01 deg per firing group (110.592 us)
  const double group_us = 2 * kVlp16SequenceUs;
  const ElevationTable& el = elevations();
  const bool ros = config.frame == VelodyneFrame::Ros;
  const uint16_t min_raw = static_cast<uint16_t>(std::min(65535.0, std::ceil(config.min_range_m / kDistanceUnitM)));
  out.points.reserve(kBlocks * 32);

  auto emit = [&](int b, int channel, const uint8_t* ret) {
    const uint16_t raw = u16(ret);
    if (raw == 0 || raw < min_raw) {
      ++out.no_return;
      return;
    }
    const int laser = channel & 15, seq = channel >> 4;
    const double in_group_us = seq * kVlp16SequenceUs + laser * kVlp16LaserPeriodUs;
    const double frac = config.per_laser_azimuth ? in_group_us / group_us : 0.5 * seq;
    double az = (out.azimuth[b] + step * frac) * (kPi / 18000.0);
    const double r = raw * kDistanceUnitM;
    const double xy = r * el.cos_el[laser];
    VelodynePoint p;
    const double s = std::sin(az), c = std::cos(az);
    p.xyz = ros ? Eigen::Vector3d(xy * c, -xy * s, r * el.sin_el[laser])
                : Eigen::Vector3d(xy * s, xy * c, r * el.sin_el[laser]);
    p.intensity = ret[2];
    p.laser = static_cast<uint8_t>(laser);
    p.ring = vlp16_ring(laser);
    p.block = static_cast<uint8_t>(b);
    p.offset_us = (b / stride) * group_us + in_group_us;
    out.points.push_back(p);
  };

  for (int b = 0; b < kBlocks; b += stride) {
    const uint8_t* rets = data + b * kBlockBytes + 4;
    for (int ch = 0; ch < 32; ++ch) {
      const uint8_t* r0 = rets + 3 * ch;
      if (!dual) {
        emit(b, ch, r0);
        continue;
      }
      // Dual: block b = last return, b + 1 = strongest, or the second strongest when the last
      // return is also the strongest (then it is the weaker of the two). Both blocks of a pair
      // have the same azimuth; points are labelled with the pair's first block.
      const uint8_t* r1 = data + (b + 1) * kBlockBytes + 4 + 3 * ch;
      const bool same = u16(r0) == u16(r1) && r0[2] == r1[2];
      switch (config.returns) {
        case ReturnSelection::Last: emit(b, ch, r0); break;
        case ReturnSelection::Strongest: {
          const bool use_second = u16(r0) == 0 || (u16(r1) != 0 && r1[2] > r0[2]);
          if (use_second) emit(b, ch, r1);
          else emit(b, ch, r0);
          break;
        }
        case ReturnSelection::Dual:
          emit(b, ch, r0);
          if (!same) emit(b, ch, r1);
          break;
      }
    }
  }
}

}  // namespace wearmap
