// Inline-SVG line charts for the HTML report.
#include "svg_chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace wearmap {
namespace {

// Tableau-10: distinct hues that stay distinguishable for most colour-blind readers.
const char* const kPalette[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};

std::string num(double v, int prec = 6) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.*g", prec, v);
  return buf;
}

std::string px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  return buf;
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) { step = m * mag; break; }
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step)
    t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}

std::string render_svg_line_chart(const std::string& title, const std::string& x_label, const std::string& y_label,
                                  const std::vector<ChartSeries>& series) {
  const double W = 760, H = 380, L = 70, R = 20, T = 40, B = 80;  // plot area inset
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& s : series)
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
        x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]), y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;  // no data: empty axes
  if (x1 == x0) x0 -= 0.5, x1 += 0.5;
  if (y1 == y0) y0 -= (y0 == 0 ? 0.5 : 0.1 * std::abs(y0)), y1 += (y1 == 0 ? 0.5 : 0.1 * std::abs(y1));
  // Extend the ranges to the enclosing ticks so the curves never touch the frame.
  const std::vector<double> xt0 = nice_ticks(x0, x1), yt0 = nice_ticks(y0, y1);
  const double xs = xt0.size() > 1 ? xt0[1] - xt0[0] : 1, ys = yt0.size() > 1 ? yt0[1] - yt0[0] : 1;
  x0 = std::floor(x0 / xs + 1e-9) * xs, x1 = std::ceil(x1 / xs - 1e-9) * xs;
  y0 = std::floor(y0 / ys + 1e-9) * ys, y1 = std::ceil(y1 / ys - 1e-9) * ys;
  auto X = [&](double v) { return L + (v - x0) / (x1 - x0) * (W - L - R); };
  auto Y = [&](double v) { return H - B - (v - y0) / (y1 - y0) * (H - T - B); };

  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(W) + "\" height=\"" + num(H) +
                  "\" viewBox=\"0 0 " + num(W) + " " + num(H) + "\" role=\"img\" aria-label=\"" + html_escape(title) +
                  "\">\n<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
  s += "<text x=\"" + px(W / 2) + "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">" +
       html_escape(title) + "</text>\n";
  s += "<g class=\"grid\" stroke=\"#e4e7ec\" stroke-width=\"1\">\n";
  const std::vector<double> xt = nice_ticks(x0, x1), yt = nice_ticks(y0, y1);
  for (double v : xt) s += "<line x1=\"" + px(X(v)) + "\" y1=\"" + px(T) + "\" x2=\"" + px(X(v)) + "\" y2=\"" + px(H - B) + "\"/>\n";
  for (double v : yt) s += "<line x1=\"" + px(L) + "\" y1=\"" + px(Y(v)) + "\" x2=\"" + px(W - R) + "\" y2=\"" + px(Y(v)) + "\"/>\n";
  s += "</g>\n<g class=\"axes\" stroke=\"#333\" stroke-width=\"1\">\n";
  s += "<line x1=\"" + px(L) + "\" y1=\"" + px(H - B) + "\" x2=\"" + px(W - R) + "\" y2=\"" + px(H - B) + "\"/>\n";
  s += "<line x1=\"" + px(L) + "\" y1=\"" + px(T) + "\" x2=\"" + px(L) + "\" y2=\"" + px(H - B) + "\"/>\n";
  for (double v : xt) s += "<line x1=\"" + px(X(v)) + "\" y1=\"" + px(H - B) + "\" x2=\"" + px(X(v)) + "\" y2=\"" + px(H - B + 5) + "\"/>\n";
  for (double v : yt) s += "<line x1=\"" + px(L - 5) + "\" y1=\"" + px(Y(v)) + "\" x2=\"" + px(L) + "\" y2=\"" + px(Y(v)) + "\"/>\n";
  s += "</g>\n<g class=\"ticks\" font-size=\"11\" fill=\"#333\">\n";
  for (double v : xt) s += "<text x=\"" + px(X(v)) + "\" y=\"" + px(H - B + 18) + "\" text-anchor=\"middle\">" + num(v) + "</text>\n";
  for (double v : yt) s += "<text x=\"" + px(L - 8) + "\" y=\"" + px(Y(v) + 4) + "\" text-anchor=\"end\">" + num(v) + "</text>\n";
  s += "</g>\n";
  s += "<text x=\"" + px((L + W - R) / 2) + "\" y=\"" + px(H - B + 38) + "\" text-anchor=\"middle\" font-size=\"12\">" +
       html_escape(x_label) + "</text>\n";
  s += "<text transform=\"translate(16," + px((T + H - B) / 2) + ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">" +
       html_escape(y_label) + "</text>\n";

  double lx = L;  // legend below the x label, one entry after the other
  for (size_t k = 0; k < series.size(); ++k) {
    const std::string colour = kPalette[k % (sizeof(kPalette) / sizeof(kPalette[0]))];
    std::string pts;
    for (size_t i = 0; i < std::min(series[k].x.size(), series[k].y.size()); ++i)
      if (std::isfinite(series[k].x[i]) && std::isfinite(series[k].y[i]))
        pts.append(pts.empty() ? "" : " ").append(px(X(series[k].x[i]))).append(",").append(px(Y(series[k].y[i])));
    s += "<polyline class=\"series\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"1.8\" points=\"" + pts +
         "\"><title>" + html_escape(series[k].name) + "</title></polyline>\n";
    const double ly = H - 14;
    s += "<g class=\"legend\"><line x1=\"" + px(lx) + "\" y1=\"" + px(ly - 4) + "\" x2=\"" + px(lx + 22) + "\" y2=\"" +
         px(ly - 4) + "\" stroke=\"" + colour + "\" stroke-width=\"3\"/><text x=\"" + px(lx + 28) + "\" y=\"" + px(ly) +
         "\" font-size=\"12\">" + html_escape(series[k].name) + "</text></g>\n";
    lx += 40 + 7.0 * static_cast<double>(series[k].name.size());
  }
  return s + "</svg>";
}

}  // namespace wearmap
