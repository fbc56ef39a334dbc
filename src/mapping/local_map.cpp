#include "wearmap/mapping/local_map.hpp"

#include <cmath>
#include <optional>

#include "wearmap/core/pose.hpp"
#include "wearmap/mapping/voxel_map.hpp"
#include "wearmap/preprocess/filters.hpp"
#include "wearmap/registration/registration.hpp"

namespace wearmap {

namespace {

// The fine stage, from the first stage's result `r`. r takes the chosen pose and the iterations and
// time of the fine solves, but keeps its own score, fitness and Hessian, so the health checks
// (score relative to recent sweeps, fitness, conditioning) judge one scale throughout.
// A fine solution is taken when it converged, more than half the points found a Gaussian, and it
// stayed within 10 cm / 1 deg of where it started or of the guess (it only refines).
// The 1 m first stage can pull a good guess into a wrong minimum: at a door and along a corridor
// it moved 5-14 cm away from a guess 1-2 cm from the truth, depending on where its grid lies
// (BENCHMARK.md, session 12). So when it moved more than ndt_fine_guess_check_m (or 10x that in
// degrees), or its refinement is not taken, the fine stage also runs from the motion-model guess.
// That solution wins unless the other scores better by more than ndt_fine_guess_margin (a fraction
// of the score): the wrong minima scored 1-7% better than the solution near the truth, the
// corrections of a poor guess 12-19%.
void refine_fine(const NdtMap& fine_map, const std::vector<Eigen::Vector3d>& pts, const Eigen::Isometry3d& T_guess,
                 const RegistrationSettings& fine, const RunConfig& c, RegistrationResult& r) {
  auto usable = [](const RegistrationResult& x) { return x.converged && x.num_correspondences * 2 > x.num_points; };
  auto near_10cm = [](const RegistrationResult& x, const Eigen::Isometry3d& T) {
    return poses_within(x.T_target_source, T, 0.10, 1.0);
  };
  const RegistrationResult f = align_ndt(fine_map, pts, r.T_target_source, fine);
  r.iterations += f.iterations;
  r.time_ms += f.time_ms;
  const bool f_taken = usable(f) && (near_10cm(f, r.T_target_source) || near_10cm(f, T_guess));
  const RegistrationResult* take = f_taken ? &f : nullptr;
  const double check = c.ndt_fine_guess_check_m;
  RegistrationResult g;
  if (check > 0.0 && (!take || !poses_within(r.T_target_source, T_guess, check, check * 10.0))) {
    g = align_ndt(fine_map, pts, T_guess, fine);
    r.iterations += g.iterations;
    r.time_ms += g.time_ms;
    const bool g_wins = !take || g.score < take->score + c.ndt_fine_guess_margin * std::abs(take->score);
    if (usable(g) && near_10cm(g, T_guess) && g_wins) take = &g;
  }
  if (take) r.T_target_source = take->T_target_source;
}

}  // namespace

struct LocalMap::Impl {
  RunConfig config;
  RegistrationMethod method;
  bool to_map;
  RegistrationSettings settings;
  // scan-to-map
  std::optional<NdtMap> ndt, ndt_coarse, ndt_fine;
  std::optional<NearPointMap> points;
  size_t adds = 0;
  // scan-to-scan
  std::vector<Eigen::Vector3d> prev_body;
  Eigen::Isometry3d T_world_prev = Eigen::Isometry3d::Identity();
  std::optional<NdtMap> prev_ndt;
  std::optional<IcpTarget> prev_icp;

  NdtMapSettings ndt_settings(double res) const {
    NdtMapSettings s;
    s.resolution_m = res;
    s.min_points_per_voxel = config.ndt_min_points_per_voxel;
    s.eigen_clamp_ratio = settings.eigen_clamp_ratio;
    return s;
  }
};

LocalMap::LocalMap(const RunConfig& c) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.config = c;
  m.method = method_from_string(c.registration);
  m.to_map = c.mode == "scan-to-map";
  RegistrationSettings& s = m.settings;
  s.method = m.method;
  s.resolution_m = c.ndt_resolution_m;
  s.min_points_per_voxel = c.ndt_min_points_per_voxel;
  s.neighbors = c.ndt_neighbors;
  s.max_correspondence_m = c.icp_max_correspondence_m;
  s.max_iterations = c.max_iterations;
  s.num_threads = c.num_threads;
  if (m.to_map && m.method == RegistrationMethod::Ndt) {
    m.ndt.emplace(m.ndt_settings(c.ndt_resolution_m));
    m.ndt_coarse.emplace(m.ndt_settings(c.recovery_resolution_m));
    if (c.ndt_fine_resolution_m > 0.0) m.ndt_fine.emplace(m.ndt_settings(c.ndt_fine_resolution_m));
  } else if (m.to_map) {
    m.points.emplace(c.icp_map_voxel_m);
  }
}

LocalMap::~LocalMap() = default;

bool LocalMap::empty() const { return impl_->adds == 0; }

