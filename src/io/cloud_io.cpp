// read_cloud / write_cloud: dispatch by extension, plus the column machinery the formats share
// (format_columns.hpp): mapping file fields onto PointCloud attributes and back.
#include "wearmap/io/cloud_io.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "file_bytes.hpp"
#include "format_columns.hpp"
#include "format_readers.hpp"
#include "wearmap/core/atomic_file.hpp"
#include "wearmap/core/error.hpp"
#include "wearmap/core/rounding.hpp"

namespace wearmap {
namespace io {

int size_of(NumType t) {
  static constexpr int sizes[] = {1, 1, 2, 2, 4, 4, 8, 8, 4, 8};
  return sizes[static_cast<int>(t)];
}
bool is_float(NumType t) { return t == NumType::f32 || t == NumType::f64; }

bool num_type_from_pcd(char letter, int size, NumType& out) {
  using N = NumType;
  const int lg = size == 1 ? 0 : size == 2 ? 1 : size == 4 ? 2 : size == 8 ? 3 : -1;
  if (lg < 0) return false;
  static constexpr N ints[] = {N::i8, N::i16, N::i32, N::i64}, uints[] = {N::u8, N::u16, N::u32, N::u64};
  if (letter == 'I') out = ints[lg];
  else if (letter == 'U') out = uints[lg];
  else if (letter == 'F' && lg >= 2) out = lg == 2 ? N::f32 : N::f64;
  else return false;
  return true;
}

std::string pcd_type_name(NumType t) {
  static const char* names[] = {"I1", "U1", "I2", "U2", "I4", "U4", "I8", "U8", "F4", "F8"};
  return names[static_cast<int>(t)];
}

namespace {
std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
template <typename T>
T clamp_round(double v) {
  if (!(v == v)) return T{0};
  v = round_half_away(v);  // std::round without the libm call (once per point and column)
  if (v <= static_cast<double>(std::numeric_limits<T>::lowest())) return std::numeric_limits<T>::lowest();
  if (v >= static_cast<double>(std::numeric_limits<T>::max())) return std::numeric_limits<T>::max();
  return static_cast<T>(v);
}
}  // namespace

PointCloud assemble_cloud(const std::vector<SourceColumn>& columns, size_t n, const std::string& where,
                          size_t* dropped) {
  PointCloud cloud;
  cloud.xyz.resize(n);
  std::vector<double> tmp;  // only for the integer attributes
  bool have[3] = {false, false, false};
  // A per-point "timestamp" (some drivers: absolute seconds, double) is the time when no "time" / "t" is.
  const bool timestamp_is_time = std::none_of(columns.begin(), columns.end(), [](const SourceColumn& c) {
    const std::string k = lower(c.name);
    return c.count == 1 && (k == "time" || k == "t");
  });
  for (const SourceColumn& c0 : columns) {
    if (c0.count != 1 || c0.name == "_" || c0.name.empty()) continue;
    SourceColumn c = c0;
    const std::string key = lower(c.name);
    if ((key == "x" || key == "y" || key == "z") && !have[key[0] - 'x']) {
      const int k = key[0] - 'x';
      if (n > 0) decode_column<double>(c, n, cloud.xyz[0].data() + k, 3);  // straight into the Vector3d array
      have[k] = true;
    } else if ((key == "intensity" || key == "scalar_intensity") && cloud.intensity.empty()) {
      cloud.intensity.resize(n);
      decode_column<float>(c, n, cloud.intensity.data());
    } else if (key == "ring" && cloud.ring.empty()) {
      tmp.resize(n);
      decode_column<double>(c, n, tmp.data());
      cloud.ring.resize(n);
      for (size_t i = 0; i < n; ++i) cloud.ring[i] = clamp_round<uint16_t>(tmp[i]);
    } else if ((key == "time" || key == "t" || (key == "timestamp" && timestamp_is_time)) && cloud.time.empty()) {
      if (key == "t" && !is_float(c.type)) c.scale *= 1e-9;  // Ouster: uint32 nanoseconds
      cloud.time.resize(n);
      decode_column<double>(c, n, cloud.time.data());
    } else if (key == "sweep" && cloud.sweep.empty()) {
      tmp.resize(n);
      decode_column<double>(c, n, tmp.data());
      cloud.sweep.resize(n);
      for (size_t i = 0; i < n; ++i) cloud.sweep[i] = clamp_round<uint32_t>(tmp[i]);
    } else {
      // Packed colours are bit patterns: keep the 32 bits as an integer, never as a (NaN) float.
      if ((key == "rgb" || key == "rgba") && size_of(c.type) == 4) c.type = NumType::u32;
      ExtraField e{c.name, std::vector<double>(n)};
      decode_column<double>(c, n, e.values.data());
      cloud.extra.push_back(std::move(e));
    }
  }
  if (!have[0] || !have[1] || !have[2]) throw Error(where, "no x, y and z fields");
  size_t bad = 0;
  for (const auto& p : cloud.xyz) bad += p.allFinite() ? 0 : 1;
  if (dropped) *dropped = bad;
  if (bad == 0) return cloud;
  std::vector<size_t> keep;
  keep.reserve(n - bad);
  for (size_t i = 0; i < n; ++i)
    if (cloud.xyz[i].allFinite()) keep.push_back(i);
  return cloud.select(keep);
}

// Stores one text token as a value of the field's type (so ascii joins the binary path).
bool store_text_value(std::string_view tok, NumType t, uint8_t* dst) {
  double v;
  if (!parse_double(tok, v)) return false;
  auto put = [&](auto x) { std::memcpy(dst, &x, sizeof(x)); };
  auto integral = [&](auto tag) {
    using T = decltype(tag);
    if (!std::isfinite(v) || v < static_cast<double>(std::numeric_limits<T>::lowest()) ||
        v > static_cast<double>(std::numeric_limits<T>::max()))
      return false;
    put(static_cast<T>(std::llround(v)));
    return true;
  };
  switch (t) {
    case NumType::f32: put(static_cast<float>(v)); return true;
    case NumType::f64: put(v); return true;
    case NumType::i8: return integral(int8_t{});
    case NumType::u8: return integral(uint8_t{});
    case NumType::i16: return integral(int16_t{});
    case NumType::u16: return integral(uint16_t{});
    case NumType::i32: return integral(int32_t{});
    case NumType::u32: return integral(uint32_t{});
    case NumType::i64: return integral(int64_t{});
    case NumType::u64:
      if (!std::isfinite(v) || v < 0 || v >= 18446744073709551616.0) return false;
      put(static_cast<uint64_t>(v));
      return true;
  }
  return false;
}

bool needs_double_xyz(const PointCloud& cloud) {
  for (const auto& p : cloud.xyz)
    if (std::abs(p.x()) > 1e5 || std::abs(p.y()) > 1e5 || std::abs(p.z()) > 1e5) return true;
  return false;
}

bool needs_double_xyz(const Eigen::AlignedBox3d& b) {
  return !b.isEmpty() && (b.min().cwiseAbs().maxCoeff() > 1e5 || b.max().cwiseAbs().maxCoeff() > 1e5);
}

std::vector<OutColumn> standard_columns(const PointCloud& cloud, NumType xyz_type) {
  using S = OutColumn::Src;
  std::vector<OutColumn> cols = {{"x", xyz_type, S::x}, {"y", xyz_type, S::y}, {"z", xyz_type, S::z}};
  if (cloud.has_intensity()) cols.push_back({"intensity", NumType::f32, S::intensity});
  if (cloud.has_ring()) cols.push_back({"ring", NumType::u16, S::ring});
  if (cloud.has_time()) cols.push_back({"time", NumType::f64, S::time});
  if (cloud.has_sweep()) cols.push_back({"sweep", NumType::u32, S::sweep});
  for (size_t k = 0; k < cloud.extra.size(); ++k) {
    const std::string& name = cloud.extra[k].name;
    const std::string key = lower(name);
    if (key == "rgb") cols.push_back({name, NumType::f32, S::extra, static_cast<int>(k), true});
    else if (key == "rgba") cols.push_back({name, NumType::u32, S::extra, static_cast<int>(k), true});
    else cols.push_back({name, NumType::f64, S::extra, static_cast<int>(k)});
  }
  return cols;
}

double column_value(const PointCloud& cloud, const OutColumn& c, size_t i) {
  using S = OutColumn::Src;
  switch (c.src) {
    case S::x: return cloud.xyz[i].x();
    case S::y: return cloud.xyz[i].y();
    case S::z: return cloud.xyz[i].z();
    case S::intensity: return cloud.intensity[i];
    case S::ring: return cloud.ring[i];
    case S::time: return cloud.time[i];
    case S::sweep: return cloud.sweep[i];
    case S::extra: return cloud.extra[c.extra].values[i];
    case S::zero: return 0.0;
  }
  return 0.0;
}

namespace {
template <typename T, typename Src>
void encode_typed(const Src* src, size_t src_stride, size_t n, bool packed, uint8_t* base, size_t stride) {
  for (size_t i = 0; i < n; ++i, src += src_stride, base += stride) {
    T v;
    if (packed) {
      const uint32_t bits = clamp_round<uint32_t>(static_cast<double>(*src));
      std::memcpy(&v, &bits, sizeof(v) < 4 ? sizeof(v) : 4);
    } else if constexpr (std::is_floating_point_v<T>) {
      v = static_cast<T>(*src);
    } else if constexpr (std::is_integral_v<Src> && sizeof(Src) <= sizeof(T) && std::is_unsigned_v<Src>) {
      v = static_cast<T>(*src);
    } else {
      v = clamp_round<T>(static_cast<double>(*src));
    }
    std::memcpy(base, &v, sizeof(T));
  }
}
template <typename Src>
void encode_from(const Src* src, size_t src_stride, size_t n, const OutColumn& c, uint8_t* base, size_t stride) {
  switch (c.type) {
    case NumType::i8: encode_typed<int8_t>(src, src_stride, n, c.packed_bits, base, stride); break;
    case NumType::u8: encode_typed<uint8_t>(src, src_stride, n, c.packed_bits, base, stride); break;
    case NumType::i16: encode_typed<int16_t>(src, src_stride, n, c.packed_bits, base, stride); break;
    case NumType::u16: encode_typed<uint16_t>(src, src_stride, n, c.packed_bits, base, stride); break;
    case NumType::i32: encode_typed<int32_t>(src, src_stride, n, c.packed_bits, base, stride); break;
    case NumType::u32: encode_typed<uint32_t>(src, src_stride, n, c.packed_bits, base, stride); break;
    case NumType::i64: encode_typed<int64_t>(src, src_stride, n, c.packed_bits, base, stride); break;
    case NumType::u64: encode_typed<uint64_t>(src, src_stride, n, c.packed_bits, base, stride); break;
    case NumType::f32: encode_typed<float>(src, src_stride, n, c.packed_bits, base, stride); break;
    case NumType::f64: encode_typed<double>(src, src_stride, n, c.packed_bits, base, stride); break;
  }
}
}  // namespace

void encode_column(const PointCloud& cloud, const OutColumn& c, uint8_t* base, size_t stride) {
  using S = OutColumn::Src;
  const size_t n = cloud.size();
  if (n == 0) return;
  switch (c.src) {
    case S::x: case S::y: case S::z:
      encode_from(cloud.xyz[0].data() + (static_cast<int>(c.src) - static_cast<int>(S::x)), 3, n, c, base, stride);
      break;
    case S::intensity: encode_from(cloud.intensity.data(), 1, n, c, base, stride); break;
    case S::ring: encode_from(cloud.ring.data(), 1, n, c, base, stride); break;
    case S::time: encode_from(cloud.time.data(), 1, n, c, base, stride); break;
    case S::sweep: encode_from(cloud.sweep.data(), 1, n, c, base, stride); break;
    case S::extra: encode_from(cloud.extra[c.extra].values.data(), 1, n, c, base, stride); break;
    case S::zero: for (size_t i = 0; i < n; ++i) std::memset(base + i * stride, 0, size_of(c.type)); break;
  }
}

void append_number(std::string& out, double v, NumType t) {
  char buf[64];
  std::to_chars_result r;
  if (t == NumType::f64) r = std::to_chars(buf, buf + sizeof(buf), v);
  else if (t == NumType::f32) r = std::to_chars(buf, buf + sizeof(buf), static_cast<float>(v));
  else if (t == NumType::i64 || t == NumType::i32 || t == NumType::i16 || t == NumType::i8)
    r = std::to_chars(buf, buf + sizeof(buf), clamp_round<int64_t>(v));
  else r = std::to_chars(buf, buf + sizeof(buf), clamp_round<uint64_t>(v));
  out.append(buf, r.ptr);
}

std::string load_bytes(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path, "is a directory, not a file");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(path, std::string("cannot open: ") + std::strerror(errno));
  std::string bytes;
  if (std::fseek(f, 0, SEEK_END) == 0) {
    const long size = std::ftell(f);
    std::fseek(f, 0, SEEK_SET);
    if (size > 0) bytes.resize(static_cast<size_t>(size));
  }
  const size_t got = bytes.empty() ? 0 : std::fread(bytes.data(), 1, bytes.size(), f);
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad || got != bytes.size()) throw Error(path, "read failed");
  return bytes;
}

