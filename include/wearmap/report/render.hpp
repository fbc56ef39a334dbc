#pragma once
// Map pictures like the paper's Fig. 6/7: orthographic top (x-y) and side (x-z) views as PNG,
// coloured by height or by sweep index, with the trajectory drawn on the top view.
#include <filesystem>
#include <vector>

#include "wearmap/core/point_cloud.hpp"
#include "wearmap/core/trajectory.hpp"

namespace wearmap {

enum class ColorBy { Height, Sweep, Intensity };
enum class View { Top, Side };

struct RenderOptions {
  View view = View::Top;
  ColorBy color = ColorBy::Height;
  int max_size_px = 1600;          // longer image side
  double pixel_m = 0.0;            // 0 = fit the cloud into max_size_px
  const Trajectory* trajectory = nullptr;  // drawn (top view) when set
};

void render_png(const std::filesystem::path& path, const PointCloud& cloud, const RenderOptions& options);

}  // namespace wearmap
