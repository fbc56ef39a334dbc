// TUM trajectories (the format of the TUM RGB-D benchmark, read by evo): 't tx ty tz qx qy qz qw'
// per line, '#' comments. Times must increase strictly; quaternions are normalized on read.
#include "wearmap/io/tum.hpp"

#include <cmath>
#include <string_view>
#include <vector>

#include "format_columns.hpp"
#include "wearmap/core/atomic_file.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap {

Trajectory read_tum(const std::filesystem::path& path) {
  const std::string p = path.string();
  const std::string bytes = io::load_bytes(p);
  std::vector<StampedPose> poses;
  std::vector<std::string_view> tok;
  size_t pos = 0;
  int line_no = 0;
  while (pos < bytes.size()) {
    size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    const std::string_view line(bytes.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    io::split_ws(line, tok);
    if (tok.empty() || tok[0].front() == '#') continue;
    const auto where = [&] { return p + ":" + std::to_string(line_no); };  // for an error only
    if (tok.size() != 8) throw Error(where(), "expected 8 values 't tx ty tz qx qy qz qw', found " + std::to_string(tok.size()));
    double v[8];
    for (int k = 0; k < 8; ++k)
      if (!io::parse_double(tok[k], v[k]) || !std::isfinite(v[k]))
        throw Error(where(), "'" + std::string(tok[k]) + "' is not a finite number");
    if (!poses.empty() && !(v[0] > poses.back().t))
      throw Error(where(), "timestamp " + std::string(tok[0]) + " is not after the previous one (times must increase)");
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    const double norm = q.norm();
    if (!(norm > 1e-9)) throw Error(where(), "quaternion has zero length");
    StampedPose sp;
    sp.t = v[0];
    sp.T.linear() = q.normalized().toRotationMatrix();
    sp.T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    poses.push_back(sp);
  }
  return Trajectory(std::move(poses));
}

void write_tum(const std::filesystem::path& path, const Trajectory& trajectory) {
  std::string out = "# t tx ty tz qx qy qz qw\n";
  for (const StampedPose& sp : trajectory.poses()) {
    const Eigen::Quaterniond q(sp.T.rotation());
    const double v[8] = {sp.t, sp.T.translation().x(), sp.T.translation().y(), sp.T.translation().z(),
                         q.x(), q.y(), q.z(), q.w()};
    for (int k = 0; k < 8; ++k) {
      if (k) out += ' ';
      io::append_number(out, v[k], io::NumType::f64);
    }
    out += '\n';
  }
  write_file_atomic(path, out);
}

}  // namespace wearmap