RegistrationResult LocalMap::align(const std::vector<Eigen::Vector3d>& pts, const Eigen::Isometry3d& T_guess,
                                   const RotationPrior& prior_world,
                                   bool coarse) const {
  const Impl& m = *impl_;
  RegistrationSettings s = m.settings;
  s.prior = prior_world;
  if (coarse) {
    s.resolution_m = m.config.recovery_resolution_m;
    s.max_correspondence_m *= 2.0;
    s.max_iterations *= 2;
  }
  const bool ndt = m.method == RegistrationMethod::Ndt;
  if (m.to_map) {
    // The fine map needs a few sweeps before its voxels hold Gaussians on every wall (from one
    // downsampled sweep most 0.5 m voxels have < 5 points: the second sweep looked degenerate).
    constexpr size_t kFineAfterSweeps = 10;
    if (ndt && (coarse || !m.ndt_fine || m.adds < kFineAfterSweeps))
      return align_ndt(coarse ? *m.ndt_coarse : *m.ndt, pts, T_guess, s);
    if (ndt) {
      // Second, finer stage from the first stage's result (its basin is narrower: ~ its resolution;
      // refine_fine). The first stage only finds the fine stage's basin: every k-th point is enough.
      const size_t stride = size_t(m.config.ndt_first_stage_stride);
      std::vector<Eigen::Vector3d> thinned;
      if (stride > 1) {
        thinned.reserve(pts.size() / stride + 1);
        for (size_t i = 0; i < pts.size(); i += stride) thinned.push_back(pts[i]);
      }
      RegistrationResult r = align_ndt(*m.ndt, stride > 1 ? thinned : pts, T_guess, s);
      RegistrationSettings fine = s;  // the resolution is the fine map's own
      fine.neighbors = m.config.ndt_fine_neighbors;
      refine_fine(*m.ndt_fine, pts, T_guess, fine, m.config, r);
      return r;
    }
    const IcpTarget target(m.points->near(T_guess.translation(), m.config.icp_target_radius_m),
                           m.method == RegistrationMethod::PointToPlane, s.normal_neighbors, s.num_threads);
    return align_icp(target, pts, T_guess, s);
  }
  // Scan-to-scan: solve T_prev_cur in the previous sweep's frame, report it in the world.
  const Eigen::Isometry3d T_prev_inv = m.T_world_prev.inverse();
  s.prior.R_target_source = m.T_world_prev.linear().transpose() * prior_world.R_target_source;
  // Chained poses are re-orthonormalized: the rotation's round-off would otherwise be amplified
  // (x3 per sweep: inverse() assumes an orthonormal rotation) until, after ~25 sweeps, the
  // apparent sweep-to-sweep rotation is off by 4 deg and every sweep fails the IMU check.
  const Eigen::Isometry3d init = orthonormalized((T_prev_inv * T_guess).matrix());
  RegistrationResult r;
  if (ndt && coarse) {
    NdtMap coarse_map(m.ndt_settings(m.config.recovery_resolution_m));
    coarse_map.add(m.prev_body, s.num_threads);
    r = align_ndt(coarse_map, pts, init, s);
  } else if (ndt) {
    r = align_ndt(*m.prev_ndt, pts, init, s);
  } else {
    r = align_icp(*m.prev_icp, pts, init, s);  // coarse: the wider correspondence distance
  }
  r.T_target_source = orthonormalized((m.T_world_prev * r.T_target_source).matrix());
  return r;
}

void LocalMap::add(const std::vector<Eigen::Vector3d>& pts_body, const Eigen::Isometry3d& T_world_body) {
  Impl& m = *impl_;
  ++m.adds;
  if (!m.to_map) {
    m.prev_body = pts_body;
    m.T_world_prev = orthonormalized(T_world_body.matrix());
    if (m.method == RegistrationMethod::Ndt) {
      m.prev_ndt.emplace(m.ndt_settings(m.config.ndt_resolution_m));
      m.prev_ndt->add(pts_body, m.settings.num_threads);
    } else {
      m.prev_icp.emplace(pts_body, m.method == RegistrationMethod::PointToPlane, m.settings.normal_neighbors,
                         m.settings.num_threads);
    }
    return;
  }
  std::vector<Eigen::Vector3d> world(pts_body.size());
  for (size_t i = 0; i < pts_body.size(); ++i) world[i] = T_world_body * pts_body[i];
  if (m.ndt) {
    m.ndt->add(world, m.settings.num_threads);
    m.ndt_coarse->add(world, m.settings.num_threads);
    if (m.ndt_fine) m.ndt_fine->add(world, m.settings.num_threads);
    // Bounded local map for very long walks: the cost of a prune is O(map), so prune every 10 sweeps.
    if (m.config.local_map_radius_m > 0.0 && m.adds % 10 == 0) {
      m.ndt->remove_outside(T_world_body.translation(), m.config.local_map_radius_m);
      m.ndt_coarse->remove_outside(T_world_body.translation(), m.config.local_map_radius_m);
      if (m.ndt_fine) m.ndt_fine->remove_outside(T_world_body.translation(), m.config.local_map_radius_m);
    }
  } else {
    m.points->add(world);
  }
}

size_t LocalMap::size() const {
  const Impl& m = *impl_;
  if (m.ndt) return m.ndt->num_voxels();
  if (m.points) return m.points->size();
  return m.prev_body.size();
}

size_t LocalMap::memory_bytes() const {
  const Impl& m = *impl_;
  if (m.ndt)
    return m.ndt->memory_bytes() + m.ndt_coarse->memory_bytes() + (m.ndt_fine ? m.ndt_fine->memory_bytes() : 0);
  if (m.points) return m.points->size() * 40;
  return m.prev_body.size() * 24;
}

}  // namespace wearmap
