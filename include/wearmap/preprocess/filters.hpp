#pragma once
// Per-sweep filters: voxel-grid downsampling, range / box crops, rigid transforms.
#include <Eigen/Geometry>
#include <vector>

#include "wearmap/core/point_cloud.hpp"

namespace wearmap {

// Centroid per cubic voxel of edge voxel_m (radix sort of voxel keys; large clouds are reduced in
// parallel over num_threads). Attributes:
// intensity and time averaged, ring and sweep of the first point of the voxel, extras averaged.
// The output order is deterministic (sorted by voxel x, then y, then z; independent of num_threads).
// Non-finite points are ignored. voxel_m <= 0 -> usage_error. num_threads <= 0 = all cores.
PointCloud voxel_downsample(const PointCloud& cloud, double voxel_m, int num_threads = 1);
// Positions only, into `out` (its memory reused call after call): the same centroids in the same
// order as voxel_downsample(cloud, voxel_m).xyz, bit for bit, without the attributes (the
// registration and the evaluation use only the positions). Serial.
void voxel_downsample_xyz(const std::vector<Eigen::Vector3d>& xyz, double voxel_m, std::vector<Eigen::Vector3d>& out);

// Keeps points whose distance from the origin is in [min_m, max_m]; needs 0 <= min_m <= max_m.
PointCloud crop_range(const PointCloud& cloud, double min_m, double max_m);
// Keeps the points inside (keep_inside, boundary included) or outside the box; non-finite dropped.
PointCloud crop_box(const PointCloud& cloud, const Eigen::AlignedBox3d& box, bool keep_inside = true);
// Drops points with a non-finite coordinate; returns how many were dropped through `dropped`.
PointCloud remove_nonfinite(const PointCloud& cloud, size_t* dropped = nullptr);

PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& T_dst_src);
void transform_in_place(PointCloud& cloud, const Eigen::Isometry3d& T_dst_src);

}  // namespace wearmap
