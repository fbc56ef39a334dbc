// open_recording(): dataset folders (DATASET.md) and plain sweep folders here; pcap and bag inputs
// in recording_pcap.cpp / recording_bag.cpp.
#include "wearmap/io/recording.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <future>
#include <optional>

#include "recording_internal.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/cloud_io.hpp"
#include "wearmap/io/tum.hpp"

namespace wearmap {
namespace fs = std::filesystem;

namespace {

std::string lower_ext(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e;
}

// Seconds since 1970 in a sweep file's name, from its last number: "1415069209.602495000.pcd"
// (pcl_ros's bag_to_pcd), "cloud_1589385433123456789.pcd" (nanoseconds: 16-19 digits),
// "1589385433123.pcd" (milliseconds: 13). None when the name has no number or it is before 1973
// (an index such as 000042, not a time).
std::optional<double> name_time_s(const fs::path& file) {
  const std::string stem = file.stem().string();
  size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  size_t begin = end;
  bool dot = false;
  while (begin > 0 && (std::isdigit(static_cast<unsigned char>(stem[begin - 1])) || (stem[begin - 1] == '.' && !dot))) {
    if (stem[begin - 1] == '.') dot = true;
    --begin;
  }
  if (begin < end && stem[begin] == '.') ++begin;
  if (begin >= end) return std::nullopt;
  const std::string num = stem.substr(begin, end - begin);
  double t = std::strtod(num.c_str(), nullptr);
  if (num.find('.') == std::string::npos) {
    if (num.size() >= 16 && num.size() <= 19) t = static_cast<double>(std::stoll(num.substr(0, num.size() - 9))) +
                                                 std::stod("0." + num.substr(num.size() - 9));
    else if (num.size() == 13) t *= 1e-3;
  }
  if (!(t >= 1e8 && t < 1e10)) return std::nullopt;
  return t;
}

// Streams the sweep files of one lidar folder; times from times.txt, else from the file names
// when each holds a time (the files then in time order), else index / rate. A sweep whose points
// carry times not starting at 0 is moved to its first point's time, as a bag's: relative times
// (within 1 s, e.g. negative, from the sweep's end) are shifted, absolute ones (since 1970) give
// the time; others (e.g. GPS seconds of the week) are left as they are.
class FolderSweepStream : public SweepStream {
 public:
  FolderSweepStream(const fs::path& dir, double rate_hz) : files_(list_sweep_files(dir)) {
    const fs::path times = dir / "times.txt";
    if (fs::exists(times)) {
      times_ = read_times(times);
      if (times_.size() != files_.size())
        throw Error(times.string(), "has " + std::to_string(times_.size()) + " timestamps for " +
                                        std::to_string(files_.size()) + " sweep files");
    } else if (!times_from_names()) {
      for (size_t k = 0; k < files_.size(); ++k) times_.push_back(static_cast<double>(k) / rate_hz);
    }
  }
  bool next(Sweep& out) override {
    if (next_ >= files_.size()) return false;
    out.index = next_;
    out.t = times_[next_];
    out.source = files_[next_].string();
    out.cloud = read_cloud(files_[next_]);
    if (out.cloud.has_time()) {
      const double tmin = *std::min_element(out.cloud.time.begin(), out.cloud.time.end());
      // Relative: within a second of the sweep's time (a sweep lasts 0.05-0.2 s); absolute: since
      // 1970. Anything else (e.g. GPS seconds of the week) is left as it is.
      const bool relative = std::abs(tmin) < 1.0, absolute = tmin >= 1e8 && tmin < 1e10;
      if (std::isfinite(tmin) && tmin != 0.0 && (relative || absolute)) {
        out.t = absolute ? tmin : out.t + tmin;
        for (double& t : out.cloud.time) t -= tmin;
      }
    }
    ++next_;
    return true;
  }
  size_t size_hint() const override { return files_.size(); }

