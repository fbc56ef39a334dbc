// `wearmap decode FILE.pcap|FILE.bag --out DIR`: a recording -> a dataset lidar folder (DATASET.md):
// one PCD per sweep (0.pcd 1.pcd ..., fields x y z intensity ring time) + times.txt. Written into
// a temporary folder renamed to DIR at the end, so a failure leaves no partial output.
#include <unistd.h>

#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/dataset.hpp"
#include "wearmap/io/recording.hpp"
#include "wearmap/io/velodyne.hpp"

namespace {
namespace fs = std::filesystem;

struct DecodeOptions {
  std::string input, out, returns = "strongest", frame = "ros", lidar_topic, imu_topic, imu_out;
  int port = 2368;
  double split_azimuth_deg = 0.0;
  bool keep_partial = false, per_laser_azimuth = false;
};

// Removes the temporary folder unless the output was committed.
struct TempDirGuard {
  fs::path path;
  bool keep = false;
  ~TempDirGuard() {
    std::error_code ec;
    if (!keep && !path.empty()) fs::remove_all(path, ec);
  }
};

std::string lower_ext(const fs::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

int run(const DecodeOptions& o) {
  using namespace wearmap;
  const fs::path input = o.input, out = o.out;
  const std::string ext = lower_ext(input);
  const bool pcap = ext == ".pcap" || ext == ".pcapng";
  if (!pcap && ext != ".bag") throw usage_error(o.input, "decode reads .pcap / .pcapng (VLP-16) or .bag (ROS1) files");
  std::error_code ec;
  if (fs::exists(out, ec) && !(fs::is_directory(out, ec) && fs::is_empty(out, ec)))
    throw Error(out.string(), "exists and is not an empty folder (remove it or choose another --out)");
  if (!fs::exists(input, ec)) throw Error(input.string(), "no such file");

  std::unique_ptr<Vlp16PcapStream> pcap_stream;
  Recording rec;
  SweepStream* stream = nullptr;
  if (pcap) {
    PcapOptions po;
    po.port = o.port;
    po.velodyne.split_azimuth_deg = o.split_azimuth_deg;
    po.velodyne.returns = return_selection_from_string(o.returns);
    po.velodyne.frame = velodyne_frame_from_string(o.frame);
    po.velodyne.per_laser_azimuth = o.per_laser_azimuth;
    po.keep_partial = o.keep_partial;
    pcap_stream = std::make_unique<Vlp16PcapStream>(input, po);
    stream = pcap_stream.get();
  } else {
    RecordingOptions ro;
    ro.lidar_topic = o.lidar_topic;
    ro.imu_topic = o.imu_topic;
    rec = open_recording(input, ro);
    for (const auto& w : rec.warnings) std::cerr << "wearmap: warning: " << w << "\n";
    stream = rec.lidars.at(0).get();
  }

  TempDirGuard tmp{fs::path(out.string() + ".tmp-" + std::to_string(::getpid()))};
  fs::remove_all(tmp.path, ec);
  fs::create_directories(tmp.path, ec);
  if (ec) throw Error(tmp.path.string(), "cannot create folder: " + ec.message());
  std::vector<double> times;
  size_t points = 0;
  Sweep sweep;
  while (stream->next(sweep)) {
    write_cloud(tmp.path / (std::to_string(times.size()) + ".pcd"), sweep.cloud);
    times.push_back(sweep.t);
    points += sweep.cloud.size();
  }
  if (times.empty())
    throw Error(input.string(), pcap ? "no complete rotation in the capture (--keep-partial writes partial ones)"
                                     : "no sweeps in the bag");
  write_times(tmp.path / "times.txt", times);
  if (!o.imu_out.empty()) {
    if (rec.imu.empty()) throw Error(input.string(), "no IMU samples to write to " + o.imu_out);
    write_imu_csv(o.imu_out, rec.imu);
  }
  if (fs::exists(out, ec)) fs::remove(out, ec);  // the empty folder checked above
  fs::rename(tmp.path, out, ec);
  if (ec) throw Error(out.string(), "cannot move the decoded sweeps into place: " + ec.message());
  tmp.keep = true;

  std::cout << "decoded " << times.size() << " sweeps (" << points << " points) from " << input.string() << " into "
            << out.string() << "\n";
  if (pcap_stream) {
    const PcapStats& st = pcap_stream->stats();
    std::cout << "  " << st.data_packets << " data packets, " << st.position_packets << " position packets, return mode "
              << return_mode_name(st.return_mode) << "\n";
    if (!o.keep_partial && st.partial_sweeps_dropped)
      std::cout << "  " << st.partial_sweeps_dropped << " partial rotation(s) at the capture's ends dropped (--keep-partial keeps them)\n";
    for (const auto& w : st.warnings())
      if (w.find("partial rotation") == std::string::npos) std::cerr << "wearmap: warning: " << input.string() << ": " << w << "\n";
  }
  return 0;
}

wearmap::cli::Runner setup(CLI::App& sub) {
  auto o = std::make_shared<DecodeOptions>();
  sub.add_option("input", o->input, "VLP-16 capture (.pcap, .pcapng) or ROS1 bag (.bag)")->required();
  sub.add_option("--out", o->out, "output lidar folder: 0.pcd 1.pcd ... + times.txt")->required();
  sub.add_option("--port", o->port, "pcap: UDP port of the data packets")->capture_default_str();
  sub.add_option("--split-azimuth", o->split_azimuth_deg, "pcap: azimuth (deg) where a sweep begins")->capture_default_str();
  sub.add_option("--return", o->returns, "pcap, dual-return data: strongest | last | dual")->capture_default_str();
  sub.add_option("--frame", o->frame, "pcap: ros (x forward, y left) | veloview (x right, y forward)")->capture_default_str();
  sub.add_flag("--per-laser-azimuth", o->per_laser_azimuth,
               "pcap: interpolate each laser's azimuth by its firing time (default: VeloView's per-sequence rule)");
  sub.add_flag("--keep-partial", o->keep_partial, "pcap: also write the first / last rotation the capture cut (dropped by default)");
  sub.add_option("--lidar-topic", o->lidar_topic, "bag: PointCloud2 topic (default: the only one)");
  sub.add_option("--imu-topic", o->imu_topic, "bag: Imu topic (default: the only one)");
  sub.add_option("--imu-out", o->imu_out, "bag: also write the IMU samples to this imu.csv");
  return [o] { return run(*o); };
}

const bool registered = wearmap::cli::register_command(
    {"decode", "Decode a VLP-16 pcap or a ROS1 bag into a lidar folder of PCD sweeps + times.txt", setup});
}  // namespace
