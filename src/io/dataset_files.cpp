// The text files of a dataset: imu.csv, times.txt, and the natural-order listing of sweep files.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "wearmap/core/atomic_file.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/io/dataset.hpp"

namespace wearmap {
namespace fs = std::filesystem;

namespace {

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  for (size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == ',') {
      std::string_view f = line.substr(start, i - start);
      while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
      while (!f.empty() && (f.back() == ' ' || f.back() == '\t' || f.back() == '\r')) f.remove_suffix(1);
      out.push_back(f);
      start = i + 1;
    }
  }
  return out;
}

double parse_number(std::string_view s, const std::string& where) {
  double v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) throw Error(where, "not a number: '" + std::string(s) + "'");
  return v;
}

std::string fmt(double v) {
  char buf[32];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, p);
}

}  // namespace

namespace {
// The next line of text at pos (without its '\n'), as std::getline gives it; false at the end.
bool next_line(std::string_view text, size_t& pos, std::string_view& line) {
  if (pos >= text.size()) return false;
  const size_t nl = text.find('\n', pos);
  const size_t end = nl == std::string_view::npos ? text.size() : nl;
  line = text.substr(pos, end - pos);
  pos = end + 1;
  return true;
}
}  // namespace

std::vector<ImuSample> read_imu_csv(const fs::path& path) {
  const std::string file = path.string();
  const std::string text = read_file(path);
  size_t pos = 0;
  std::string_view line;
  if (!next_line(text, pos, line)) throw Error(file, "empty IMU file (expected header 't,qw,qx,qy,qz[,wx,wy,wz,ax,ay,az]')");
  const auto header = split_fields(line);
  const std::vector<std::string> base{"t", "qw", "qx", "qy", "qz"}, rates{"wx", "wy", "wz", "ax", "ay", "az"};
  bool ok = header.size() == 5 || header.size() == 11;
  for (size_t i = 0; ok && i < header.size(); ++i) ok = header[i] == (i < 5 ? base[i] : rates[i - 5]);
  if (!ok) throw Error(file + ":1", "bad IMU header '" + std::string(line) + "' (expected 't,qw,qx,qy,qz[,wx,wy,wz,ax,ay,az]')");
  const bool has_rates = header.size() == 11;
  std::vector<ImuSample> out;
  out.reserve(static_cast<size_t>(std::count(text.begin(), text.end(), '\n')));
  size_t lineno = 1;
  // Per line: no allocation (the fields are views into the text, the "file:line" of an error is
  // made only when it is thrown): 13k lines of a 65 s walk took 50 ms with a string per line.
  std::string_view f[11];
  while (next_line(text, pos, line)) {
    ++lineno;
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    const auto where = [&] { return file + ":" + std::to_string(lineno); };
    size_t nf = 0;
    for (size_t start = 0;;) {
      const size_t comma = line.find(',', start);
      std::string_view v = line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
      while (!v.empty() && (v.front() == ' ' || v.front() == '\t')) v.remove_prefix(1);
      while (!v.empty() && (v.back() == ' ' || v.back() == '\t' || v.back() == '\r')) v.remove_suffix(1);
      if (nf < 11) f[nf] = v;
      ++nf;
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (nf != header.size())
      throw Error(where(), "expected " + std::to_string(header.size()) + " columns, found " + std::to_string(nf));
    double v[11];
    for (size_t i = 0; i < nf; ++i) {
      auto [p, ec] = std::from_chars(f[i].data(), f[i].data() + f[i].size(), v[i]);
      if (ec != std::errc() || p != f[i].data() + f[i].size()) throw Error(where(), "not a number: '" + std::string(f[i]) + "'");
      if (!std::isfinite(v[i])) throw Error(where(), "non-finite value in column '" + std::string(header[i]) + "'");
    }
    ImuSample s;
    s.t = v[0];
    Eigen::Quaterniond q(v[1], v[2], v[3], v[4]);
    const double n = q.norm();
    if (n < 0.5 || n > 1.5) throw Error(where(), "orientation quaternion is not unit length (|q| = " + fmt(n) + ")");
    s.q_ground_imu = q.normalized();
    if (has_rates) {
      s.has_rates = true;
      s.gyro = {v[5], v[6], v[7]};
      s.accel = {v[8], v[9], v[10]};
    }
    if (!out.empty() && !(s.t > out.back().t))
      throw Error(where(), "IMU timestamps must increase (" + fmt(s.t) + " after " + fmt(out.back().t) + ")");
    out.push_back(s);
  }
  if (out.empty()) throw Error(file, "IMU file has a header but no samples");
  return out;
}

void write_imu_csv(const fs::path& path, const std::vector<ImuSample>& samples) {
  const bool rates = !samples.empty() && samples.front().has_rates;
  std::string s = rates ? "t,qw,qx,qy,qz,wx,wy,wz,ax,ay,az\n" : "t,qw,qx,qy,qz\n";
  for (const auto& m : samples) {
    const auto& q = m.q_ground_imu;
    s += fmt(m.t) + "," + fmt(q.w()) + "," + fmt(q.x()) + "," + fmt(q.y()) + "," + fmt(q.z());
    if (rates)
      for (double v : {m.gyro.x(), m.gyro.y(), m.gyro.z(), m.accel.x(), m.accel.y(), m.accel.z()}) (s += ',') += fmt(v);
    s += "\n";
  }
  write_file_atomic(path, s);
}

std::vector<double> read_times(const fs::path& path) {
  const std::string file = path.string();
  std::istringstream in(read_file(path));
  std::string line;
  std::vector<double> out;
  size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::string_view v(line);
    while (!v.empty() && (v.back() == '\r' || v.back() == ' ' || v.back() == '\t')) v.remove_suffix(1);
    while (!v.empty() && (v.front() == ' ' || v.front() == '\t')) v.remove_prefix(1);
    if (v.empty() || v[0] == '#') continue;
    const std::string where = file + ":" + std::to_string(lineno);
    const double t = parse_number(v, where);
    if (!std::isfinite(t)) throw Error(where, "non-finite timestamp");
    if (!out.empty() && !(t > out.back())) throw Error(where, "timestamps must increase (" + fmt(t) + " after " + fmt(out.back()) + ")");
    out.push_back(t);
  }
  return out;
}

void write_times(const fs::path& path, const std::vector<double>& times) {
  std::string s;
  for (double t : times) s += fmt(t) + "\n";
  write_file_atomic(path, s);
}

namespace {
// Natural order: digit runs compare by value, so 2.pcd < 10.pcd.
bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t i2 = i, j2 = j;
      while (i2 < a.size() && a[i2] == '0') ++i2;
      while (j2 < b.size() && b[j2] == '0') ++j2;
      size_t ie = i2, je = j2;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      if (ie - i2 != je - j2) return ie - i2 < je - j2;
      const int c = a.compare(i2, ie - i2, b, j2, je - j2);
      if (c != 0) return c < 0;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}
}  // namespace

std::vector<fs::path> list_sweep_files(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir.string(), "not a directory");
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file()) continue;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext == ".pcd" || ext == ".ply" || ext == ".bin" || ext == ".las" || ext == ".csv" || ext == ".xyz")
      out.push_back(e.path());
  }
  if (ec) throw Error(dir.string(), "cannot list directory: " + ec.message());
  std::sort(out.begin(), out.end(),
            [](const fs::path& a, const fs::path& b) { return natural_less(a.filename().string(), b.filename().string()); });
  return out;
}

}  // namespace wearmap