bool parse_double(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

void split_ws(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
}

void commit_bytes(const std::string& path, const std::string& bytes) { write_file_atomic(path, bytes); }

}  // namespace io

std::string format_from_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".pcd") return "pcd";
  if (ext == ".ply") return "ply";
  if (ext == ".las") return "las";
  if (ext == ".bin") return "kitti";
  if (ext == ".csv" || ext == ".xyz" || ext == ".txt") return "csv";
  if (ext == ".laz") throw usage_error(path.string(), "compressed LAZ is not supported (use .las)");
  throw usage_error(path.string(), "unknown point-cloud extension '" + ext +
                                       "' (known: .pcd .ply .las .bin .csv .xyz .txt)");
}

PointCloud read_cloud(const std::filesystem::path& path, ReadStats* stats) {
  const std::string format = format_from_extension(path);
  const std::string p = path.string();
  const io::FileBytes file(p);  // pread into a reused per-thread buffer (file_bytes.hpp)
  const std::string_view bytes = file.bytes();
  ReadStats local;
  ReadStats& st = stats ? *stats : local;
  st = ReadStats{};
  st.format = format;
  if (format == "pcd") return io::read_pcd(p, bytes, st);
  if (format == "ply") return io::read_ply(p, bytes, st);
  if (format == "las") return io::read_las(p, bytes, st);
  if (format == "kitti") return io::read_kitti(p, bytes, st);
  return io::read_text_cloud(p, bytes, st);
}

void write_cloud(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options) {
  const std::string format = format_from_extension(path);
  try {
    cloud.check_consistent();
  } catch (const Error& e) {
    throw Error(path.string(), e.reason());
  }
  const std::string p = path.string();
  if (format == "pcd") return io::write_pcd(p, cloud, options);
  if (format == "ply") return io::write_ply(p, ChunkedCloud::borrow(cloud), options);
  if (format == "las") return io::write_las(p, ChunkedCloud::borrow(cloud), options);
  if (format == "kitti") return io::write_kitti(p, cloud, options);
  return io::write_text_cloud(p, cloud, options);
}

void write_cloud(const std::filesystem::path& path, const ChunkedCloud& cloud, const WriteOptions& options) {
  if (cloud.in_memory()) return write_cloud(path, cloud.memory(), options);
  const std::string format = format_from_extension(path);
  if (format == "ply") return io::write_ply(path.string(), cloud, options);
  if (format == "las") return io::write_las(path.string(), cloud, options);
  write_cloud(path, cloud.load(), options);  // the other formats are written from a whole cloud
}

}  // namespace wearmap
