// sensor_msgs/PointCloud2 point data of any layout -> PointCloud (no ROS headers needed).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "wearmap/core/error.hpp"
#include "wearmap/io/bag.hpp"

namespace wearmap {

namespace {

size_t type_size(uint8_t datatype) {
  switch (datatype) {
    case 1: case 2: return 1;
    case 3: case 4: return 2;
    case 5: case 6: case 7: return 4;
    case 8: return 8;
  }
  return 0;
}

// One scalar of a field as double; bytes swapped when the message's endianness is not the host's
// (wearmap builds for little-endian hosts).
double read_value(const uint8_t* p, uint8_t datatype, bool swap) {
  uint8_t b[8];
  const size_t n = type_size(datatype);
  if (swap) for (size_t i = 0; i < n; ++i) b[i] = p[n - 1 - i];
  else std::memcpy(b, p, n);
  switch (datatype) {
    case 1: { int8_t v; std::memcpy(&v, b, 1); return v; }
    case 2: return b[0];
    case 3: { int16_t v; std::memcpy(&v, b, 2); return v; }
    case 4: { uint16_t v; std::memcpy(&v, b, 2); return v; }
    case 5: { int32_t v; std::memcpy(&v, b, 4); return v; }
    case 6: { uint32_t v; std::memcpy(&v, b, 4); return v; }
    case 7: { float v; std::memcpy(&v, b, 4); return v; }
    case 8: { double v; std::memcpy(&v, b, 8); return v; }
  }
  return 0.0;
}

std::string field_list(const Cloud2View& m) {
  std::string s;
  for (const auto& f : m.fields) s += (s.empty() ? "" : " ") + f.name;
  return s.empty() ? "none" : s;
}

}  // namespace

Cloud2Result cloud_from_pointcloud2(const Cloud2View& m) {
  Cloud2Result r;
  const size_t n = static_cast<size_t>(m.width) * m.height;
  const Cloud2Field *fx = nullptr, *fy = nullptr, *fz = nullptr, *fi = nullptr, *fr = nullptr, *ft = nullptr;
  std::vector<const Cloud2Field*> extras;
  for (const auto& f : m.fields) {
    if (type_size(f.datatype) == 0)
      throw Error("", "PointCloud2 field '" + f.name + "' has unknown datatype " + std::to_string(f.datatype));
    if (static_cast<uint64_t>(f.offset) + type_size(f.datatype) * std::max<uint32_t>(f.count, 1) > m.point_step)
      throw Error("", "PointCloud2 field '" + f.name + "' (offset " + std::to_string(f.offset) +
                          ") does not fit in point_step " + std::to_string(m.point_step));
    if (f.count == 0) continue;
    if (f.name == "x") fx = &f;
    else if (f.name == "y") fy = &f;
    else if (f.name == "z") fz = &f;
    else if (f.name == "intensity") fi = &f;
    else if (f.name == "ring") fr = &f;
    else if (f.name == "time" && !ft) ft = &f;
    else if (f.name == "t" && !ft) ft = &f;
    else if (f.count == 1 && !f.name.empty() && f.name != "_") extras.push_back(&f);
  }
  if (!fx || !fy || !fz)
    throw Error("", "PointCloud2 without x, y and z fields (fields: " + field_list(m) + ")");
  if (n == 0) return r;
  if (m.row_step < static_cast<uint64_t>(m.width) * m.point_step)
    throw Error("", "PointCloud2 row_step " + std::to_string(m.row_step) + " < width x point_step");
  const uint64_t need = static_cast<uint64_t>(m.height - 1) * m.row_step + static_cast<uint64_t>(m.width) * m.point_step;
  if (m.size < need)
    throw Error("", "PointCloud2 data has " + std::to_string(m.size) + " bytes, its layout needs " + std::to_string(need));

  const bool swap = m.is_bigendian;
  // 't' (Ouster) counts nanoseconds; 'time' (Velodyne driver) seconds.
  const double time_scale = ft && ft->name == "t" ? 1e-9 : 1.0;
  r.time_field = ft ? ft->name : "";
  PointCloud& c = r.cloud;
  c.xyz.reserve(n);
  if (fi) c.intensity.reserve(n);
  if (fr) c.ring.reserve(n);
  if (ft) c.time.reserve(n);
  for (const auto* f : extras) c.extra.push_back({f->name, {}});
  double tmin = std::numeric_limits<double>::infinity();
  for (uint32_t row = 0; row < m.height; ++row) {
    for (uint32_t col = 0; col < m.width; ++col) {
      const uint8_t* p = m.data + static_cast<size_t>(row) * m.row_step + static_cast<size_t>(col) * m.point_step;
      const Eigen::Vector3d xyz(read_value(p + fx->offset, fx->datatype, swap), read_value(p + fy->offset, fy->datatype, swap),
                                read_value(p + fz->offset, fz->datatype, swap));
      if (!xyz.allFinite()) {
        ++r.dropped_nonfinite;
        continue;
      }
      c.xyz.push_back(xyz);
      if (fi) c.intensity.push_back(static_cast<float>(read_value(p + fi->offset, fi->datatype, swap)));
      if (fr) {  // NaN ring -> 0 (casting NaN to an integer is undefined)
        const double ring = read_value(p + fr->offset, fr->datatype, swap);
        c.ring.push_back(ring >= 0.0 ? static_cast<uint16_t>(std::min(ring, 65535.0)) : uint16_t{0});
      }
      if (ft) {
        const double t = read_value(p + ft->offset, ft->datatype, swap) * time_scale;
        if (!std::isfinite(t)) throw Error("", "PointCloud2 field '" + ft->name + "' holds a non-finite time");
        c.time.push_back(t);
        if (t < tmin) tmin = t;
      }
      for (size_t e = 0; e < extras.size(); ++e)
        c.extra[e].values.push_back(read_value(p + extras[e]->offset, extras[e]->datatype, swap));
    }
  }
  if (ft && !c.time.empty()) {
    r.first_point_offset_s = tmin;
    if (tmin != 0.0)
      for (double& t : c.time) t -= tmin;
  }
  return r;
}

}  // namespace wearmap
