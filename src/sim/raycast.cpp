#include "wearmap/sim/raycast.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wearmap::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Vector3d safe_inverse(const Eigen::Vector3d& d) {
  Eigen::Vector3d inv;
  for (int i = 0; i < 3; ++i) inv[i] = 1.0 / (d[i] == 0.0 ? 1e-300 : d[i]);
  return inv;
}

// Slab test; returns the entry/exit distances.
inline bool slab(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& o,
                 const Eigen::Vector3d& inv, double& t_near, double& t_far) {
  t_near = -kInf;
  t_far = kInf;
  for (int i = 0; i < 3; ++i) {
    double t1 = (lo[i] - o[i]) * inv[i], t2 = (hi[i] - o[i]) * inv[i];
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
  }
  return t_near <= t_far;
}

double surface_area(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d e = (hi - lo).cwiseMax(0.0);
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}

}  // namespace

RayCaster::RayCaster(const std::vector<SiteBox>& boxes) {
  prims_.reserve(boxes.size());
  for (size_t i = 0; i < boxes.size(); ++i) {
    const SiteBox& b = boxes[i];
    Prim p;
    p.index = static_cast<int>(i);
    p.c = 0.5 * (b.min + b.max);
    p.h = 0.5 * (b.max - b.min);
    p.rotated = b.yaw_rad != 0.0;
    p.cos_yaw = std::cos(b.yaw_rad);
    p.sin_yaw = std::sin(b.yaw_rad);
    const double hx = std::abs(p.cos_yaw) * p.h.x() + std::abs(p.sin_yaw) * p.h.y();
    const double hy = std::abs(p.sin_yaw) * p.h.x() + std::abs(p.cos_yaw) * p.h.y();
    const Eigen::Vector3d hull(hx, hy, p.h.z());
    p.lo = p.rotated ? Eigen::Vector3d(p.c - hull) : b.min;
    p.hi = p.rotated ? Eigen::Vector3d(p.c + hull) : b.max;
    prims_.push_back(p);
  }
  if (prims_.empty()) return;
  nodes_.reserve(2 * prims_.size());
  nodes_.push_back({});
  build(0, 0, static_cast<int>(prims_.size()), 0);
}

void RayCaster::build(int node, int first, int count, int depth) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = Eigen::Vector3d::Constant(-kInf);
  Eigen::Vector3d clo = lo, chi = hi;
  for (int i = first; i < first + count; ++i) {
    lo = lo.cwiseMin(prims_[i].lo);
    hi = hi.cwiseMax(prims_[i].hi);
    const Eigen::Vector3d c = 0.5 * (prims_[i].lo + prims_[i].hi);
    clo = clo.cwiseMin(c);
    chi = chi.cwiseMax(c);
  }
  nodes_[node].lo = lo;
  nodes_[node].hi = hi;
  if (count <= 2) {
    nodes_[node].first = first;
    nodes_[node].count = count;
    return;
  }
  // Binned surface-area heuristic over the centroid bounds.
  constexpr int kBins = 16;
  double best_cost = kInf;
  int best_axis = -1;
  double best_split = 0.0;
  for (int axis = 0; axis < 3; ++axis) {
    const double extent = chi[axis] - clo[axis];
    if (extent <= 0.0) continue;
    struct Bin {
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = Eigen::Vector3d::Constant(-kInf);
      int n = 0;
    } bins[kBins];
    for (int i = first; i < first + count; ++i) {
      const double c = 0.5 * (prims_[i].lo[axis] + prims_[i].hi[axis]);
      const int b = std::min(kBins - 1, static_cast<int>(kBins * (c - clo[axis]) / extent));
      bins[b].lo = bins[b].lo.cwiseMin(prims_[i].lo);
      bins[b].hi = bins[b].hi.cwiseMax(prims_[i].hi);
      ++bins[b].n;
    }
    for (int s = 1; s < kBins; ++s) {
      Bin l, r;
      for (int b = 0; b < s; ++b) l.lo = l.lo.cwiseMin(bins[b].lo), l.hi = l.hi.cwiseMax(bins[b].hi), l.n += bins[b].n;
      for (int b = s; b < kBins; ++b) r.lo = r.lo.cwiseMin(bins[b].lo), r.hi = r.hi.cwiseMax(bins[b].hi), r.n += bins[b].n;
      if (l.n == 0 || r.n == 0) continue;
      const double cost = l.n * surface_area(l.lo, l.hi) + r.n * surface_area(r.lo, r.hi);
      if (cost < best_cost) {
        best_cost = cost;
        best_axis = axis;
        best_split = clo[axis] + extent * s / kBins;
      }
    }
  }
  int mid = first + count / 2;
  if (best_axis >= 0 && depth < 40) {  // past depth 40 split by count: the stack stays < 64 deep
    auto it = std::partition(prims_.begin() + first, prims_.begin() + first + count, [&](const Prim& p) {
      return 0.5 * (p.lo[best_axis] + p.hi[best_axis]) < best_split;
    });
    mid = static_cast<int>(it - prims_.begin());
  }
  if (mid == first || mid == first + count) mid = first + count / 2;  // all centroids equal
  const int left = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  nodes_.push_back({});
  nodes_[node].first = left;
  nodes_[node].count = 0;
  build(left, first, mid - first, depth + 1);
  build(left + 1, mid, first + count - mid, depth + 1);
}

