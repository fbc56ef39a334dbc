#include "site_builder.hpp"

#include <algorithm>
#include <cmath>

namespace wearmap::sim_detail {

void SiteBuilder::box(double x0, double y0, double z0, double x1, double y1, double z1, double reflectivity) {
  sim::SiteBox b;
  b.min = {std::min(x0, x1), std::min(y0, y1), std::min(z0, z1)};
  b.max = {std::max(x0, x1), std::max(y0, y1), std::max(z0, z1)};
  b.reflectivity = reflectivity;
  site_.boxes.push_back(b);
}

void SiteBuilder::yawed_box(double cx, double cy, double sx, double sy, double z0, double z1, double yaw_deg,
                            double reflectivity) {
  sim::SiteBox b;
  b.min = {cx - 0.5 * sx, cy - 0.5 * sy, z0};
  b.max = {cx + 0.5 * sx, cy + 0.5 * sy, z1};
  b.yaw_rad = yaw_deg * M_PI / 180.0;
  b.reflectivity = reflectivity;
  site_.boxes.push_back(b);
}

void SiteBuilder::wall_x(double x0, double x1, double y0, double y1, double z0, double z1,
                         const std::vector<Door>& doors) {
  std::vector<Door> sorted = doors;
  std::sort(sorted.begin(), sorted.end(), [](const Door& a, const Door& b) { return a.from < b.from; });
  double x = x0;
  for (const Door& d : sorted) {
    if (d.from > x) box(x, y0, z0, d.from, y1, z1, 0.6);
    if (z0 + d.height < z1) box(d.from, y0, z0 + d.height, d.to, y1, z1, 0.6);  // lintel
    x = d.to;
  }
  if (x < x1) box(x, y0, z0, x1, y1, z1, 0.6);
}

void SiteBuilder::wall_y(double y0, double y1, double x0, double x1, double z0, double z1,
                         const std::vector<Door>& doors) {
  std::vector<Door> sorted = doors;
  std::sort(sorted.begin(), sorted.end(), [](const Door& a, const Door& b) { return a.from < b.from; });
  double y = y0;
  for (const Door& d : sorted) {
    if (d.from > y) box(x0, y, z0, x1, d.from, z1, 0.6);
    if (z0 + d.height < z1) box(x0, d.from, z0 + d.height, x1, d.to, z1, 0.6);
    y = d.to;
  }
  if (y < y1) box(x0, y, z0, x1, y1, z1, 0.6);
}

void SiteBuilder::desk_y(double x0, double x1, double y0, double y1, double height) {
  const double panel = 0.05;
  box(x0, y0, height - 0.03, x1, y1, height, 0.45);
  box(x0, y0, 0.0, x1, y0 + panel, height - 0.03, 0.45);
  box(x0, y1 - panel, 0.0, x1, y1, height - 0.03, 0.45);
}

namespace {
Box slab(int axis, double c, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const double half = 0.15;  // 0.3 m thick slab around the surface
  Box b;
  int k = 0;
  for (int i = 0; i < 3; ++i) {
    if (i == axis) {
      b.min[i] = c - half;
      b.max[i] = c + half;
    } else {
      b.min[i] = lo[k];
      b.max[i] = hi[k];
      ++k;
    }
  }
  return b;
}
}  // namespace

void SiteBuilder::reference(const std::string& name, int axis, double a, double b, const Eigen::Vector2d& lo,
                            const Eigen::Vector2d& hi) {
  reference(name, axis, a, lo, hi, b, lo, hi);
}

void SiteBuilder::reference(const std::string& name, int axis, double a, const Eigen::Vector2d& lo_a,
                            const Eigen::Vector2d& hi_a, double b, const Eigen::Vector2d& lo_b,
                            const Eigen::Vector2d& hi_b) {
  ReferenceDistance r;
  r.name = name;
  r.between = {slab(axis, a, lo_a, hi_a), slab(axis, b, lo_b, hi_b)};
  r.value_m = std::abs(b - a);  // checked against the geometry by reference_value in the tests
  site_.references.push_back(r);
}

}  // namespace wearmap::sim_detail
