#pragma once
// Exact ray casting against the site's boxes, accelerated by a bounding-volume hierarchy
// (binned SAH, <= 2 boxes per leaf, closest-first traversal with early exit).
#include <Eigen/Core>
#include <vector>

#include "wearmap/sim/site.hpp"

namespace wearmap::sim {

struct RayHit {
  double range = 0.0;                              // distance along the unit direction (m)
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // outward unit normal of the face hit
  int box = -1;                                    // index into the site's boxes
};

class RayCaster {
 public:
  explicit RayCaster(const std::vector<SiteBox>& boxes);

  // Closest entry into a box along origin + t * dir with t in [t_min, t_max]; dir must be unit.
  // Boxes containing the origin are ignored (a sensor never sees the inside of a solid).
  bool cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min, double t_max,
            RayHit& hit) const;
  // The same by testing every box (for tests of the hierarchy).
  bool cast_brute_force(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min,
                        double t_max, RayHit& hit) const;
  size_t node_count() const { return nodes_.size(); }

 private:
  struct Prim {                 // a box in its own frame: centre, half sizes, yaw
    Eigen::Vector3d lo, hi;     // world bounds (axis-aligned hull)
    Eigen::Vector3d c, h;       // centre and half extents in the box frame
    double cos_yaw = 1.0, sin_yaw = 0.0;
    bool rotated = false;
    int index = 0;
  };
  struct Node {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
    int first = 0;  // leaf: first primitive; inner: index of the left child (right = left + 1)
    int count = 0;  // > 0 for leaves
  };
  bool hit_prim(const Prim& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double& t,
                Eigen::Vector3d& n) const;
  void build(int node, int first, int count, int depth);

  std::vector<Prim> prims_;
  std::vector<Node> nodes_;
};

}  // namespace wearmap::sim