bool RayCaster::hit_prim(const Prim& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                         double& t, Eigen::Vector3d& n) const {
  // Into the box frame (centred, unrotated).
  Eigen::Vector3d lo = o - p.c, ld = d;
  if (p.rotated) {
    lo = Eigen::Vector3d(p.cos_yaw * lo.x() + p.sin_yaw * lo.y(), -p.sin_yaw * lo.x() + p.cos_yaw * lo.y(), lo.z());
    ld = Eigen::Vector3d(p.cos_yaw * d.x() + p.sin_yaw * d.y(), -p.sin_yaw * d.x() + p.cos_yaw * d.y(), d.z());
  }
  double t_near = -kInf, t_far = kInf;
  int axis = 0;
  for (int i = 0; i < 3; ++i) {
    const double inv = 1.0 / (ld[i] == 0.0 ? 1e-300 : ld[i]);
    double t1 = (-p.h[i] - lo[i]) * inv, t2 = (p.h[i] - lo[i]) * inv;
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) t_near = t1, axis = i;
    t_far = std::min(t_far, t2);
  }
  if (t_near > t_far || t_near < t_min) return false;  // missed, behind, or the origin is inside
  t = t_near;
  Eigen::Vector3d ln = Eigen::Vector3d::Zero();
  ln[axis] = ld[axis] > 0.0 ? -1.0 : 1.0;
  n = p.rotated ? Eigen::Vector3d(p.cos_yaw * ln.x() - p.sin_yaw * ln.y(), p.sin_yaw * ln.x() + p.cos_yaw * ln.y(), ln.z())
                : ln;
  return true;
}

bool RayCaster::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max,
                     RayHit& hit) const {
  if (nodes_.empty()) return false;
  const Eigen::Vector3d inv = safe_inverse(d);
  double best = t_max;
  bool found = false;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    double tn, tf;
    if (!slab(node.lo, node.hi, o, inv, tn, tf) || tn > best || tf < t_min) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        double t;
        Eigen::Vector3d n;
        if (hit_prim(prims_[i], o, d, t_min, t, n) && t <= best) {
          best = t;
          hit.range = t;
          hit.normal = n;
          hit.box = prims_[i].index;
          found = true;
        }
      }
      continue;
    }
    // Visit the nearer child first: push it last.
    const int l = node.first, r = node.first + 1;
    double tl_n, tl_f, tr_n, tr_f;
    const bool hl = slab(nodes_[l].lo, nodes_[l].hi, o, inv, tl_n, tl_f) && tl_n <= best && tl_f >= t_min;
    const bool hr = slab(nodes_[r].lo, nodes_[r].hi, o, inv, tr_n, tr_f) && tr_n <= best && tr_f >= t_min;
    if (hl && hr) {
      if (tl_n < tr_n) {
        stack[top++] = r;
        stack[top++] = l;
      } else {
        stack[top++] = l;
        stack[top++] = r;
      }
    } else if (hl) {
      stack[top++] = l;
    } else if (hr) {
      stack[top++] = r;
    }
  }
  return found;
}

bool RayCaster::cast_brute_force(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max,
                                 RayHit& hit) const {
  double best = t_max;
  bool found = false;
  for (const Prim& p : prims_) {
    double t;
    Eigen::Vector3d n;
    if (hit_prim(p, o, d, t_min, t, n) && t <= best) {
      best = t;
      hit = {t, n, p.index};
      found = true;
    }
  }
  return found;
}

}  // namespace wearmap::sim
