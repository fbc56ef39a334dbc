// Orthographic map pictures (the paper's Fig. 6/7): top (x-y) and side (x-z) views as PNG.
#include "wearmap/report/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include "raster.hpp"
#include "wearmap/core/atomic_file.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/core/rounding.hpp"

namespace wearmap {

std::array<uint8_t, 3> turbo_rgb(double t) {
  // Polynomial fit of the turbo colormap by Ruofei Du (Google, 2019): channel = sum c_k t^k, k=0..5.
  static const double kR[] = {0.13572138, 4.61539260, -42.66032258, 132.13108234, -152.94239396, 59.28637943};
  static const double kG[] = {0.09140261, 2.19418839, 4.84296658, -14.18503333, 4.27729857, 2.82956604};
  static const double kB[] = {0.10667330, 12.64194608, -60.58204836, 110.36276771, -89.90310912, 27.34824973};
  t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
  auto poly = [t](const double* c) {
    double v = 0.0;
    for (int k = 5; k >= 0; --k) v = v * t + c[k];
    return static_cast<uint8_t>(round_half_away(255.0 * std::clamp(v, 0.0, 1.0)));
  };
  return {poly(kR), poly(kG), poly(kB)};
}

namespace {

// The value to colour by of point i.
double colour_value(const PointCloud& c, ColorBy by, size_t i) {
  switch (by) {
    case ColorBy::Height: return c.xyz[i].z();
    case ColorBy::Sweep: return c.sweep[i];
    case ColorBy::Intensity: return c.intensity[i];
  }
  return 0.0;
}

// Calls f(value) for the finite values of the points drawn (z <= max_z).
template <class F>
void for_each_colour_value(const PointCloud& c, ColorBy by, double max_z, F&& f) {
  const bool cut = max_z < std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < c.size(); ++i) {
    if (cut && !(c.xyz[i].z() <= max_z)) continue;
    const double x = colour_value(c, by, i);
    if (std::isfinite(x)) f(x);
  }
}

// An order-preserving image of a finite double in the integers (IEEE bits, sign folded): its top
// bits are a histogram bin monotone in the value (+0 and -0 share a bin).
uint64_t sortable_bits(double x) {
  x += 0.0;  // -0 -> +0
  uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b >> 63 ? ~b : b | (uint64_t{1} << 63);
}

// 1st and 99th percentile of the finite values of the points drawn: a few stray points must not
// flatten the colours. Exactly the values nth_element gives on a copy of all of them, without the
// copy (a double per point of a map of millions, and its page faults): a histogram over the top 16
// bits of sortable_bits (sign, exponent, 4 mantissa bits: 16 bins an octave) tells the bins of the
// two ranks, and only those bins' values are copied and selected in (the sorted order is bin by bin).
std::pair<double, double> robust_range(const PointCloud& c, ColorBy by, double max_z) {
  if (by == ColorBy::Sweep && !c.has_sweep()) throw usage_error("render", "colour by sweep, but the cloud has no sweep attribute");
  if (by == ColorBy::Intensity && !c.has_intensity())
    throw usage_error("render", "colour by intensity, but the cloud has no intensity");
  constexpr int kShift = 48;
  std::vector<uint32_t> hist(size_t{1} << (64 - kShift), 0);
  size_t count = 0;
  for_each_colour_value(c, by, max_z, [&](double x) {
    ++hist[sortable_bits(x) >> kShift];
    ++count;
  });
  if (count == 0) return {0.0, 1.0};
  const size_t n = count - 1;
  const size_t ilo = static_cast<size_t>(std::floor(0.01 * double(n))), ihi = static_cast<size_t>(std::ceil(0.99 * double(n)));
  // The bin of rank r and the rank of r within it.
  const auto locate = [&hist](size_t r) {
    size_t b = 0;
    while (r >= hist[b]) r -= hist[b++];
    return std::pair<uint64_t, size_t>(b, r);
  };
  const auto [blo, rlo] = locate(ilo);
  const auto [bhi, rhi] = locate(ihi);
  std::vector<double> vlo, vhi;
  vlo.reserve(hist[blo]);
  vhi.reserve(hist[bhi]);
  for_each_colour_value(c, by, max_z, [&](double x) {
    const uint64_t k = sortable_bits(x) >> kShift;
    if (k == blo) vlo.push_back(x);
    if (k == bhi) vhi.push_back(x);
  });
  std::nth_element(vlo.begin(), vlo.begin() + long(rlo), vlo.end());
  std::nth_element(vhi.begin(), vhi.begin() + long(rhi), vhi.end());
  return {vlo[rlo], vhi[rhi]};
}

double nice_length(double max_m) {  // the largest 1/2/5 x 10^k not above max_m
  const double mag = std::pow(10.0, std::floor(std::log10(max_m)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * mag <= max_m) return m * mag;
  return mag;
}

std::string label(double v) {
  char buf[32];
  const double a = std::abs(v);
  std::snprintf(buf, sizeof(buf), a >= 100 || a == std::floor(a) ? "%.0f" : a >= 1 ? "%.1f" : "%.2f", v);
  return buf;
}

void draw_legend(Raster& img, const RenderInfo& info, bool metres, Rgb ink) {
  const int y_bar = img.height - kRenderLegendPx + 14, m = kRenderMarginPx;
  // Scale bar: a round length of at most a quarter of the width.
  const double width_m = (img.width - 2 * m) * info.pixel_m;
  const double len_m = nice_length(std::max(width_m / 4.0, info.pixel_m));
  const int len_px = std::max(1, static_cast<int>(std::lround(len_m / info.pixel_m)));
  img.fill_rect(m, y_bar, m + len_px - 1, y_bar + 3, ink);
  img.fill_rect(m, y_bar - 4, m + 1, y_bar + 7, ink);
  img.fill_rect(m + len_px - 2, y_bar - 4, m + len_px - 1, y_bar + 7, ink);
  img.text(m + len_px + 8, y_bar - 5, label(len_m) + " m", ink);
  // Colour bar with its range, if there is room right of the scale bar.
  const int cb_w = 260, cb_x = img.width - m - cb_w;
  if (cb_x < m + len_px + 8 + Raster::text_width(label(len_m) + " m") + 16) return;
  for (int x = 0; x < cb_w; ++x) img.fill_rect(cb_x + x, y_bar - 8, cb_x + x, y_bar - 1, turbo_rgb(x / double(cb_w - 1)));
  const std::string lo = label(info.value_lo) + (metres ? " m" : ""), hi = label(info.value_hi) + (metres ? " m" : "");
  img.text(cb_x, y_bar + 4, lo, ink);
  img.text(cb_x + cb_w - Raster::text_width(hi), y_bar + 4, hi, ink);
}

}  // namespace

RenderInfo render_png(const std::filesystem::path& path, const PointCloud& cloud, const RenderOptions& o) {
  if (o.max_size_px < 100) throw usage_error("render", "max_size_px must be >= 100, got " + std::to_string(o.max_size_px));
  if (!(o.pixel_m >= 0.0)) throw usage_error("render", "pixel_m must be >= 0");
  cloud.check_consistent();
  const bool top = o.view == View::Top;
  auto uv = [top](const Eigen::Vector3d& p) { return Eigen::Vector2d(p.x(), top ? p.y() : p.z()); };
  // The colour range first: it throws for a missing colour attribute before anything is allocated.
  const std::pair<double, double> range = robust_range(cloud, o.color, o.max_z);
  const bool cut = o.max_z < std::numeric_limits<double>::infinity();
  const auto drawn = [cut, &o](const Eigen::Vector3d& p) { return p.allFinite() && (!cut || p.z() <= o.max_z); };

  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& p : cloud.xyz)
    if (drawn(p)) lo = lo.cwiseMin(uv(p)), hi = hi.cwiseMax(uv(p));
  if (top && o.trajectory)
    for (const auto& s : o.trajectory->poses()) lo = lo.cwiseMin(uv(s.T.translation())), hi = hi.cwiseMax(uv(s.T.translation()));
  if (!lo.allFinite()) lo.setZero(), hi.setOnes();  // nothing to draw: an empty frame
  const Eigen::Vector2d ext = hi - lo;

