#include <cmath>
#include <cstdio>
// HtmlReport: one self-contained page (inline CSS, inline SVG), written atomically.
#include "wearmap/report/html.hpp"

#include <algorithm>

#include "svg_chart.hpp"
#include "wearmap/core/atomic_file.hpp"

namespace wearmap {

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

HtmlReport::HtmlReport(std::string title) : title_(std::move(title)) {}

void HtmlReport::heading(const std::string& text, int level) {
  const char d = static_cast<char>('0' + std::clamp(level, 1, 6));
  std::string s = "<h";
  s += d;
  s += '>';
  s += html_escape(text);
  s += "</h";
  s += d;
  s += '>';
  parts_.push_back(std::move(s));
}

void HtmlReport::paragraph(const std::string& text) { parts_.push_back("<p>" + html_escape(text) + "</p>"); }

void HtmlReport::table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::string s = "<table>\n<thead><tr>";
  for (const auto& h : header) s += "<th>" + html_escape(h) + "</th>";
  s += "</tr></thead>\n<tbody>\n";
  for (const auto& r : rows) {
    s += "<tr>";
    for (const auto& c : r) s += "<td>" + html_escape(c) + "</td>";
    s += "</tr>\n";
  }
  parts_.push_back(s + "</tbody>\n</table>");
}

void HtmlReport::line_chart(const std::string& title, const std::string& x_label, const std::string& y_label,
                            const std::vector<ChartSeries>& series) {
  parts_.push_back("<figure class=\"chart\">" + render_svg_line_chart(title, x_label, y_label, series) + "</figure>");
}

void HtmlReport::image(const std::string& relative_path, const std::string& caption) {
  parts_.push_back("<figure><img src=\"" + html_escape(relative_path) + "\" alt=\"" + html_escape(caption) +
                   "\"><figcaption>" + html_escape(caption) + "</figcaption></figure>");
}

void HtmlReport::raw_html(const std::string& html) { parts_.push_back(html); }

std::string HtmlReport::str() const {
  std::string s =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
      html_escape(title_) +
      "</title>\n<style>\n"
      "body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1100px;margin:2em auto;"
      "padding:0 1em;color:#222;background:#fff;line-height:1.45}\n"
      "h1{border-bottom:2px solid #3b6ea5;padding-bottom:.2em}h2{margin-top:1.6em;color:#244a73}\n"
      "table{border-collapse:collapse;margin:1em 0;font-variant-numeric:tabular-nums}\n"
      "th,td{border:1px solid #ccd;padding:.3em .7em;text-align:right}th{background:#eef2f8}\n"
      "td:first-child,th:first-child{text-align:left}tbody tr:nth-child(even){background:#f8f9fb}\n"
      "figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ccd}\n"
      "figcaption{color:#555;font-size:.9em}svg text{font-family:inherit}\n"
      "</style>\n</head>\n<body>\n<h1>" +
      html_escape(title_) + "</h1>\n";
  for (const auto& p : parts_) s += p + "\n";
  return s + "</body>\n</html>\n";
}

void HtmlReport::write(const std::filesystem::path& path) const { write_file_atomic(path, str()); }

std::string format_fixed(double value, int precision) {
  if (std::isnan(value)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", precision, value);
  return b;
}

}  // namespace wearmap
