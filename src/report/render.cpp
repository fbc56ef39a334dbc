// Orthographic map pictures (the paper's Fig. 6/7): top (x-y) and side (x-z) views as PNG.
#include "wearmap/report/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include <sys/mman.h>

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

// An order-preserving image of a finite double in the integers (IEEE bits, sign folded): its top
// bits are a histogram bin monotone in the value (+0 and -0 share a bin).
uint64_t sortable_bits(double x) {
  x += 0.0;  // -0 -> +0
  uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b >> 63 ? ~b : b | (uint64_t{1} << 63);
}

void check_colour_attribute(const PointCloud& c, ColorBy by) {
  if (by == ColorBy::Sweep && !c.has_sweep()) throw usage_error("render", "colour by sweep, but the cloud has no sweep attribute");
  if (by == ColorBy::Intensity && !c.has_intensity())
    throw usage_error("render", "colour by intensity, but the cloud has no intensity");
}

// The colour range is the 1st and 99th percentile of the finite colour values of the points in the
// cut (z <= max_z): a few stray points must not flatten the colours. Exactly the values
// nth_element gives on a copy of all of them, without the copy (a double per point of a map of
// millions, and its page faults): a histogram over the top 16 bits of sortable_bits (sign,
// exponent, 4 mantissa bits: 16 bins an octave) tells the bins of the two ranks, and only those
// bins' values are collected and selected in (the sorted order is bin by bin).
constexpr int kBinShift = 48;
struct RankBins {
  uint64_t lo_bin = 0, hi_bin = 0;  // the bins of the two ranks
  size_t lo_rank = 0, hi_rank = 0;  // their ranks within the bins
  std::vector<double> lo_values, hi_values;
};
RankBins rank_bins(const std::vector<uint32_t>& hist, size_t count) {
  RankBins b;
  const size_t n = count - 1;
  const size_t ilo = static_cast<size_t>(std::floor(0.01 * double(n))), ihi = static_cast<size_t>(std::ceil(0.99 * double(n)));
  const auto locate = [&hist](size_t r) {  // the bin of rank r and the rank of r within it
    size_t k = 0;
    while (r >= hist[k]) r -= hist[k++];
    return std::pair<uint64_t, size_t>(k, r);
  };
  std::tie(b.lo_bin, b.lo_rank) = locate(ilo);
  std::tie(b.hi_bin, b.hi_rank) = locate(ihi);
  b.lo_values.reserve(hist[b.lo_bin]);
  b.hi_values.reserve(hist[b.hi_bin]);
  return b;
}

// The nearest point of a pixel so far (top view: highest z; side view: smallest y, as -y) and the
// colour value of that point, both as floats from a reference (the drawn points' least depth, the
// first colour value): an 8-byte slot (16 with doubles: the 65 s walk's top view buffer was 30 MB,
// hit at random once per point). float keeps ~1e-7 of the span: 10 um depths over 100 m, far below
// a pixel, and colour values to a fraction of the 256 levels' step.
struct DepthCell {
  float depth;
  float value;
};

// Asks for transparent huge pages on the 2 MB pages inside [p, p + bytes) of untouched memory
// (the depth buffer of a 1600 x 1200 view is 30 MB: 7k page faults of 4 KB otherwise).
void advise_huge_pages(const void* p, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  const uintptr_t a = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t b = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (b > a) ::madvise(reinterpret_cast<void*>(a), b - a, MADV_HUGEPAGE);  // a hint: ignored where THP is off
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
  cloud.check_consistent();
  return render_png(path, ChunkedCloud::borrow(cloud), o);
}

