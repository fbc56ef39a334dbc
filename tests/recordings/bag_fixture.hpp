#pragma once
// Source data for bag tests: random sweeps + IMU samples written as text for
// scripts/make_test_bag.py (python3-rosbag), and kept in memory to compare the read-back with.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "helpers.hpp"

namespace rectest {

inline bool python_rosbag_available() {
  return std::system("/usr/bin/python3 -c 'import rosbag, sensor_msgs.msg' >/dev/null 2>&1") == 0;
}

struct SourcePoint { double x, y, z, intensity, ring, time; };
struct SourceImu { uint32_t sec, nsec; double qw, qx, qy, qz, wx, wy, wz, ax, ay, az, cov0; };
struct SourceData {
  std::vector<std::pair<uint32_t, uint32_t>> stamps;  // sec, nsec
  std::vector<std::vector<SourcePoint>> sweeps;
  std::vector<SourceImu> imu;
};

struct SourceOptions {
  int sweeps = 3;
  int points = 120;          // per sweep (divisible by the --rows used)
  int nan_every = 0;         // every k-th point gets a NaN coordinate (0: none)
  double time_start = 0.0;   // per-point times: time_start .. time_start + 0.1 s (first point at time_start)
  bool microsecond_times = false;  // times on a 1 us grid (Ouster 't' in ns is then exact)
  unsigned seed = 1;
};

inline std::string num(double v) {
  if (std::isnan(v)) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// Writes stamps.txt, sweep_K.csv, imu.csv (with one message lacking orientation and one NaN quaternion).
inline SourceData make_source(const fs::path& dir, const SourceOptions& o) {
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> pos(-30.0, 30.0), unit(0.0, 1.0);
  SourceData d;
  fs::create_directories(dir);
  std::ofstream st(dir / "stamps.txt");
  for (int k = 0; k < o.sweeps; ++k) {
    const uint32_t sec = 1700000000u + static_cast<uint32_t>(k / 10), nsec = static_cast<uint32_t>((k % 10) * 100000000u + 12345u);
    d.stamps.push_back({sec, nsec});
    st << sec << " " << nsec << "\n";
    std::vector<SourcePoint> pts;
    std::ofstream f(dir / ("sweep_" + std::to_string(k) + ".csv"));
    f << "x,y,z,intensity,ring,time\n";
    for (int i = 0; i < o.points; ++i) {
      SourcePoint p{pos(rng), pos(rng), pos(rng) / 10.0, std::floor(unit(rng) * 255.0), static_cast<double>(i % 16), 0.0};
      const double frac = static_cast<double>(i) / o.points;
      p.time = o.time_start + 0.1 * frac;
      if (o.microsecond_times) p.time = std::round(p.time * 1e6) / 1e6;
      if (o.nan_every && i % o.nan_every == o.nan_every - 1) p.y = std::numeric_limits<double>::quiet_NaN();
      pts.push_back(p);
      f << num(p.x) << "," << num(p.y) << "," << num(p.z) << "," << num(p.intensity) << "," << num(p.ring) << ","
        << num(p.time) << "\n";
    }
    d.sweeps.push_back(pts);
  }
  std::ofstream imu(dir / "imu.csv");
  imu << "sec,nsec,qw,qx,qy,qz,wx,wy,wz,ax,ay,az,cov0\n";
  for (int j = 0; j < 40; ++j) {
    const double yaw = 0.01 * j;
    SourceImu s{1700000000u, static_cast<uint32_t>(j * 10000000u + 5u), std::cos(yaw / 2), 0, 0, std::sin(yaw / 2),
                0.01 * j, -0.02, 0.03, 0.1, 0.2, 9.81, 0.0};
    if (j == 7) s.cov0 = -1.0;                                        // orientation absent: skipped
    if (j == 11) s.qw = std::numeric_limits<double>::quiet_NaN();     // broken: skipped
    d.imu.push_back(s);
    imu << s.sec << "," << s.nsec;
    for (double v : {s.qw, s.qx, s.qy, s.qz, s.wx, s.wy, s.wz, s.ax, s.ay, s.az, s.cov0}) imu << "," << num(v);
    imu << "\n";
  }
  return d;
}

inline int run_make_test_bag(const fs::path& src, const fs::path& bag, const std::string& args) {
  const std::string cmd = "/usr/bin/python3 " + std::string(WEARMAP_SOURCE_DIR) + "/scripts/make_test_bag.py '" +
                          src.string() + "' '" + bag.string() + "' " + args + " >/dev/null 2>&1";
  return std::system(cmd.c_str());
}

}  // namespace rectest
