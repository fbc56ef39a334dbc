#pragma once
// Helpers for the simulator tests: a PCA plane fit and map assembly with the true trajectory.
#include <Eigen/Eigenvalues>
#include <vector>

#include "wearmap/core/point_cloud.hpp"
#include "wearmap/core/trajectory.hpp"
#include "wearmap/io/dataset.hpp"
#include "wearmap/sim/simulator.hpp"

namespace simtest {

struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ(), c = Eigen::Vector3d::Zero();
  double rms = 0.0;
  size_t count = 0;
};

// Least-squares plane (PCA): normal = eigenvector of the smallest covariance eigenvalue.
inline Plane fit_plane(const std::vector<Eigen::Vector3d>& pts) {
  Plane p;
  p.count = pts.size();
  if (pts.size() < 3) return p;
  for (const auto& x : pts) p.c += x;
  p.c /= static_cast<double>(pts.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& x : pts) C += (x - p.c) * (x - p.c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C / static_cast<double>(pts.size()));
  p.n = es.eigenvectors().col(0);
  p.rms = std::sqrt(std::max(0.0, es.eigenvalues()[0]));
  return p;
}

inline bool inside(const wearmap::Box& b, const Eigen::Vector3d& x) {
  return (x.array() >= b.min.array()).all() && (x.array() <= b.max.array()).all();
}

// World points of a sweep with the true pose at each point's own time (per_point) or the pose at
// the sweep start for all points. Points within 0.4 m of the wearer's axis (body returns) are
// dropped. Only points within 0.3 m of one of `keep` (a cheap pre-selection with poses
// interpolated at 5 ms) are evaluated exactly and returned.
struct WorldPoint {
  Eigen::Vector3d x;
  Eigen::Vector3d ray;  // unit direction from the sensor, world frame
};
inline void add_world_points(const wearmap::PointCloud& sweep, double t_sweep, const wearmap::sim::Walk& walk,
                             const Eigen::Isometry3d& T_body_lidar, bool per_point,
                             const std::vector<wearmap::Box>& keep, std::vector<WorldPoint>& out) {
  const Eigen::Isometry3d T_start = walk.T_world_body(t_sweep) * T_body_lidar;
  wearmap::Trajectory coarse;
  for (double t = t_sweep - 0.005; t < t_sweep + 0.11; t += 0.005) coarse.push_back(t, walk.T_world_body(t));
  for (size_t i = 0; i < sweep.size(); ++i) {
    const double t = t_sweep + sweep.time[i];
    const Eigen::Vector3d xc = (per_point ? coarse.at(t) * T_body_lidar : T_start) * sweep.xyz[i];
    bool near = false;
    for (const auto& b : keep)
      near = near || ((xc.array() >= b.min.array() - 0.3).all() && (xc.array() <= b.max.array() + 0.3).all());
    if (!near) continue;
    const Eigen::Isometry3d T_wb = walk.T_world_body(t);
    const Eigen::Isometry3d T = per_point ? T_wb * T_body_lidar : T_start;
    const Eigen::Vector3d x = T * sweep.xyz[i];
    if ((x.head<2>() - T_wb.translation().head<2>()).norm() < 0.4) continue;
    out.push_back({x, (T.rotation() * sweep.xyz[i]).normalized()});
  }
}

}  // namespace simtest
