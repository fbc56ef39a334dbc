// The built-in sites. Coordinates are the free interior (m); walls have thickness (inner 0.2 m,
// outer 0.3 m), door openings are 1.0 m x 2.1 m, floors are at z = 0.
#include "site_builder.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::sim {
namespace {
using sim_detail::Door;
using sim_detail::SiteBuilder;
using V2 = Eigen::Vector2d;

// The paper's floor: lecture room R1 (8.95 x 6.95 x 3.0) with a back and a front door on a
// 22 m x 2.2 m corridor (suspended ceiling at 2.75 m), lab R2 (7.2 x 6.95) next to it, lab R3,
// two rooms across the corridor and a stair hall with two flights.
Site university_floor() {
  Site s;
  s.name = "university-floor";
  SiteBuilder b(s);
  // Floor, ceilings (the stair hall is double height).
  b.box(-0.3, -6.5, -0.3, 22.3, 9.65, 0.0, 0.3);
  b.box(-0.3, -6.5, 3.0, 15.2, 9.65, 3.3, 0.7);
  b.box(15.2, -0.2, 3.0, 22.3, 9.65, 3.3, 0.7);
  b.box(15.2, -6.5, 6.0, 22.3, -0.2, 6.3, 0.7);
  b.box(0.0, 0.0, 2.75, 22.0, 2.2, 3.0, 0.75);  // corridor's suspended ceiling
  // Outer walls.
  b.wall_y(-6.5, 9.65, -0.3, 0.0, 0.0, 3.0);
  b.wall_y(-0.2, 9.65, 22.0, 22.3, 0.0, 3.0);
  b.wall_y(-6.5, -0.2, 22.0, 22.3, 0.0, 6.0);
  b.wall_x(0.0, 22.0, 9.35, 9.65, 0.0, 3.0);
  b.wall_x(0.0, 15.2, -6.5, -6.2, 0.0, 3.0);
  b.wall_x(15.2, 22.0, -6.5, -6.2, 0.0, 6.0);
  // Corridor walls: R1 back door, R1 front door, R2, R3 (north); R4, R5, stair opening (south).
  b.wall_x(0.0, 22.0, 2.2, 2.4, 0.0, 3.0,
           {{1.0, 2.0, 2.1}, {7.0, 8.0, 2.1}, {10.0, 11.0, 2.1}, {18.0, 19.0, 2.1}});
  b.wall_x(0.0, 22.0, -0.2, 0.0, 0.0, 3.0, {{6.0, 7.0, 2.1}, {12.5, 13.5, 2.1}, {15.4, 17.4, 2.75}});
  b.wall_x(15.2, 22.0, -0.2, 0.0, 3.3, 6.0);
  // Room partitions.
  b.wall_y(2.4, 9.35, 8.95, 9.15, 0.0, 3.0);
  b.wall_y(2.4, 9.35, 16.35, 16.55, 0.0, 3.0);
  b.wall_y(-6.2, -0.2, 8.0, 8.2, 0.0, 3.0);
  b.wall_y(-6.2, -0.2, 15.0, 15.2, 0.0, 3.0);
  b.wall_y(-6.2, -0.2, 15.0, 15.2, 3.3, 6.0);
  // Engaged pillars in the corridor walls.
  for (double x : {9.0, 16.3}) b.box(x, 2.0, 0.0, x + 0.4, 2.2, 2.75, 0.55);
  for (double x : {7.9, 14.6}) b.box(x, 0.0, 0.0, x + 0.4, 0.2, 2.75, 0.55);

  // R1 lecture room: four desk rows facing the whiteboard on the east wall, cabinets, a lectern.
  for (double x : {2.4, 3.6, 4.8, 6.0}) {
    b.desk_y(x, x + 0.5, 3.8, 5.9);
    b.desk_y(x, x + 0.5, 5.9, 8.0);
  }
  b.box(0.0, 6.2, 0.0, 0.45, 8.2, 2.0, 0.4);    // cabinets on the west wall
  b.box(8.9, 4.5, 0.9, 8.95, 7.5, 2.1, 0.85);   // whiteboard
  b.yawed_box(8.3, 3.6, 0.6, 0.5, 0.0, 1.1, 25.0, 0.4);  // lectern, turned towards the class
  // R2 lab: bench island with a shelf, cabinets on the north wall, a shelf on the west wall.
  b.box(11.5, 4.6, 0.0, 13.6, 6.8, 0.9, 0.45);
  b.box(12.5, 4.6, 0.9, 12.6, 6.8, 1.5, 0.45);
  b.box(11.8, 8.75, 0.0, 13.8, 9.35, 2.0, 0.4);
  b.box(9.15, 3.0, 0.0, 9.55, 4.5, 1.8, 0.4);
  b.yawed_box(15.5, 8.6, 0.8, 0.6, 0.0, 1.6, 35.0, 0.5);  // instrument rack, set at an angle
  // R3 lab, R4 and R5 (seen through their doors).
  b.box(17.0, 4.0, 0.0, 21.5, 4.8, 0.9, 0.45);
  b.box(21.4, 6.0, 0.0, 22.0, 9.0, 2.0, 0.4);
  for (double x : {1.0, 3.0, 5.0}) b.desk_y(x, x + 0.6, -5.5, -1.5);
  b.box(9.0, -5.8, 0.0, 14.0, -5.0, 0.9, 0.45);
  b.box(10.5, -3.2, 0.0, 12.5, -2.2, 0.75, 0.45);
  b.box(8.6, -0.8, 0.0, 8.9, -0.4, 3.0, 0.55);  // free-standing pillar in R5
  // Stair: flight 1 rises south from y = -1.6, landing, flight 2 rises north; 0.17 x 0.28 steps.
  for (int i = 0; i < 10; ++i)
    b.box(15.3, -1.6 - 0.28 * (i + 1), 0.0, 17.3, -1.6 - 0.28 * i, 0.17 * (i + 1), 0.35);
  b.box(15.2, -6.2, 0.0, 19.8, -4.4, 1.87, 0.35);
  for (int j = 0; j < 10; ++j)
    b.box(17.7, -4.4 + 0.28 * j, 0.0, 19.7, -4.4 + 0.28 * (j + 1), 1.87 + 0.17 * (j + 1), 0.35);
  b.box(17.4, -4.4, 0.0, 17.6, -1.6, 4.5, 0.6);  // wall between the flights

  // The paper's route: start in R1's north aisle heading west, out by the back door, east along
  // the corridor to the stair foot, to the corridor's end, back west into lab R2 around its
  // bench, out again and into R1 by the front door.
  s.route = {{4.5, 8.7},  {1.5, 8.7},  {1.5, 1.0},  {16.0, 1.0}, {16.0, -0.9}, {16.8, -0.9},
             {16.8, 1.0}, {20.6, 1.0}, {20.6, 1.6}, {10.5, 1.6}, {10.5, 3.6},  {14.6, 3.6},
             {14.6, 7.8}, {10.5, 7.8}, {10.5, 1.6}, {7.5, 1.6},  {7.5, 8.7}};

  // Reference distances: slabs inset from corners, away from doors, furniture and the route.
  b.reference("R1 length", 0, 0.0, 8.95, V2(3.0, 0.3), V2(4.3, 2.6));
  b.reference("R1 width", 1, 2.4, 9.35, V2(2.5, 0.3), V2(6.5, 2.6));
  b.reference("R1 height", 2, 0.0, 3.0, V2(7.95, 5.0), V2(8.65, 7.5));
  b.reference("Corridor width", 1, 0.0, 2.2, V2(2.5, 0.3), V2(5.5, 2.4));
  b.reference("Corridor height", 2, 0.0, V2(2.5, 0.15), V2(5.5, 0.6), 2.75, V2(2.5, 0.3), V2(5.5, 1.9));
  b.reference("R2 length", 0, 9.15, 16.35, V2(5.0, 0.3), V2(8.4, 2.6));
  b.reference("R2 width", 1, 2.4, V2(11.5, 0.3), V2(15.8, 2.6), 9.35, V2(9.6, 0.3), V2(11.5, 2.6));
  b.reference("R2 height", 2, 0.0, 3.0, V2(15.2, 3.5), V2(16.1, 7.0));
  return s;
}

// Two labs off a 16 m x 2.4 m corridor; the walk loops through lab A, the corridor and lab B.
Site lab_corridor() {
  Site s;
  s.name = "lab-corridor";
  SiteBuilder b(s);
  b.box(-0.3, -0.3, -0.3, 16.3, 8.9, 0.0, 0.3);
  b.box(-0.3, -0.3, 3.2, 16.3, 8.9, 3.5, 0.7);
  b.box(0.0, 0.0, 2.8, 16.0, 2.4, 3.2, 0.75);
  b.wall_y(-0.3, 8.9, -0.3, 0.0, 0.0, 3.2);
  b.wall_y(-0.3, 8.9, 16.0, 16.3, 0.0, 3.2);
  b.wall_x(0.0, 16.0, -0.3, 0.0, 0.0, 3.2);
  b.wall_x(0.0, 16.0, 8.6, 8.9, 0.0, 3.2);
  b.wall_x(0.0, 16.0, 2.4, 2.6, 0.0, 3.2, {{1.0, 2.0, 2.1}, {5.5, 6.5, 2.1}, {8.0, 9.0, 2.1}, {13.0, 14.0, 2.1}});
  b.wall_y(2.6, 8.6, 7.0, 7.2, 0.0, 3.2);
  b.box(2.5, 5.0, 0.0, 5.0, 7.0, 0.9, 0.45);     // lab A bench
  b.box(0.0, 7.0, 0.0, 0.5, 8.6, 2.0, 0.4);      // lab A cabinet
  b.box(9.5, 5.0, 0.0, 12.5, 6.5, 0.9, 0.45);    // lab B bench
  b.yawed_box(14.2, 7.6, 1.0, 0.6, 0.0, 1.8, 20.0, 0.4);
  b.box(15.6, 0.0, 0.0, 16.0, 0.4, 2.8, 0.55);   // corridor pillar
  s.route = {{4.0, 4.0}, {6.0, 4.0}, {6.0, 1.6}, {8.5, 1.6}, {8.5, 4.0}, {13.5, 4.0}, {13.5, 0.8},
             {1.5, 0.8}, {1.5, 4.0}};
  b.reference("Lab A length", 0, 0.0, 7.0, V2(3.2, 0.3), V2(6.5, 2.7));
  b.reference("Lab A width", 1, 2.6, 8.6, V2(2.5, 0.3), V2(5.0, 2.7));
  b.reference("Corridor width", 1, 0.0, 2.4, V2(2.5, 0.3), V2(5.0, 2.4));
  b.reference("Lab B length", 0, 7.2, 16.0, V2(4.5, 0.3), V2(6.5, 2.7));
  return s;
}

}  // namespace

std::vector<std::string> builtin_site_names() { return {"university-floor", "lab-corridor"}; }

Site builtin_site(const std::string& name) {
  if (name == "university-floor") return university_floor();
  if (name == "lab-corridor") return lab_corridor();
  throw usage_error("--site", "unknown site '" + name + "' (built-in: university-floor, lab-corridor, or a .yaml file)");
}

}  // namespace wearmap::sim
