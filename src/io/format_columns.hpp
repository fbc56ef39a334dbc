#pragma once
// Internal to wearmap_io: the typed columns every binary reader and writer is built from.
//
// A file's field is a strided column of one numeric type (PCD binary: stride = point size;
// binary_compressed: stride = field size, one block per field; PLY: the vertex record; LAS: the
// point record). Readers describe their fields as SourceColumns and call assemble_cloud(); writers
// ask for the cloud's OutColumns and encode each column in one typed loop. The switch on the type
// is taken once per column, never per value, which keeps binary reads near memcpy speed.
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "wearmap/core/point_cloud.hpp"

namespace wearmap::io {

enum class NumType : uint8_t { i8, u8, i16, u16, i32, u32, i64, u64, f32, f64 };

int size_of(NumType t);
bool is_float(NumType t);
// PCD TYPE letter + SIZE ('F', 4) -> f32; false when the pair is not a valid type.
bool num_type_from_pcd(char letter, int size, NumType& out);
std::string pcd_type_name(NumType t);  // "F4", "U2", ...

// One field of a file, as a strided column. value = raw * scale + offset.
struct SourceColumn {
  std::string name;
  NumType type = NumType::f32;
  int count = 1;                 // PCD COUNT; count != 1 fields are skipped
  const uint8_t* base = nullptr; // first value
  size_t stride = 0;             // bytes between consecutive values
  bool swap = false;             // big-endian data
  double scale = 1.0, offset = 0.0;
};

// Maps file fields onto a PointCloud: x y z -> xyz, intensity / scalar_intensity -> intensity,
// ring -> ring, time -> time (seconds), t -> time (integer t is nanoseconds, as Ouster writes it),
// sweep -> sweep, rgb / rgba -> extra holding the packed 32-bit value as an integer, any other
// scalar -> extra. '_' padding and COUNT > 1 fields are skipped. Points with a non-finite
// coordinate are dropped and counted in *dropped. Throws Error(where, ...) when x, y or z is missing.
PointCloud assemble_cloud(const std::vector<SourceColumn>& columns, size_t n, const std::string& where,
                          size_t* dropped);

// What a writer stores: a cloud attribute under a name and a file type.
struct OutColumn {
  enum class Src : uint8_t { x, y, z, intensity, ring, time, sweep, extra, zero };
  std::string name;
  NumType type;
  Src src;
  int extra = -1;          // index into cloud.extra for Src::extra
  bool packed_bits = false; // rgb/rgba: the value is a uint32 bit pattern stored in a 4-byte field
};

// The standard attribute set: x y z (xyz_type), intensity f32, ring u16, time f64, sweep u32,
// extras f64 (rgb / rgba: their 32-bit pattern).
std::vector<OutColumn> standard_columns(const PointCloud& cloud, NumType xyz_type);
// True when any |coordinate| > 1e5 m: float would lose more than ~4 mm there, so write doubles.
bool needs_double_xyz(const PointCloud& cloud);
bool needs_double_xyz(const Eigen::AlignedBox3d& bounds);  // the same from the cloud's bounds
double column_value(const PointCloud& cloud, const OutColumn& c, size_t i);
// Writes column c of all points: value i at base + i * stride (native little-endian).
void encode_column(const PointCloud& cloud, const OutColumn& c, uint8_t* base, size_t stride);
// Shortest round-trip text of a value of type t (floats as float, integers as integers).
void append_number(std::string& out, double v, NumType t);

// Parses a text token and stores it as one value of type t at dst (ascii PCD / PLY); false when
// the token is not a number or does not fit the type.
bool store_text_value(std::string_view tok, NumType t, uint8_t* dst);

// Whole file into memory (fread, no stream copies); throws Error naming the file.
std::string load_bytes(const std::string& path);

// Parses a whole token as a double (accepts nan / inf); false on junk.
bool parse_double(std::string_view s, double& out);
// Splits on spaces / tabs / '\r' (empty tokens dropped).
void split_ws(std::string_view line, std::vector<std::string_view>& out);

template <typename T>
inline T load_raw(const uint8_t* p, bool swap) {
  T v;
  if (!swap) {
    std::memcpy(&v, p, sizeof(T));
  } else {
    uint8_t b[sizeof(T)];
    for (size_t k = 0; k < sizeof(T); ++k) b[k] = p[sizeof(T) - 1 - k];
    std::memcpy(&v, b, sizeof(T));
  }
  return v;
}

// out[i * out_stride] = Out(raw_i * scale + offset) for i < n, one typed loop per column.
template <typename Out>
void decode_column(const SourceColumn& c, size_t n, Out* out, size_t out_stride = 1) {
  auto run = [&](auto tag) {
    using T = decltype(tag);
    const uint8_t* p = c.base;
    if (c.scale == 1.0 && c.offset == 0.0) {
      for (size_t i = 0; i < n; ++i, p += c.stride) out[i * out_stride] = static_cast<Out>(load_raw<T>(p, c.swap));
    } else {
      for (size_t i = 0; i < n; ++i, p += c.stride)
        out[i * out_stride] = static_cast<Out>(static_cast<double>(load_raw<T>(p, c.swap)) * c.scale + c.offset);
    }
  };
  switch (c.type) {
    case NumType::i8: run(int8_t{}); break;
    case NumType::u8: run(uint8_t{}); break;
    case NumType::i16: run(int16_t{}); break;
    case NumType::u16: run(uint16_t{}); break;
    case NumType::i32: run(int32_t{}); break;
    case NumType::u32: run(uint32_t{}); break;
    case NumType::i64: run(int64_t{}); break;
    case NumType::u64: run(uint64_t{}); break;
    case NumType::f32: run(float{}); break;
    case NumType::f64: run(double{}); break;
  }
}

}  // namespace wearmap::io
