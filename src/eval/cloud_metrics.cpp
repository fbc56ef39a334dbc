// Nearest-neighbour distance statistics (the paper's Table 4 measure).
#include "wearmap/eval/cloud_metrics.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cmath>

#include "wearmap/core/error.hpp"

namespace wearmap {

CloudDistanceStats nn_distance_stats(const std::vector<Eigen::Vector3d>& aligned,
                                     const std::function<double(const Eigen::Vector3d&)>& nearest_sq,
                                     double max_correspondence_m, int num_threads) {
  if (!(max_correspondence_m > 0.0))
    throw usage_error("max_correspondence_m", "must be > 0 m, got " + std::to_string(max_correspondence_m));
  if (aligned.empty()) return CloudDistanceStats{};

  // Distances in parallel, sums serially in point order: the result does not depend on num_threads.
  std::vector<double> d2(aligned.size());
  if (num_threads == 1) {
    for (size_t i = 0; i < aligned.size(); ++i) d2[i] = nearest_sq(aligned[i]);
  } else {
    tbb::task_arena arena(num_threads > 0 ? num_threads : tbb::info::default_concurrency());
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, aligned.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i < r.end(); ++i) d2[i] = nearest_sq(aligned[i]);
      });
    });
  }
  return distance_stats_from_sq(d2, max_correspondence_m);
}

CloudDistanceStats nn_distance_stats(const std::vector<Eigen::Vector3d>& aligned, const KdTree& fixed,
                                     double max_correspondence_m, int num_threads) {
  if (!aligned.empty() && fixed.size() == 0 && max_correspondence_m > 0.0)
    throw Error("nn_distance_stats", "the fixed cloud is empty");
  return nn_distance_stats(
      aligned,
      [&fixed](const Eigen::Vector3d& p) {
        size_t idx;
        double d2 = 0.0;
        fixed.nearest(p, &idx, &d2);
        return d2;
      },
      max_correspondence_m, num_threads);
}

CloudDistanceStats distance_stats_from_sq(const std::vector<double>& d2, double max_correspondence_m) {
  if (!(max_correspondence_m > 0.0))
    throw usage_error("max_correspondence_m", "must be > 0 m, got " + std::to_string(max_correspondence_m));
  CloudDistanceStats s;
  s.points = d2.size();
  if (d2.empty()) return s;
  const double max2 = max_correspondence_m * max_correspondence_m;
  double sum2 = 0, sum = 0, in2 = 0;
  size_t inliers = 0;
  for (double v : d2) {
    sum2 += v;
    sum += std::sqrt(v);
    if (v <= max2) in2 += v, ++inliers;
  }
  const double n = static_cast<double>(d2.size());
  s.rmse_m = std::sqrt(sum2 / n);
  s.mean_m = sum / n;
  s.fitness = static_cast<double>(inliers) / n;
  s.inlier_rmse_m = inliers ? std::sqrt(in2 / static_cast<double>(inliers)) : 0.0;
  return s;
}

}  // namespace wearmap
