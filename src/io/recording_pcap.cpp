// A VLP-16 pcap as a Recording (kind "pcap") and its description for `wearmap info`.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "pcap_reader.hpp"
#include "recording_internal.hpp"
#include "velodyne_position.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/velodyne.hpp"

namespace wearmap::detail {

namespace {
PcapOptions pcap_options(const RecordingOptions& o) {
  PcapOptions p;
  p.port = o.pcap_port;
  p.velodyne.split_azimuth_deg = o.split_azimuth_deg;
  p.velodyne.returns = return_selection_from_string(o.return_mode);
  return p;
}

// Rotation rate from the first two split crossings (reads about two rotations); 0 if the capture
// has fewer. Also fails early, naming the file, when it holds no VLP-16 data.
double peek_rotation_hz(const std::filesystem::path& pcap, PcapOptions o) {
  o.keep_partial = true;
  Vlp16PcapStream s(pcap, o);
  Sweep sw;
  double t[3];
  int n = 0;
  while (n < 3 && s.next(sw)) t[n++] = sw.t;
  return n == 3 && t[2] > t[1] ? 1.0 / (t[2] - t[1]) : 0.0;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}
}  // namespace

namespace {
// The UDP ports the capture's Velodyne data packets go to (1206-byte payloads), in the order first
// seen, from its first `records` records.
std::vector<int> data_ports(const std::filesystem::path& pcap, size_t records) {
  PcapReader reader(pcap);
  UdpDatagram dg;
  RecordKind kind;
  std::vector<int> ports;
  for (size_t k = 0; k < records && reader.next(dg, kind); ++k)
    if (kind == RecordKind::Udp && dg.size == kVelodyneDataBytes &&
        std::find(ports.begin(), ports.end(), dg.dst_port) == ports.end())
      ports.push_back(dg.dst_port);
  return ports;
}
}  // namespace

Recording open_pcap_recording(const std::filesystem::path& pcap, const RecordingOptions& options) {
  Recording rec;
  rec.kind = "pcap";
  rec.source = pcap;
  rec.rig = options.rig_path ? read_rig(*options.rig_path) : default_rig();
  if (rec.rig.lidars.empty()) throw Error(options.rig_path->string(), "the rig has no lidar");
  // The data port of each rig lidar: its `port:`, else (the first) --port; a further lidar without
  // one takes the capture's only other data port, or is left out.
  std::vector<int> ports;
  for (const auto& l : rec.rig.lidars) ports.push_back(l.port ? l.port : 0);
  if (!ports[0]) ports[0] = options.pcap_port;
  if (rec.rig.lidars.size() > 1 && std::count(ports.begin(), ports.end(), 0) > 0) {
    std::vector<int> others;
    for (int p : data_ports(pcap, 20000))
      if (std::find(ports.begin(), ports.end(), p) == ports.end()) others.push_back(p);
    for (int& p : ports)
      if (!p && others.size() == 1) p = others[0], others.clear();
  }
  std::vector<LidarConfig> kept;
  std::vector<int> kept_ports;
  for (size_t i = 0; i < ports.size(); ++i) {
    if (!ports[i]) {
      rec.warnings.push_back(pcap.string() + ": rig lidar '" + rec.rig.lidars[i].name +
                             "' has no data port in the capture (give it a `port:` in rig.yaml); left out");
      continue;
    }
    kept.push_back(rec.rig.lidars[i]);
    kept_ports.push_back(ports[i]);
  }
  for (size_t i = 0; i < kept.size(); ++i) {
    PcapOptions po = pcap_options(options);
    po.port = kept_ports[i];
    for (int p : kept_ports)
      if (p != po.port) po.sibling_ports.push_back(p);
    const double rate = peek_rotation_hz(pcap, po);
    LidarConfig& lidar = kept[i];
    lidar.port = po.port;
    if (!options.rig_path && rate > 0) {
      lidar.rate_hz = std::round(rate * 10.0) / 10.0;
    } else if (rate > 0 && std::abs(rate - lidar.rate_hz) > 0.2 * lidar.rate_hz) {
      rec.warnings.push_back(pcap.string() + ": the sensor on port " + std::to_string(po.port) + " turns at " +
                             fixed(rate, 1) + " Hz, the rig says " + fixed(lidar.rate_hz, 1) + " Hz");
    }
    po.report_warnings = true;
    rec.lidars.push_back(std::make_unique<Vlp16PcapStream>(pcap, po));
  }
  rec.rig.lidars = kept;
  if (options.imu_path) rec.imu = read_imu_csv(*options.imu_path);
  return rec;
}

void describe_pcap(const std::filesystem::path& pcap, std::ostream& out) {
  const PcapSummary s = summarize_vlp16_pcap(pcap, PcapOptions{});
  const PcapStats& st = s.stats;
  char id[8];
  std::snprintf(id, sizeof id, "0x%02x", st.product_id);
  out << pcap.string() << ": Velodyne pcap\n"
      << "  records:           " << st.records << " (data " << st.data_packets << ", position " << st.position_packets
      << ", other " << st.other_packets << ", truncated " << st.truncated << ")\n"
      << "  product id:        " << id << " " << product_name(st.product_id) << " (decoded as VLP-16)\n"
      << "  return mode:       " << return_mode_name(st.return_mode) << (st.mixed_return_modes ? " (changes)" : "") << "\n"
      << "  rotation:          " << fixed(s.rotation_hz, 2) << " Hz (" << fixed(s.rotation_hz * 60.0, 0) << " rpm)\n"
      << "  sweeps:            " << s.complete_sweeps << " full rotations (" << s.min_points << "-" << s.max_points
      << " points), " << s.partial_sweeps << " partial at the ends\n"
      << "  points:            " << st.points << " (" << st.no_return << " returns without echo dropped)\n"
      << "  time span:         " << fixed(st.lidar_span_s, 3) << " s lidar clock; pcap records "
      << fixed(st.first_time, 6) << " .. " << fixed(st.last_time, 6) << " (s since epoch)\n";
  if (st.last_nmea.empty()) {
    out << "  NMEA:              none (position packets without GPS)\n";
  } else {
    out << "  NMEA:              " << st.nmea_sentences << " sentence(s), last: " << st.last_nmea << "\n";
    if (auto fix = parse_gprmc(st.last_nmea); fix && fix->valid)
      out << "  GPS fix:           lat " << fixed(fix->latitude_deg, 7) << " lon " << fixed(fix->longitude_deg, 7)
          << " date " << fix->year << "-" << fix->month << "-" << fix->day << "\n";
  }
  for (const auto& w : st.warnings())
    if (w.find("partial rotation") == std::string::npos) out << "  warning:           " << w << "\n";
}

}  // namespace wearmap::detail
