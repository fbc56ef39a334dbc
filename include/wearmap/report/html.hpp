#pragma once
// A self-contained HTML report (no external scripts): headings, paragraphs, tables, inline-SVG line
// charts and images (relative paths). Written atomically.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace wearmap {

struct ChartSeries {
  std::string name;
  std::vector<double> x, y;
};

class HtmlReport {
 public:
  explicit HtmlReport(std::string title);
  void heading(const std::string& text, int level = 2);
  void paragraph(const std::string& text);  // escaped
  void table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);
  void line_chart(const std::string& title, const std::string& x_label, const std::string& y_label,
                  const std::vector<ChartSeries>& series);
  void image(const std::string& relative_path, const std::string& caption);
  void raw_html(const std::string& html);
  std::string str() const;
  void write(const std::filesystem::path& path) const;

 private:
  std::string title_;
  std::vector<std::string> parts_;
};

std::string html_escape(const std::string& text);
// Fixed-point text for report tables: "-" for NaN (a value that was not measured).
std::string format_fixed(double value, int precision = 4);

}  // namespace wearmap
