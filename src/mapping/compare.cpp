#include "wearmap/mapping/compare.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "wearmap/core/atomic_file.hpp"
#include "wearmap/mapping/outputs.hpp"
#include "wearmap/report/html.hpp"

namespace fs = std::filesystem;

namespace wearmap {
namespace {

struct Cells {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

Cells table_cells(const std::vector<CompareRow>& rows) {
  bool gt = false, ref = false;
  for (const auto& r : rows) gt |= r.evaluation.has_groundtruth, ref |= r.evaluation.has_reference;
  Cells c;
  c.header = {"case", "mode", "imu", "avg_rmse_m", "min_rmse_m", "avg_rmse_prev_m", "running_time_s",
              "ms_per_sweep", "realtime_factor", "flagged"};
  if (gt) c.header.insert(c.header.end(), {"ate_m", "ate_unaligned_m"});
  if (ref) c.header.push_back("reference_rmse_m");
  for (const auto& r : rows) {
    const double n = r.stats.registered ? double(r.stats.registered) : 1.0;
    std::vector<std::string> row = {r.c.name, r.c.mode, r.c.imu ? "on" : "off", format_fixed(r.stats.avg_rmse_m),
                                    format_fixed(r.stats.min_rmse_m), format_fixed(r.stats.avg_rmse_prev_m), format_fixed(r.stats.wall_s, 2),
                                    format_fixed(1000.0 * r.stats.registration_s / n, 2), format_fixed(r.stats.realtime_factor, 1),
                                    std::to_string(r.stats.flagged)};
    if (gt) {
      row.push_back(r.evaluation.has_groundtruth ? format_fixed(r.evaluation.ate_aligned.rmse_m) : "-");
      row.push_back(r.evaluation.has_groundtruth ? format_fixed(r.evaluation.ate_raw.rmse_m) : "-");
    }
    if (ref) row.push_back(r.evaluation.has_reference ? format_fixed(r.evaluation.reference.rmse_m) : "-");
    c.rows.push_back(row);
  }
  return c;
}

}  // namespace

std::vector<CompareCase> paper_cases(bool has_imu) {
  std::vector<CompareCase> cases = {{"scan-to-scan_imu-off", "scan-to-scan", false},
                                    {"scan-to-scan_imu-on", "scan-to-scan", true},
                                    {"scan-to-map_imu-off", "scan-to-map", false},
                                    {"scan-to-map_imu-on", "scan-to-map", true}};
  if (!has_imu) cases = {cases[0], cases[2]};
  return cases;
}

std::string compare_table_md(const std::vector<CompareRow>& rows) {
  const Cells c = table_cells(rows);
  std::ostringstream o;
  o << "|";
  for (const auto& h : c.header) o << " " << h << " |";
  o << "\n|";
  for (size_t i = 0; i < c.header.size(); ++i) o << "---|";
  o << "\n";
  for (const auto& r : c.rows) {
    o << "|";
    for (const auto& v : r) o << " " << v << " |";
    o << "\n";
  }
  return o.str();
}

std::string compare_table_csv(const std::vector<CompareRow>& rows) {
  const Cells c = table_cells(rows);
  std::ostringstream o;
  for (size_t i = 0; i < c.header.size(); ++i) o << (i ? "," : "") << c.header[i];
  o << "\n";
  for (const auto& r : c.rows) {
    for (size_t i = 0; i < r.size(); ++i) o << (i ? "," : "") << (r[i] == "-" ? "" : r[i]);
    o << "\n";
  }
  return o.str();
}

std::vector<CompareRow> run_compare(const std::function<Recording()>& open, const RunConfig& base,
                                    const fs::path& out, const RunOptions& options) {
  Recording probe = open();
  const std::vector<CompareCase> cases = paper_cases(!probe.imu.empty());
  std::vector<CompareRow> rows;
  for (const auto& cs : cases) {
    if (options.stop && options.stop->load()) break;
    RunConfig c = base;
    c.mode = cs.mode;
    c.imu = cs.imu ? "on" : "off";
    Recording rec = rows.empty() ? std::move(probe) : open();
    RunOptions case_options = options;
    case_options.evaluate = false;  // evaluated beside the writers
    if (case_options.spill_dir.empty()) case_options.spill_dir = out;
    RunResult r = run_pipeline(rec, c, case_options);
    const fs::path dir = out / cs.name;
    prepare_output_dir(dir, true);
    write_run_outputs_evaluating(r, rec, dir);
    CompareRow row{cs, r.stats, r.evaluation, {}, r.interrupted};
    for (const auto& f : r.frames) row.rmse.push_back(f.rmse_prev_m);
    rows.push_back(std::move(row));
    if (r.interrupted) break;
  }
  write_file_atomic(out / "table.md", compare_table_md(rows));
  write_file_atomic(out / "table.csv", compare_table_csv(rows));
  HtmlReport h("wearmap compare");
  h.heading("wearmap compare: the paper's Table 4", 1);
  h.paragraph("The four registration cases on the same recording. avg/min RMSE: k = 1 nearest-neighbour distance of "
              "each aligned sweep to its fixed cloud (previous sweep in scan-to-scan, the map in scan-to-map); "
              "avg_rmse_prev_m is the same measure against the previous sweep in both modes (fair comparison).");
  const Cells c = table_cells(rows);
  h.table(c.header, c.rows);
  std::vector<ChartSeries> series;
  for (const auto& r : rows) {
    ChartSeries s{r.c.name, {}, {}};
    for (size_t i = 0; i < r.rmse.size(); ++i)
      if (!std::isnan(r.rmse[i])) s.x.push_back(double(i)), s.y.push_back(r.rmse[i]);
    series.push_back(std::move(s));
  }
  h.line_chart("RMSE to the previous sweep, per sweep (the four cases)", "sweep", "RMSE (m)", series);
  for (const auto& r : rows) h.raw_html("<p><a href=\"" + r.c.name + "/report.html\">" + r.c.name + " report</a></p>");
  h.write(out / "report.html");
  return rows;
}

}  // namespace wearmap
