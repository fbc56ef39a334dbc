#pragma once
// Synthetic scenes with exact ground truth for the registration tests: surfaces of axis-aligned
// boxes sampled at random (independent samplings for source and target), and a VLP-16-like
// sweep ray-cast against the same boxes.
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

namespace wearmap::test {

struct Scene {
  Eigen::AlignedBox3d hull;                  // seen from inside (room, corridor)
  std::vector<Eigen::AlignedBox3d> objects;  // seen from outside (furniture, pillars)
};

// Room 10 x 8 x 3 m centred at the origin, with furniture boxes standing on the floor.
inline Scene room_scene() {
  Scene s;
  s.hull = Eigen::AlignedBox3d(Eigen::Vector3d(-5, -4, -1.5), Eigen::Vector3d(5, 4, 1.5));
  s.objects = {Eigen::AlignedBox3d(Eigen::Vector3d(-4.5, -3.5, -1.5), Eigen::Vector3d(-3.0, -1.0, -0.7)),
               Eigen::AlignedBox3d(Eigen::Vector3d(1.0, 2.5, -1.5), Eigen::Vector3d(3.5, 3.8, 0.5)),
               Eigen::AlignedBox3d(Eigen::Vector3d(2.0, -2.0, -1.5), Eigen::Vector3d(2.6, -1.4, 1.5)),
               Eigen::AlignedBox3d(Eigen::Vector3d(-1.0, 0.5, -1.5), Eigen::Vector3d(0.2, 1.3, -0.75))};
  return s;
}

// Corridor 24 x 2.4 x 3 m along x with pillars and door recesses at irregular spacing, so that
// the axis is constrained (a bare corridor would be degenerate along x).
inline Scene corridor_scene() {
  Scene s;
  s.hull = Eigen::AlignedBox3d(Eigen::Vector3d(-12, -1.2, -1.5), Eigen::Vector3d(12, 1.2, 1.5));
  const double xs[] = {-10.0, -6.5, -1.8, 2.5, 7.9};
  for (double x : xs)
    s.objects.emplace_back(Eigen::Vector3d(x, -1.2, -1.5), Eigen::Vector3d(x + 0.4, -0.9, 1.5));
  const double xd[] = {-8.2, -3.0, 4.6, 10.0};
  for (double x : xd) s.objects.emplace_back(Eigen::Vector3d(x, 0.8, -1.5), Eigen::Vector3d(x + 0.9, 1.2, 0.6));
  return s;
}

// Flat floor only (degenerate: x, y and yaw are unconstrained as long as the source patch lies
// well inside the target patch, so that no patch border is matched).
inline std::vector<Eigen::Vector3d> floor_points(int n, uint32_t seed, double half_extent_m = 6.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-half_extent_m, half_extent_m);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(u(rng), u(rng), -1.5);
  return pts;
}

inline double face_area(const Eigen::Vector3d& e, int axis) {
  return e((axis + 1) % 3) * e((axis + 2) % 3);
}

// Uniform random samples on the faces of box (bottom face skipped when skip_bottom).
inline void sample_box(const Eigen::AlignedBox3d& box, double points_per_m2, bool skip_bottom,
                       std::mt19937& rng, std::vector<Eigen::Vector3d>* out) {
  const Eigen::Vector3d e = box.sizes();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      if (skip_bottom && axis == 2 && side == 0) continue;
      const int n = int(std::lround(face_area(e, axis) * points_per_m2));
      for (int i = 0; i < n; ++i) {
        Eigen::Vector3d p = box.min() + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(e);
        p(axis) = side ? box.max()(axis) : box.min()(axis);
        out->push_back(p);
      }
    }
  }
}

// Random samples of all scene surfaces, with Gaussian noise of noise_m per axis.
inline std::vector<Eigen::Vector3d> sample_scene(const Scene& s, double points_per_m2, double noise_m,
                                                 uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Eigen::Vector3d> pts;
  sample_box(s.hull, points_per_m2, false, rng, &pts);
  for (const auto& b : s.objects) sample_box(b, points_per_m2, true, rng, &pts);
  std::normal_distribution<double> n(0.0, noise_m);
  if (noise_m > 0)
    for (auto& p : pts) p += Eigen::Vector3d(n(rng), n(rng), n(rng));
  return pts;
}

// Ray parameter of the first hit of o + t d with the scene (inf when nothing is hit).
inline double cast(const Scene& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {  // hull from inside: leave through the nearest slab
    if (d(a) > 1e-12) best = std::min(best, (s.hull.max()(a) - o(a)) / d(a));
    if (d(a) < -1e-12) best = std::min(best, (s.hull.min()(a) - o(a)) / d(a));
  }
  for (const auto& b : s.objects) {
    double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d(a)) < 1e-12) {
        if (o(a) < b.min()(a) || o(a) > b.max()(a)) t0 = t1 + 1;
        continue;
      }
      double ta = (b.min()(a) - o(a)) / d(a), tb = (b.max()(a) - o(a)) / d(a);
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    }
    if (t0 <= t1 && t0 > 0) best = std::min(best, t0);
  }
  return best;
}

// VLP-16-like sweep: 16 rings from -15 to +15 deg every 2 deg, `azimuths` columns, ranges with
// Gaussian noise; points in the sensor frame of T_world_sensor.
inline std::vector<Eigen::Vector3d> vlp16_sweep(const Scene& s, const Eigen::Isometry3d& T_world_sensor,
                                                int azimuths, double noise_m, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise_m);
  std::vector<Eigen::Vector3d> pts;
  for (int ring = 0; ring < 16; ++ring) {
    const double el = (-15.0 + 2.0 * ring) * M_PI / 180.0;
    for (int j = 0; j < azimuths; ++j) {
      const double az = 2.0 * M_PI * j / azimuths;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const double t = cast(s, T_world_sensor.translation(), T_world_sensor.linear() * d);
      if (!std::isfinite(t) || t < 0.3 || t > 100.0) continue;
      pts.push_back(d * (t + (noise_m > 0 ? n(rng) : 0.0)));
    }
  }
  return pts;
}

inline std::vector<Eigen::Vector3d> transform(const Eigen::Isometry3d& T, std::vector<Eigen::Vector3d> pts) {
  for (auto& p : pts) p = T * p;
  return pts;
}

// Random rigid motion with |t| = max_m * u and rotation angle max_deg * u', about a random axis.
inline Eigen::Isometry3d random_motion(std::mt19937& rng, double max_m, double max_deg) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.5, 1.0);
  Eigen::Vector3d axis(n(rng), n(rng), n(rng)), dir(n(rng), n(rng), n(rng));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(max_deg * u(rng) * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  T.translation() = dir.normalized() * max_m * u(rng);
  return T;
}

}  // namespace wearmap::test
