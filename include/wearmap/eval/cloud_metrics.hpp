#pragma once
// Relative accuracy (the paper's Table 4): nearest-neighbour (k=1) distances from an aligned sweep
// to a fixed cloud.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "wearmap/preprocess/kdtree.hpp"

namespace wearmap {

struct CloudDistanceStats {
  size_t points = 0;
  double rmse_m = 0.0;         // over all points (the paper's measure)
  double inlier_rmse_m = 0.0;  // over points with distance <= max_correspondence_m
  double fitness = 0.0;        // fraction of points with distance <= max_correspondence_m
  double mean_m = 0.0;
};

CloudDistanceStats nn_distance_stats(const std::vector<Eigen::Vector3d>& aligned, const KdTree& fixed,
                                     double max_correspondence_m, int num_threads = 1);

// The same with any exact nearest-neighbour search: nearest_sq(p) returns the squared distance from
// p to the fixed cloud's closest point (called concurrently from num_threads threads).
CloudDistanceStats nn_distance_stats(const std::vector<Eigen::Vector3d>& aligned,
                                     const std::function<double(const Eigen::Vector3d&)>& nearest_sq,
                                     double max_correspondence_m, int num_threads = 1);

// The statistics of given squared nearest-neighbour distances, d2[i] for point i (the sums in
// point order: what nn_distance_stats() computes from the distances it finds).
CloudDistanceStats distance_stats_from_sq(const std::vector<double>& d2, double max_correspondence_m);

}  // namespace wearmap
