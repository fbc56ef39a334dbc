#pragma once
// Inline-SVG line chart (internal to wearmap_report).
#include <string>
#include <vector>

#include "wearmap/report/html.hpp"

namespace wearmap {

// Axes with "nice" ticks (1/2/5 x 10^k) and labels, one <polyline> per series (non-finite points
// skipped), distinct colours and a legend.
std::string render_svg_line_chart(const std::string& title, const std::string& x_label, const std::string& y_label,
                                  const std::vector<ChartSeries>& series);

// Tick positions covering [lo, hi] with about `target` steps of 1, 2 or 5 x 10^k.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

}  // namespace wearmap
