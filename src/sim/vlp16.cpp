#include "wearmap/sim/vlp16.hpp"

#include <algorithm>
#include <cmath>

#include "random.hpp"

namespace wearmap::sim {
namespace {

constexpr double kPoseStep_s = 1e-3;  // pose samples within a sweep; linear interpolation between
                                      // them is exact to < 1e-6 m at walking accelerations

// Entry distance of the ray into the wearer's cylinder (side or top disc), or +inf.
double hit_body(const BodyModel& body, const Eigen::Vector3d& axis_xy0, double z_top, const Eigen::Vector3d& o,
                const Eigen::Vector3d& d) {
  double best = INFINITY;
  const double ox = o.x() - axis_xy0.x(), oy = o.y() - axis_xy0.y();
  const double r2 = body.radius_m * body.radius_m;
  const double a = d.x() * d.x() + d.y() * d.y();
  const double c = ox * ox + oy * oy - r2;
  if (c > 0.0 && a > 1e-12) {  // origin outside the cylinder: side entry
    const double bh = ox * d.x() + oy * d.y();
    const double disc = bh * bh - a * c;
    if (disc >= 0.0) {
      const double s = (-bh - std::sqrt(disc)) / a;
      const double z = o.z() + s * d.z();
      if (s > 0.0 && z >= body.floor_z && z <= z_top) best = s;
    }
  }
  if (o.z() > z_top && d.z() < 0.0) {  // from above: the top disc (the head)
    const double s = (z_top - o.z()) / d.z();
    const double x = ox + s * d.x(), y = oy + s * d.y();
    if (x * x + y * y <= r2) best = std::min(best, s);
  }
  return best;
}

}  // namespace

void sweep_cycles(uint64_t k, double rate_hz, uint64_t& first, uint64_t& end) {
  const double per_sweep = 1.0 / (rate_hz * vlp16::kCycle_s);  // cycles per rotation (1808.4 at 10 Hz)
  first = static_cast<uint64_t>(std::ceil(static_cast<double>(k) * per_sweep - 1e-9));
  end = static_cast<uint64_t>(std::ceil(static_cast<double>(k + 1) * per_sweep - 1e-9));
}

PointCloud simulate_sweep(const RayCaster& caster, const std::vector<SiteBox>& boxes, const Walk& walk,
                          const Eigen::Isometry3d& T_body_lidar, const LidarSimConfig& config,
                          const BodyModel& body, uint64_t k, uint64_t seed, uint64_t stream, int stride) {
  uint64_t first, end;
  sweep_cycles(k, config.rate_hz, first, end);
  const double t0 = static_cast<double>(first) * vlp16::kCycle_s;
  const double t1 = static_cast<double>(end) * vlp16::kCycle_s;

  // Pose samples of the lidar (and the body axis) over the sweep.
  const int n_pose = static_cast<int>(std::ceil((t1 - t0) / kPoseStep_s)) + 2;
  std::vector<Eigen::Vector3d> p_lidar(n_pose), p_body(n_pose);
  std::vector<Eigen::Quaterniond> q_lidar(n_pose);
  for (int i = 0; i < n_pose; ++i) {
    const Eigen::Isometry3d T_wb = walk.T_world_body(t0 + i * kPoseStep_s);
    const Eigen::Isometry3d T_wl = T_wb * T_body_lidar;
    p_lidar[i] = T_wl.translation();
    q_lidar[i] = Eigen::Quaterniond(T_wl.rotation());
    if (i > 0 && q_lidar[i].dot(q_lidar[i - 1]) < 0.0) q_lidar[i].coeffs() *= -1.0;
    p_body[i] = T_wb.translation();
  }

  double sin_el[vlp16::kLasers], cos_el[vlp16::kLasers];
  for (int l = 0; l < vlp16::kLasers; ++l) {
    const double el = vlp16::elevation_deg(l) * M_PI / 180.0;
    sin_el[l] = std::sin(el);
    cos_el[l] = std::cos(el);
  }
  const double omega = 2.0 * M_PI * config.rate_hz;  // rad/s, clockwise
  const double az0 = config.azimuth_offset_deg * M_PI / 180.0;

  sim_detail::Rng rng(sim_detail::stream_seed(seed, stream, k));
  PointCloud cloud;
  cloud.reserve(static_cast<size_t>((end - first) / std::max(stride, 1) + 1) * vlp16::kLasers);
  const double head = body.head_top_m;
  for (uint64_t m = first; m < end; m += static_cast<uint64_t>(std::max(stride, 1))) {
    for (int l = 0; l < vlp16::kLasers; ++l) {
      const double t = static_cast<double>(m) * vlp16::kCycle_s + l * vlp16::kFiring_s;
      const double az = az0 + omega * t;
      const Eigen::Vector3d d_s(cos_el[l] * std::cos(az), -cos_el[l] * std::sin(az), sin_el[l]);
      // Interpolated pose at the firing time.
      const double u = (t - t0) / kPoseStep_s;
      const int i = std::min(static_cast<int>(u), n_pose - 2);
      const double f = u - i;
      const Eigen::Vector3d o = (1.0 - f) * p_lidar[i] + f * p_lidar[i + 1];
      const Eigen::Quaterniond q(((1.0 - f) * q_lidar[i].coeffs() + f * q_lidar[i + 1].coeffs()).normalized());
      const Eigen::Vector3d d = q * d_s;

      const double drop = rng.uniform();
      const double noise = rng.normal();
      const double inoise = rng.normal();
      RayHit hit;
      double range = INFINITY, reflectivity = 0.0;
      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      if (caster.cast(o, d, 0.0, config.max_range_m, hit)) {
        range = hit.range;
        normal = hit.normal;
        reflectivity = boxes[static_cast<size_t>(hit.box)].reflectivity;
      }
      if (body.enabled) {
        const Eigen::Vector3d axis = (1.0 - f) * p_body[i] + f * p_body[i + 1];
        const double s = hit_body(body, axis, axis.z() + head, o, d);
        if (s < range) {
          range = s;
          reflectivity = body.reflectivity;
          const Eigen::Vector3d at = o + s * d - axis;
          normal = at.z() > head - 1e-9 ? Eigen::Vector3d::UnitZ()
                                        : Eigen::Vector3d(at.x(), at.y(), 0.0).normalized();
        }
      }
      if (!std::isfinite(range) || range < config.min_range_m || drop < config.dropout) continue;
      const double r = range + config.range_sigma_m * noise;
      if (r < config.min_range_m || r > config.max_range_m) continue;
      // Intensity: reflectivity times a Lambertian-ish incidence term, a little noise.
      const double cos_inc = std::abs(normal.dot(d));
      const double intensity = 255.0 * reflectivity * (0.3 + 0.7 * cos_inc) + 2.0 * inoise;
      cloud.xyz.push_back(r * d_s);
      cloud.intensity.push_back(static_cast<float>(std::clamp(std::round(intensity), 0.0, 255.0)));
      cloud.ring.push_back(static_cast<uint16_t>(vlp16::ring(l)));
      cloud.time.push_back(t - t0);
    }
  }
  return cloud;
}

}  // namespace wearmap::sim