  RenderInfo info;
  const int m = kRenderMarginPx;
  info.pixel_m = o.pixel_m > 0.0 ? o.pixel_m
                                 : std::max(ext.x() / (o.max_size_px - 2 * m - 1),
                                            ext.y() / (o.max_size_px - 2 * m - kRenderLegendPx - 1));
  if (!(info.pixel_m > 0.0)) info.pixel_m = 0.01;  // a single point: 1 cm pixels
  const double cols_d = std::floor(ext.x() / info.pixel_m) + 1, rows_d = std::floor(ext.y() / info.pixel_m) + 1;
  if (cols_d > 20000 || rows_d > 20000)
    throw usage_error("render", "image would be " + label(cols_d) + " x " + label(rows_d) + " px; raise pixel_m");
  const int cols = int(cols_d), rows = int(rows_d);
  info.width = std::max(cols + 2 * m, 200);  // room for the scale bar
  info.height = rows + 2 * m + kRenderLegendPx;
  info.u_min = lo.x(), info.v_min = lo.y();
  std::tie(info.value_lo, info.value_hi) = range;

  const Rgb bg = o.dark_background ? Rgb{18, 18, 22} : Rgb{255, 255, 255};
  const Rgb ink = o.dark_background ? Rgb{235, 235, 235} : Rgb{20, 20, 20};
  Raster img(info.width, info.height, bg);
  // Depth buffer: top view keeps the highest z, side view the point nearest the viewer (smallest y).
  std::vector<double> depth(size_t(cols) * size_t(rows), -std::numeric_limits<double>::infinity());
  std::vector<size_t> winner(depth.size(), SIZE_MAX);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.xyz[i];
    if (!drawn(p)) continue;
    const Eigen::Vector2d q = uv(p);
    const int c = std::min(cols - 1, int((q.x() - lo.x()) / info.pixel_m));
    const int r = rows - 1 - std::min(rows - 1, int((q.y() - lo.y()) / info.pixel_m));
    const double d = top ? p.z() : -p.y();
    const size_t k = size_t(r) * size_t(cols) + size_t(c);
    if (d > depth[k]) depth[k] = d, winner[k] = i;
  }
  const double span = info.value_hi > info.value_lo ? info.value_hi - info.value_lo : 1.0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const size_t i = winner[size_t(r) * size_t(cols) + size_t(c)];
      if (i == SIZE_MAX) continue;
      img.set(m + c, m + r, turbo_rgb((colour_value(cloud, o.color, i) - info.value_lo) / span));
      ++info.points_drawn;
    }
  if (top && o.trajectory && !o.trajectory->empty()) {
    auto pix = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector2d q = uv(p);
      return std::array<int, 2>{m + int(std::floor((q.x() - lo.x()) / info.pixel_m)),
                                m + rows - 1 - int(std::floor((q.y() - lo.y()) / info.pixel_m))};
    };
    const auto& poses = o.trajectory->poses();
    for (size_t k = 1; k < poses.size(); ++k) {
      const auto a = pix(poses[k - 1].T.translation()), b = pix(poses[k].T.translation());
      img.line(a[0], a[1], b[0], b[1], ink, 2);
    }
    const auto s = pix(poses.front().T.translation());
    img.fill_rect(s[0] - 3, s[1] - 3, s[0] + 3, s[1] + 3, ink);  // start marker
  }
  draw_legend(img, info, o.color == ColorBy::Height, ink);
  const std::vector<uint8_t> png = img.encode_png();
  write_file_atomic(path, std::string(png.begin(), png.end()));
  return info;
}

}  // namespace wearmap
