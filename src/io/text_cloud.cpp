// Text clouds (.csv / .xyz / .txt): one point per line, values separated by commas, semicolons or
// whitespace (decided on the first data line). An optional header line names the columns
// (x,y,z,nx,...; CloudCompare's '//X,Y,Z' too); without one the columns are x y z, then c3, c4, ...
// kept as extras. '#' lines are comments.
#include <filesystem>

#include "format_columns.hpp"
#include "format_readers.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::io {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

void split(std::string_view line, char delim, std::vector<std::string_view>& out) {
  if (delim == ' ') return split_ws(line, out);
  out.clear();
  size_t i = 0;
  while (true) {
    const size_t j = line.find(delim, i);
    out.push_back(trim(line.substr(i, j == std::string_view::npos ? std::string_view::npos : j - i)));
    if (j == std::string_view::npos) break;
    i = j + 1;
  }
  if (out.size() > 1 && out.back().empty()) out.pop_back();  // "1,2,3,"
}

std::string column_name(std::string_view s) {
  s = trim(s);
  while (!s.empty() && s.front() == '/') s.remove_prefix(1);  // CloudCompare: //X,Y,Z
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) s = s.substr(1, s.size() - 2);
  return std::string(trim(s));
}

}  // namespace

PointCloud read_text_cloud(const std::string& path, std::string_view bytes, ReadStats& stats) {
  char delim = 0;
  std::vector<std::string> names;
  std::vector<std::vector<double>> values;
  std::vector<std::string_view> tok;
  size_t pos = 0, rows = 0;
  int line_no = 0;
  while (pos < bytes.size()) {
    size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    const std::string_view line = trim(std::string_view(bytes.data() + pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    const std::string where = path + ":" + std::to_string(line_no);
    for (unsigned char ch : line)
      if (ch < 0x20 && ch != '\t') throw Error(where, "binary data (not a text point cloud?)");
    if (delim == 0) {
      delim = line.find(',') != std::string_view::npos ? ',' : line.find(';') != std::string_view::npos ? ';' : ' ';
      split(line, delim, tok);
      double v;
      if (!parse_double(tok[0], v)) {
        for (auto t : tok) names.push_back(column_name(t));
        values.resize(names.size());
        continue;
      }
      names = {"x", "y", "z"};
      for (size_t k = 3; k < tok.size(); ++k) names.push_back("c" + std::to_string(k));
      if (tok.size() < 3) throw Error(where, "a point needs at least 3 values (x y z), found " + std::to_string(tok.size()));
      values.resize(names.size());
    }
    split(line, delim, tok);
    if (tok.size() != names.size())
      throw Error(where, "expected " + std::to_string(names.size()) + " values, found " + std::to_string(tok.size()));
    for (size_t k = 0; k < tok.size(); ++k) {
      double v;
      if (!parse_double(tok[k], v))
        throw Error(where, "column '" + names[k] + "': '" + std::string(tok[k]) + "' is not a number");
      values[k].push_back(v);
    }
    ++rows;
  }
  stats.encoding = delim == ',' ? "comma-separated" : delim == ';' ? "semicolon-separated" : "whitespace-separated";
  stats.points_in_file = rows;
  stats.width = rows;
  std::vector<SourceColumn> cols;
  for (size_t k = 0; k < names.size(); ++k) {
    stats.fields.push_back({names[k], "double", 1});
    SourceColumn c;
    c.name = names[k];
    c.type = NumType::f64;
    c.base = reinterpret_cast<const uint8_t*>(values[k].data());
    c.stride = sizeof(double);
    cols.push_back(c);
  }
  if (names.empty()) {  // no data at all: an empty cloud
    PointCloud empty;
    return empty;
  }
  return assemble_cloud(cols, rows, path, &stats.dropped_nonfinite);
}

void write_text_cloud(const std::string& path, const PointCloud& cloud, const WriteOptions&) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const char delim = ext == ".csv" ? ',' : ' ';
  // Every double with its shortest round-trip digits: text files reload bit-exact.
  const std::vector<OutColumn> cols = standard_columns(cloud, NumType::f64);
  std::string out;
  for (size_t k = 0; k < cols.size(); ++k) out += (k ? std::string(1, delim) : "") + cols[k].name;
  out += '\n';
  out.reserve(out.size() + cloud.size() * cols.size() * 14);
  for (size_t i = 0; i < cloud.size(); ++i) {
    for (size_t k = 0; k < cols.size(); ++k) {
      if (k) out += delim;
      append_number(out, column_value(cloud, cols[k], i), cols[k].packed_bits ? NumType::u32 : cols[k].type);
    }
    out += '\n';
  }
  commit_bytes(path, out);
}

}  // namespace wearmap::io
