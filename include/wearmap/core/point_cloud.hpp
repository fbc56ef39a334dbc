#pragma once
// The point cloud of wearmap: structure of arrays.
//
// xyz is double. Georeferenced maps live in world frames with 6-7 digit coordinates (UTM); a float
// has a 0.5 m ulp at 5e6 m, so float xyz would lose the millimetres LAS keeps. Registration
// converts its (small, downsampled) working sets as it likes; storage stays exact.
// Optional per-point attributes are either empty or exactly size() long.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace wearmap {

struct ExtraField {
  std::string name;             // e.g. "nx", "reflectivity": fields a reader met and kept
  std::vector<double> values;   // one per point
};

struct PointCloud {
  std::vector<Eigen::Vector3d> xyz;  // metres, in the cloud's frame
  std::vector<float> intensity;      // sensor units (VLP-16: 0..255)
  std::vector<uint16_t> ring;        // laser index (VLP-16: 0..15, bottom to top)
  std::vector<double> time;          // seconds from the sweep's first point (maps: absolute time)
  std::vector<uint32_t> sweep;       // index of the sweep a map point came from
  std::vector<ExtraField> extra;     // any other per-point scalar field

  size_t size() const { return xyz.size(); }
  bool empty() const { return xyz.empty(); }
  bool has_intensity() const { return !intensity.empty(); }
  bool has_ring() const { return !ring.empty(); }
  bool has_time() const { return !time.empty(); }
  bool has_sweep() const { return !sweep.empty(); }

  void reserve(size_t n);
  void clear();
  // Keeps the points whose index is listed (in that order), with all their attributes.
  PointCloud select(const std::vector<size_t>& indices) const;
  // Appends other (attributes present in only one side are filled with zeros).
  void append(const PointCloud& other);
  // Throws wearmap::Error if an attribute's length differs from size().
  void check_consistent() const;
  const ExtraField* find_extra(const std::string& name) const;
};

}  // namespace wearmap