RenderInfo render_png(const std::filesystem::path& path, const ChunkedCloud& chunks, const RenderOptions& o) {
  if (o.max_size_px < 100) throw usage_error("render", "max_size_px must be >= 100, got " + std::to_string(o.max_size_px));
  if (!(o.pixel_m >= 0.0)) throw usage_error("render", "pixel_m must be >= 0");
  check_colour_attribute(chunks.prototype(), o.color);  // before anything is allocated
  const bool top = o.view == View::Top;
  auto uv = [top](const Eigen::Vector3d& p) { return Eigen::Vector2d(p.x(), top ? p.y() : p.z()); };
  const bool cut = o.max_z < std::numeric_limits<double>::infinity();
  const auto in_cut = [cut, &o](const Eigen::Vector3d& p) { return !cut || p.z() <= o.max_z; };

  // Pass 1 over the points: the histogram of the colour values (points in the cut) and the bounds
  // of the points drawn (finite, in the cut).
  std::vector<uint32_t> hist(size_t{1} << (64 - kBinShift), 0);
  size_t count = 0;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  const auto depth_of = [top](const Eigen::Vector3d& p) { return top ? p.z() : -p.y(); };
  double depth_ref = std::numeric_limits<double>::infinity(), value_ref = 0.0;
  chunks.for_each_chunk([&](const PointCloud& cloud) {
    for (size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3d& p = cloud.xyz[i];
      if (!in_cut(p)) continue;
      const double x = colour_value(cloud, o.color, i);
      if (std::isfinite(x)) {
        if (count == 0) value_ref = x;
        ++hist[sortable_bits(x) >> kBinShift], ++count;
      }
      if (p.allFinite()) lo = lo.cwiseMin(uv(p)), hi = hi.cwiseMax(uv(p)), depth_ref = std::min(depth_ref, depth_of(p));
    }
  });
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

  // Pass 2: the depth buffer (a point wins its pixel when strictly nearer: the first of equals
  // stays) and the values of the two rank bins. In blocks: the block's pixels are computed and
  // their cells prefetched first (the cells are hit at random, a cache miss each).
  const float kEmpty = -std::numeric_limits<float>::infinity();
  std::vector<DepthCell> cells;
  cells.reserve(size_t(cols) * size_t(rows));
  advise_huge_pages(cells.data(), cells.capacity() * sizeof(DepthCell));
  cells.assign(size_t(cols) * size_t(rows), DepthCell{kEmpty, 0.0});
  RankBins bins = count ? rank_bins(hist, count) : RankBins{};
  constexpr size_t kBlock = 32;
  size_t pix[kBlock];
  float dep[kBlock], val[kBlock];
  chunks.for_each_chunk([&](const PointCloud& cloud) {
    const size_t n = cloud.size();
    for (size_t b = 0; b < n; b += kBlock) {
      const size_t e = std::min(n, b + kBlock);
      size_t used = 0;
      for (size_t i = b; i < e; ++i) {
        const Eigen::Vector3d& p = cloud.xyz[i];
        if (!in_cut(p)) continue;
        const double x = colour_value(cloud, o.color, i);
        if (count && std::isfinite(x)) {
          const uint64_t k = sortable_bits(x) >> kBinShift;
          if (k == bins.lo_bin) bins.lo_values.push_back(x);
          if (k == bins.hi_bin) bins.hi_values.push_back(x);
        }
        if (!p.allFinite()) continue;
        const Eigen::Vector2d q = uv(p);
        const int c = std::min(cols - 1, int((q.x() - lo.x()) / info.pixel_m));
        const int r = rows - 1 - std::min(rows - 1, int((q.y() - lo.y()) / info.pixel_m));
        pix[used] = size_t(r) * size_t(cols) + size_t(c);
        dep[used] = static_cast<float>(depth_of(p) - depth_ref);
        val[used] = static_cast<float>(x - value_ref);
        __builtin_prefetch(&cells[pix[used]], 1);
        ++used;
      }
      for (size_t j = 0; j < used; ++j) {
        DepthCell& cell = cells[pix[j]];
        if (dep[j] > cell.depth) cell = {dep[j], val[j]};
      }
    }
  });
  if (count) {
    std::nth_element(bins.lo_values.begin(), bins.lo_values.begin() + long(bins.lo_rank), bins.lo_values.end());
    std::nth_element(bins.hi_values.begin(), bins.hi_values.begin() + long(bins.hi_rank), bins.hi_values.end());
    info.value_lo = bins.lo_values[bins.lo_rank];
    info.value_hi = bins.hi_values[bins.hi_rank];
  } else {
    info.value_lo = 0.0, info.value_hi = 1.0;
  }

  const Rgb bg = o.dark_background ? Rgb{18, 18, 22} : Rgb{255, 255, 255};
  const Rgb ink = o.dark_background ? Rgb{235, 235, 235} : Rgb{20, 20, 20};
  Raster img(info.width, info.height, bg);
  const double span = info.value_hi > info.value_lo ? info.value_hi - info.value_lo : 1.0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const DepthCell& cell = cells[size_t(r) * size_t(cols) + size_t(c)];
      if (cell.depth == kEmpty) continue;  // a drawn point's depth is finite
      img.set(m + c, m + r, turbo_rgb((double(cell.value) + (value_ref - info.value_lo)) / span));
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
