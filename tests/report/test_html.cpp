// HtmlReport: escaping, tables, and SVG charts with one polyline per series.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <regex>
#include <set>

#include "wearmap/core/atomic_file.hpp"
#include "wearmap/report/html.hpp"

namespace fs = std::filesystem;
using namespace wearmap;

namespace {
size_t count(const std::string& s, const std::string& needle) {
  size_t n = 0;
  for (size_t p = s.find(needle); p != std::string::npos; p = s.find(needle, p + needle.size())) ++n;
  return n;
}
// The points="..." attribute of each <polyline>, as a number of x,y pairs.
std::vector<size_t> polyline_points(const std::string& html) {
  std::vector<size_t> out;
  const std::regex re("<polyline[^>]*points=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator(); ++it) {
    const std::string pts = (*it)[1];
    out.push_back(pts.empty() ? 0 : count(pts, ",") );
  }
  return out;
}
}  // namespace

TEST(Html, Escape) {
  EXPECT_EQ(html_escape("<a href=\"x\">Tom & Jerry's</a>"),
            "&lt;a href=&quot;x&quot;&gt;Tom &amp; Jerry&#39;s&lt;/a&gt;");
  EXPECT_EQ(html_escape("plain 1.5 m"), "plain 1.5 m");
  EXPECT_EQ(html_escape(""), "");
}

TEST(Html, ChartHasOnePolylinePerSeriesWithAllPoints) {
  HtmlReport r("Run <1>");
  ChartSeries a{"RMSE to map", {0, 1, 2, 3, 4}, {0.1, 0.2, 0.15, 0.3, 0.25}};
  ChartSeries b{"RMSE to <prev>", {0, 2, 4}, {0.05, NAN, 0.07}};  // the NaN point is skipped
  ChartSeries c{"third", {10}, {1.0}};
  r.line_chart("RMSE per sweep", "sweep", "RMSE (m)", {a, b, c});
  const std::string html = r.str();
  EXPECT_EQ(polyline_points(html), (std::vector<size_t>{5, 2, 1}));
  // Distinct colours, legend entries, axis labels, escaped names.
  const std::regex stroke("<polyline[^>]*stroke=\"(#[0-9a-f]{6})\"");
  std::set<std::string> colours;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), stroke); it != std::sregex_iterator(); ++it)
    colours.insert((*it)[1]);
  EXPECT_EQ(colours.size(), 3u);
  EXPECT_EQ(count(html, "class=\"legend\""), 3u);
  EXPECT_NE(html.find(">sweep</text>"), std::string::npos);
  EXPECT_NE(html.find(">RMSE (m)</text>"), std::string::npos);
  EXPECT_NE(html.find("RMSE to &lt;prev&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<prev>"), std::string::npos);
  EXPECT_NE(html.find("<title>Run &lt;1&gt;</title>"), std::string::npos);
  // x runs 0..10: ticks at 0, 2, ..., 10 are labelled.
  for (const char* t : {">0</text>", ">2</text>", ">10</text>"}) EXPECT_NE(html.find(t), std::string::npos) << t;
}

TEST(Html, PolylineCoordinatesFollowTheData) {
  HtmlReport r("t");
  r.line_chart("line", "x", "y", {{"up", {0, 1, 2}, {0, 1, 2}}});
  const std::string html = r.str();
  const std::regex re("points=\"([0-9.]+),([0-9.]+) ([0-9.]+),([0-9.]+) ([0-9.]+),([0-9.]+)\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(html, m, re)) << html;
  const double x0 = std::stod(m[1]), y0 = std::stod(m[2]), x1 = std::stod(m[3]), y1 = std::stod(m[4]),
               x2 = std::stod(m[5]), y2 = std::stod(m[6]);
  EXPECT_LT(x0, x1);
  EXPECT_LT(x1, x2);
  EXPECT_GT(y0, y1);  // SVG y grows downwards: rising data goes up
  EXPECT_GT(y1, y2);
  EXPECT_NEAR(x1 - x0, x2 - x1, 0.02);  // linear axis
  EXPECT_NEAR(y0 - y1, y1 - y2, 0.02);
}

TEST(Html, TablesParagraphsImagesAndAtomicWrite) {
  HtmlReport r("Report");
  r.heading("Results & more", 2);
  r.paragraph("a < b");
  r.table({"name", "value"}, {{"x<y", "1.5"}, {"z", "2"}});
  r.image("map top.png", "Top \"view\"");
  const std::string html = r.str();
  EXPECT_NE(html.find("<h2>Results &amp; more</h2>"), std::string::npos);
  EXPECT_NE(html.find("<p>a &lt; b</p>"), std::string::npos);
  EXPECT_EQ(count(html, "<tr>"), 3u);
  EXPECT_NE(html.find("<td>x&lt;y</td>"), std::string::npos);
  EXPECT_NE(html.find("src=\"map top.png\""), std::string::npos);
  EXPECT_NE(html.find("alt=\"Top &quot;view&quot;\""), std::string::npos);
  EXPECT_NE(html.find("<style>"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);  // self-contained, no scripts
  const fs::path p = fs::temp_directory_path() / ("wearmap_test_html_" + std::to_string(::getpid()) + ".html");
  r.write(p);
  EXPECT_EQ(read_file(p), html);
  fs::remove(p);
  EXPECT_THROW(r.write("/nonexistent-dir/x/report.html"), std::exception);
}
