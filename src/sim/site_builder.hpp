#pragma once
// Helpers that build sites from rooms: walls with door gaps, desks, reference slabs.
#include <string>
#include <vector>

#include "wearmap/sim/site.hpp"

namespace wearmap::sim_detail {

struct Door {
  double from = 0.0, to = 0.0;  // along the wall (m)
  double height = 2.1;          // top of the opening (m above the wall's bottom)
};

class SiteBuilder {
 public:
  explicit SiteBuilder(sim::Site& site) : site_(site) {}

  void box(double x0, double y0, double z0, double x1, double y1, double z1, double reflectivity = 0.5);
  // A rotated box: centre (cx, cy), size sx x sy, z in [z0, z1], yaw in degrees.
  void yawed_box(double cx, double cy, double sx, double sy, double z0, double z1, double yaw_deg,
                 double reflectivity = 0.5);
  // A wall running along x from x0 to x1, thickness y0..y1, z0..z1, with door openings.
  void wall_x(double x0, double x1, double y0, double y1, double z0, double z1,
              const std::vector<Door>& doors = {});
  // A wall running along y from y0 to y1, thickness x0..x1.
  void wall_y(double y0, double y1, double x0, double x1, double z0, double z1,
              const std::vector<Door>& doors = {});
  // A desk: top slab (0.03 m) at `height` and two end panels; long side along y.
  void desk_y(double x0, double x1, double y0, double y1, double height = 0.75);

  // Reference between two surfaces perpendicular to `axis` (0 x, 1 y, 2 z) at coordinates a and b;
  // the boxes are 0.3 m slabs around each surface spanning lo..hi on the other two axes.
  void reference(const std::string& name, int axis, double a, double b, const Eigen::Vector2d& lo,
                 const Eigen::Vector2d& hi);
  // Same, with separate spans for the two surfaces.
  void reference(const std::string& name, int axis, double a, const Eigen::Vector2d& lo_a,
                 const Eigen::Vector2d& hi_a, double b, const Eigen::Vector2d& lo_b,
                 const Eigen::Vector2d& hi_b);

 private:
  sim::Site& site_;
};

}  // namespace wearmap::sim_detail
