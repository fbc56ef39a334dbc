#pragma once
// Internal: the PCD header as PCL writes it (VERSION 0.7; 0.5/0.6 headers without TYPE / COUNT /
// WIDTH / HEIGHT / POINTS lines get PCL's defaults).
#include <string>
#include <string_view>
#include <vector>

#include "format_columns.hpp"

namespace wearmap::io {

struct PcdField {
  std::string name;
  NumType type;
  int count = 1;
  size_t offset = 0;  // byte offset inside one (array-of-structures) point
  size_t bytes() const { return static_cast<size_t>(size_of(type)) * count; }
};

struct PcdHeader {
  std::string version;
  std::vector<PcdField> fields;
  size_t width = 0, height = 1, points = 0;
  size_t point_size = 0;
  std::string data;       // ascii | binary | binary_compressed
  size_t data_offset = 0; // first byte after the DATA line
  int data_line = 0;      // 1-based line number of the DATA line
};

// Throws Error(path:line, reason) on anything PCL would not accept.
PcdHeader parse_pcd_header(const std::string& path, std::string_view bytes);

}  // namespace wearmap::io
