#pragma once
// ROS1 bag support, the part that needs no ROS headers: sensor_msgs/PointCloud2 point data of any
// field layout -> PointCloud. (Reading bags themselves: open_recording() / describe_recording().)
#include <cstdint>
#include <string>
#include <vector>

#include "wearmap/core/point_cloud.hpp"

namespace wearmap {

// sensor_msgs/PointField: datatype 1 INT8, 2 UINT8, 3 INT16, 4 UINT16, 5 INT32, 6 UINT32,
// 7 FLOAT32, 8 FLOAT64.
struct Cloud2Field {
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = 0;
  uint32_t count = 1;
};

// The layout of a sensor_msgs/PointCloud2 and a view of its data (not owned).
struct Cloud2View {
  uint32_t height = 1, width = 0;
  uint32_t point_step = 0, row_step = 0;  // bytes; padding allowed
  bool is_bigendian = false;
  std::vector<Cloud2Field> fields;
  const uint8_t* data = nullptr;
  size_t size = 0;
};

struct Cloud2Result {
  PointCloud cloud;            // x y z; intensity, ring, time when present; other scalar fields as extra
  // Seconds to add to the header stamp to get the time of the first point: per-point times are
  // relative to the stamp (Velodyne driver 'time' float seconds, Ouster 't' uint32 ns) and may be
  // negative (stamp at the end of the sweep); cloud.time is shifted to start at 0.
  double first_point_offset_s = 0.0;
  std::string time_field;      // "time", "t" or "" (none)
  size_t dropped_nonfinite = 0;  // points with NaN / Inf x, y or z (is_dense false)
};

// Throws wearmap::Error("", reason) when x / y / z are missing, a field lies outside point_step,
// a type is unknown or the data is shorter than the layout says.
Cloud2Result cloud_from_pointcloud2(const Cloud2View& msg);

}  // namespace wearmap
