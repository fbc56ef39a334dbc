// A VLP-16 capture as a stream of sweeps: pcap records -> data packets -> SweepSplitter.
#include <algorithm>
#include <iostream>

#include "pcap_reader.hpp"
#include "velodyne_position.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/velodyne.hpp"

namespace wearmap {

std::vector<std::string> PcapStats::warnings() const {
  std::vector<std::string> w;
  if (truncated)
    w.push_back("skipped " + std::to_string(truncated) + " truncated record(s)" +
                (end_message.empty() ? std::string() : " (" + end_message + ")"));
  if (other_packets)
    w.push_back("skipped " + std::to_string(other_packets) + " non-Velodyne record(s) (other protocols, ports or sizes" +
                (malformed ? ", " + std::to_string(malformed) + " with bad block flags" : std::string()) + ")");
  if (mixed_return_modes) w.push_back("the return mode changes within the capture");
  if (partial_sweeps_dropped)
    w.push_back("dropped " + std::to_string(partial_sweeps_dropped) +
                " partial rotation(s) at the capture's ends (wearmap decode --keep-partial keeps them)");
  return w;
}

struct Vlp16PcapStream::Impl {
  Impl(const std::filesystem::path& p, const PcapOptions& o)
      : reader(p), options(o), sweeps(o.velodyne.split_azimuth_deg, o.keep_partial) {}

  // Reads records until a sweep is ready or the capture ends.
  void pump() {
    detail::UdpDatagram dg;
    detail::RecordKind kind;
    while (!sweeps.ready() && !eof) {
      if (!reader.next(dg, kind)) {
        eof = true;
        sweeps.finish();
        break;
      }
      ++stats.records;
      if (kind == detail::RecordKind::Truncated) {
        ++stats.truncated;
        if (reader.ended_inside_record()) stats.end_message = reader.end_message();
        continue;
      }
      if (kind != detail::RecordKind::Udp) {
        ++stats.other_packets;
        continue;
      }
      if (dg.dst_port == options.position_port && dg.size == kVelodynePositionBytes) {
        ++stats.position_packets;
        std::string nmea = detail::position_packet_nmea(dg.payload, dg.size);
        if (!nmea.empty()) {
          ++stats.nmea_sentences;
          stats.last_nmea = std::move(nmea);
        }
        continue;
      }
      if (dg.dst_port != options.port && dg.size == kVelodyneDataBytes &&
          std::find(options.sibling_ports.begin(), options.sibling_ports.end(), dg.dst_port) != options.sibling_ports.end())
        continue;
      if (dg.dst_port != options.port || dg.size != kVelodyneDataBytes) {
        ++stats.other_packets;
        continue;
      }
      try {
        decode_vlp16_packet(dg.payload, dg.size, options.velodyne, packet);
      } catch (const Error&) {
        ++stats.other_packets;
        ++stats.malformed;
        continue;
      }
      add_packet(dg.time);
    }
  }

  void add_packet(double pcap_time) {
    if (stats.data_packets == 0) {
      stats.first_time = pcap_time;
      stats.return_mode = packet.return_mode;
    } else {
      if (packet.return_mode != stats.return_mode) stats.mixed_return_modes = true;
      if (packet.toh_us < last_toh_us && last_toh_us - packet.toh_us > 1800e6) ++hours;
    }
    last_toh_us = packet.toh_us;
    stats.return_mode = packet.return_mode;
    stats.product_id = packet.product_id;
    stats.last_time = pcap_time;
    sweeps.add(packet, pcap_time);
    stats.lidar_span_s = (hours * 3600e6 + packet.toh_us - static_cast<double>(sweeps.anchor_toh_us())) * 1e-6;
    stats.no_return += packet.no_return;
    stats.points += packet.points.size();
    ++stats.data_packets;
  }

  detail::PcapReader reader;
  PcapOptions options;
  PacketSweeps sweeps;
  VelodynePacket packet;
  PcapStats stats;
  bool eof = false, reported = false;
  uint32_t last_toh_us = 0;
  double hours = 0;
};

Vlp16PcapStream::Vlp16PcapStream(const std::filesystem::path& pcap, const PcapOptions& options)
    : impl_(std::make_unique<Impl>(pcap, options)) {
  if (options.port <= 0 || options.port > 65535)
    throw usage_error("--port", "UDP port must be 1..65535, got " + std::to_string(options.port));
}

Vlp16PcapStream::~Vlp16PcapStream() = default;

const PcapStats& Vlp16PcapStream::stats() const { return impl_->stats; }

bool Vlp16PcapStream::next(Sweep& out) {
  Impl& m = *impl_;
  for (;;) {
    m.pump();
    // Lidar clock anchored at the first data packet's record time (see the header).
    const bool got = m.sweeps.next(out, m.reader.path().string() + " data");
    m.stats.sweeps = m.sweeps.sweeps();
    m.stats.partial_sweeps_dropped = m.sweeps.partial_dropped();
    if (got) return true;
    if (m.eof) break;  // (next() emptied the ready sweeps: only partial ones were left)
  }
  if (m.stats.data_packets == 0 && !m.reported) {
    m.reported = true;
    throw Error(m.reader.path().string(),
                "no VLP-16 data packets (1206-byte UDP payloads to port " + std::to_string(m.options.port) + ") in " +
                    std::to_string(m.stats.records) + " record(s)");
  }
  if (m.options.report_warnings && !m.reported)
    for (const auto& w : m.stats.warnings()) std::cerr << "wearmap: warning: " << m.reader.path().string() << ": " << w << "\n";
  m.reported = true;
  return false;
}

PcapSummary summarize_vlp16_pcap(const std::filesystem::path& pcap, const PcapOptions& options) {
  PcapOptions o = options;
  o.keep_partial = true;
  o.report_warnings = false;
  Vlp16PcapStream stream(pcap, o);
  PcapSummary s;
  Sweep sw;
  // With keep_partial every sweep is returned; only the first (it began with the capture) and the
  // last (it ended with it) can be partial, and both are, so the complete ones are 1 .. n-2.
  std::vector<double> starts;
  std::vector<size_t> sizes;
  while (stream.next(sw)) {
    starts.push_back(sw.t);
    sizes.push_back(sw.cloud.size());
  }
  const size_t n = starts.size();
  s.partial_sweeps = std::min<size_t>(n, 2);
  s.complete_sweeps = n - s.partial_sweeps;
  for (size_t k = 1; k + 1 < n; ++k) {
    s.min_points = k == 1 ? sizes[k] : std::min(s.min_points, sizes[k]);
    s.max_points = std::max(s.max_points, sizes[k]);
  }
  // Sweeps 1 .. n-1 began at a split crossing: (crossings - 1) rotations between the first and last.
  if (n >= 3 && starts[n - 1] > starts[1]) s.rotation_hz = static_cast<double>(n - 2) / (starts[n - 1] - starts[1]);
  s.stats = stream.stats();
  return s;
}

}  // namespace wearmap
