#pragma once
// Map pictures like the paper's Fig. 6/7: orthographic top (x-y) and side (x-z) views as PNG,
// coloured by height or by sweep index, with the trajectory drawn on the top view.
#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <vector>

#include "wearmap/core/chunked_cloud.hpp"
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
  bool dark_background = false;    // white (default) or near-black background
  // Only points with z <= max_z are drawn (a floor-plan cut); the others count for nothing (not
  // for the bounds, not for the colour range): the same picture as of a copy holding just those.
  double max_z = std::numeric_limits<double>::infinity();
};

// Layout: the points occupy a (cols x rows) area starting kRenderMarginPx from the left and top;
// cols = floor(extent_u / pixel_m) + 1 with u = x, and v = y (top) or z (side) pointing up. A point
// (u, v) lands in column margin + floor((u - u_min) / pixel_m) and row
// margin + rows - 1 - floor((v - v_min) / pixel_m). Below the points, a strip of kRenderLegendPx
// holds the scale bar (metres) and the colour bar. Bounds cover the finite points (and the
// trajectory in the top view). Colours: the turbo colormap over the 1st..99th percentile of the
// value (height z, sweep index or intensity), clamped. One pixel per point; where several points
// meet, the top view keeps the highest, the side view (looking along +y) the one with smallest y.
constexpr int kRenderMarginPx = 10;
constexpr int kRenderLegendPx = 40;

struct RenderInfo {
  int width = 0, height = 0;
  double pixel_m = 0.0;
  double u_min = 0.0, v_min = 0.0;  // world coordinates of the first column / last point row
  double value_lo = 0.0, value_hi = 0.0;  // colour range
  size_t points_drawn = 0;
};

// Throws usage_error for an empty cloud, a missing colour attribute or max_size_px < 100, and
// wearmap::Error when the file cannot be written (atomically).
RenderInfo render_png(const std::filesystem::path& path, const PointCloud& cloud, const RenderOptions& options);
// The same picture of a cloud that may be on disk (two passes over its chunks).
RenderInfo render_png(const std::filesystem::path& path, const ChunkedCloud& cloud, const RenderOptions& options);

// Turbo colormap (Mikhailov 2019) as sRGB bytes, t clamped to [0, 1].
std::array<uint8_t, 3> turbo_rgb(double t);

}  // namespace wearmap