 private:
  bool times_from_names() {
    std::vector<std::pair<double, fs::path>> named;
    for (const auto& f : files_) {
      const auto t = name_time_s(f);
      if (!t) return false;
      named.emplace_back(*t, f);
    }
    std::stable_sort(named.begin(), named.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (size_t k = 1; k < named.size(); ++k)
      if (!(named[k].first > named[k - 1].first)) return false;  // two files of one time: not times
    files_.clear();
    for (auto& [t, f] : named) times_.push_back(t), files_.push_back(std::move(f));
    return !named.empty();
  }

  std::vector<fs::path> files_;
  std::vector<double> times_;
  size_t next_ = 0;
};

Recording open_folder(const fs::path& dir, const RecordingOptions& options) {
  Recording rec;
  rec.source = dir;
  const fs::path rig_file = options.rig_path ? *options.rig_path : dir / "rig.yaml";
  const bool has_rig = options.rig_path || fs::exists(rig_file);
  const bool is_dataset = has_rig || fs::is_directory(dir / "lidar");
  rec.kind = is_dataset ? "dataset" : "pcd-folder";
  rec.rig = has_rig ? read_rig(rig_file) : default_rig();
  if (!is_dataset) rec.rig.lidars.front().dir = ".";
  Rig kept = rec.rig;
  kept.lidars.clear();
  for (size_t i = 0; i < rec.rig.lidars.size(); ++i) {
    const LidarConfig& l = rec.rig.lidars[i];
    const fs::path ldir = dir / l.dir;
    if (!fs::is_directory(ldir)) {
      if (i == 0) throw Error(ldir.string(), "lidar folder of '" + l.name + "' not found");
      rec.warnings.push_back(ldir.string() + ": lidar folder of '" + l.name + "' not found, lidar skipped");
      continue;
    }
    auto stream = std::make_unique<FolderSweepStream>(ldir, l.rate_hz);
    if (stream->size_hint() == 0) {
      if (i == 0) throw Error(ldir.string(), "no sweep files (.pcd .ply .bin .las .csv .xyz)");
      rec.warnings.push_back(ldir.string() + ": no sweep files, lidar skipped");
      continue;
    }
    kept.lidars.push_back(l);
    rec.lidars.push_back(std::move(stream));
  }
  rec.rig = kept;
  const fs::path imu = options.imu_path ? *options.imu_path : dir / "imu.csv";
  // The truth files are only needed at the end, but read up front so a bad one stops the run
  // before it starts; beside the IMU file (the startup before the first sweep is read: the 65 s
  // walk's 2.7 MB imu.csv and 0.9 MB groundtruth.tum took 32 + 18 ms one after the other).
  const auto read_truth = [&dir, &rec] {
    if (fs::exists(dir / "groundtruth.tum")) rec.groundtruth = read_tum(dir / "groundtruth.tum");
    if (fs::exists(dir / "reference.yaml")) rec.reference = read_reference(dir / "reference.yaml");
  };
  std::future<void> truth = std::async(options.num_threads >= 2 ? std::launch::async : std::launch::deferred, read_truth);
  if (options.imu_path || fs::exists(imu)) rec.imu = read_imu_csv(imu);  // (on a throw, ~future waits)
  truth.get();
  return rec;
}

}  // namespace

Recording open_recording(const fs::path& input, const RecordingOptions& options) {
  std::error_code ec;
  if (!fs::exists(input, ec)) throw Error(input.string(), "no such file or directory");
  if (fs::is_directory(input, ec)) return open_folder(input, options);
  const std::string ext = lower_ext(input);
  if (ext == ".pcap" || ext == ".pcapng") return detail::open_pcap_recording(input, options);
  if (ext == ".bag") {
#ifdef WEARMAP_WITH_ROS
    return detail::open_bag_recording(input, options);
#else
    throw Error(input.string(), "this wearmap was built without ROS bag support (WEARMAP_WITH_ROS=OFF)");
#endif
  }
  throw Error(input.string(), "not a recording: expected a dataset folder, a folder of sweeps, a .pcap or a .bag");
}

bool describe_recording(const fs::path& input, std::ostream& out) {
  const std::string ext = lower_ext(input);
  if (ext == ".pcap" || ext == ".pcapng") {
    detail::describe_pcap(input, out);
    return true;
  }
  if (ext == ".bag") {
#ifdef WEARMAP_WITH_ROS
    detail::describe_bag(input, out);
    return true;
#else
    throw Error(input.string(), "this wearmap was built without ROS bag support (WEARMAP_WITH_ROS=OFF)");
#endif
  }
  return false;
}

}  // namespace wearmap
