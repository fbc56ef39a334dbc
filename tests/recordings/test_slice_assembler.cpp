// SliceAssembler: whole rotations from packet-sized slices, checked against the rotation that was
// sliced (a ring of points measured at known times and azimuths).
#include <gtest/gtest.h>

#include <cmath>

#include "../../src/io/slice_assembler.hpp"

using namespace wearmap;

namespace {
constexpr double kHz = 10.0;          // rotations per second
constexpr int kPerTurn = 76;          // slices per rotation (~a VLP-16's 754 packets/s at 10 Hz)
constexpr int kPointsPerSlice = 24;

// Slice k of a sensor turning at kHz from azimuth start_deg (direction sign dir): its points on a
// 5 m circle, each at its own time (relative to the slice's t0, returned).
PointCloud slice(int k, double start_deg, int dir, double& t0) {
  PointCloud c;
  const double dt = 1.0 / (kHz * kPerTurn * kPointsPerSlice);
  t0 = 100.0 + k * kPointsPerSlice * dt;
  for (int j = 0; j < kPointsPerSlice; ++j) {
    const int i = k * kPointsPerSlice + j;
    const double az = (start_deg + dir * 360.0 * i / (kPerTurn * kPointsPerSlice)) * M_PI / 180.0;
    c.xyz.emplace_back(5.0 * std::cos(az), 5.0 * std::sin(az), 0.1 * j);
    c.time.push_back(j * dt);
  }
  return c;
}

double azimuth_deg(const Eigen::Vector3d& p) { return std::atan2(p.y(), p.x()) * 180.0 / M_PI; }
}  // namespace

// Clockwise (as a VLP-16 turns, seen from above in its ROS frame) and counter-clockwise, from
// several start azimuths and split angles: every returned sweep is one whole turn that begins at
// the split azimuth (to within one slice, 4.7 deg), its times run 0 .. 0.1 s from the time of its
// first point, and the partial turns at both ends are not returned.
TEST(SliceAssembler, JoinsSlicesIntoWholeTurnsBeginningAtTheSplitAzimuth) {
  for (int dir : {-1, 1})
    for (double start : {0.0, 37.0, -150.0})
      for (double split : {0.0, 90.0, 180.0}) {
        SCOPED_TRACE("dir " + std::to_string(dir) + " start " + std::to_string(start) + " split " + std::to_string(split));
        detail::SliceAssembler a(split);
        std::vector<Sweep> sweeps;
        const int turns = 5;
        for (int k = 0; k < turns * kPerTurn; ++k) {
          double t0 = 0;
          PointCloud c = slice(k, start, dir, t0);
          Sweep s;
          if (a.add(std::move(c), t0, "slice " + std::to_string(k), s)) sweeps.push_back(std::move(s));
        }
        // The turns between consecutive crossings of the split in the 5 turns from `start`.
        double first = std::fmod(dir * (split - start) + 720.0, 360.0);
        if (first == 0.0) first = 360.0;  // the slices begin at the split: the next turn crosses it
        size_t crossings = 0;
        for (double d = first; d < turns * 360.0; d += 360.0) ++crossings;
        ASSERT_EQ(sweeps.size(), crossings - 1);
        for (size_t n = 0; n < sweeps.size(); ++n) {
          const Sweep& s = sweeps[n];
          EXPECT_EQ(s.index, n);
          ASSERT_EQ(s.cloud.size(), static_cast<size_t>(kPerTurn * kPointsPerSlice));
          ASSERT_EQ(s.cloud.time.size(), s.cloud.size());
          EXPECT_EQ(s.cloud.time.front(), 0.0);
          EXPECT_NEAR(s.cloud.time.back(), 0.1, 1e-3);
          const double first_slice_deg = 360.0 / kPerTurn;
          EXPECT_LT(std::abs(std::remainder(azimuth_deg(s.cloud.xyz.front()) - split, 360.0)), first_slice_deg + 1e-9);
          if (n > 0) {
            EXPECT_NEAR(s.t - sweeps[n - 1].t, 0.1, 1e-9);
          }
          for (size_t i = 1; i < s.cloud.size(); ++i) ASSERT_GT(s.cloud.time[i], s.cloud.time[i - 1]);
        }
        EXPECT_EQ(a.slices_in_sweeps(), sweeps.size() * kPerTurn);
      }
}

// Empty slices and slices without per-point times: the points take the slice's time.
TEST(SliceAssembler, PointsWithoutTimesTakeTheirSlicesTime) {
  detail::SliceAssembler a(0.0);
  std::vector<Sweep> sweeps;
  for (int k = 0; k < 3 * kPerTurn; ++k) {
    double t0 = 0;
    PointCloud c = slice(k, 10.0, -1, t0);
    c.time.clear();
    Sweep s;
    EXPECT_FALSE(a.add(PointCloud{}, t0, "empty", s));
    if (a.add(std::move(c), t0, "slice", s)) sweeps.push_back(std::move(s));
  }
  ASSERT_EQ(sweeps.size(), 2u);
  const Sweep& s = sweeps[0];
  for (size_t i = 0; i < s.cloud.size(); ++i) {
    const size_t k = i / kPointsPerSlice;
    EXPECT_NEAR(s.cloud.time[i], s.cloud.time[k * kPointsPerSlice], 0.0);
  }
  EXPECT_NEAR(s.cloud.time.back(), 0.1 * (kPerTurn - 1) / kPerTurn, 1e-9);
}

// A whole turn in one message has no mean direction: it is not a slice.
TEST(SliceAssembler, AWholeTurnHasNoSliceAzimuth) {
  PointCloud whole;
  for (int k = 0; k < kPerTurn; ++k) {
    double t0 = 0;
    whole.append(slice(k, 0.0, 1, t0));
  }
  double deg = 0;
  EXPECT_FALSE(detail::slice_azimuth_deg(whole, deg));
  double t0 = 0;
  ASSERT_TRUE(detail::slice_azimuth_deg(slice(0, 30.0, 1, t0), deg));
  EXPECT_NEAR(deg, 30.0 + 0.5 * 360.0 / kPerTurn, 0.1);
}
