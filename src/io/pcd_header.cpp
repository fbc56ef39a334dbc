// PCD header parsing (PCL's io/pcd_io.cpp behaviour, rewritten from the format description):
// keyword lines up to DATA; counts are validated against each other before any data is touched.
#include <charconv>
#include <limits>
#include <string_view>

#include "format_pcd.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::io {
namespace {

bool parse_size(std::string_view s, size_t& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool printable(std::string_view line) {
  for (unsigned char c : line)
    if (c < 0x20 && c != '\t') return false;
  return true;
}

}  // namespace

PcdHeader parse_pcd_header(const std::string& path, std::string_view bytes) {
  PcdHeader h;
  std::vector<std::string> names;
  std::vector<size_t> sizes;
  std::vector<char> types;
  std::vector<int> counts;
  bool have_width = false, have_height = false, have_points = false;
  size_t pos = 0;
  int line_no = 0;
  std::vector<std::string_view> tok;
  while (pos < bytes.size()) {
    size_t end = bytes.find('\n', pos);
    const bool last = end == std::string::npos;
    if (last) end = bytes.size();
    std::string_view line(bytes.data() + pos, end - pos);
    pos = last ? end : end + 1;
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!printable(line)) throw Error(where, "binary data in the header (not a PCD file?)");
    split_ws(line, tok);
    if (tok.empty() || tok[0].front() == '#') continue;
    const std::string key(tok[0]);
    auto need_sizes = [&](std::vector<size_t>& out) {
      out.clear();
      for (size_t k = 1; k < tok.size(); ++k) {
        size_t v;
        if (!parse_size(tok[k], v)) throw Error(where, key + ": '" + std::string(tok[k]) + "' is not a number");
        out.push_back(v);
      }
    };
    auto single = [&](size_t& out) {
      if (tok.size() != 2 || !parse_size(tok[1], out)) throw Error(where, key + " needs one non-negative integer");
    };
    if (key == "VERSION") {
      h.version = tok.size() > 1 ? std::string(tok[1]) : "";
    } else if (key == "FIELDS" || key == "COLUMNS") {
      names.clear();
      for (size_t k = 1; k < tok.size(); ++k) names.emplace_back(tok[k]);
    } else if (key == "SIZE") {
      need_sizes(sizes);
    } else if (key == "TYPE") {
      types.clear();
      for (size_t k = 1; k < tok.size(); ++k) {
        if (tok[k].size() != 1) throw Error(where, "TYPE '" + std::string(tok[k]) + "' is not one of I U F");
        types.push_back(tok[k][0]);
      }
    } else if (key == "COUNT") {
      std::vector<size_t> c;
      need_sizes(c);
      counts.clear();
      for (size_t v : c) {
        if (v == 0 || v > 1000000) throw Error(where, "COUNT " + std::to_string(v) + " is out of range");
        counts.push_back(static_cast<int>(v));
      }
    } else if (key == "WIDTH") {
      single(h.width);
      have_width = true;
    } else if (key == "HEIGHT") {
      single(h.height);
      have_height = true;
    } else if (key == "POINTS") {
      single(h.points);
      have_points = true;
    } else if (key == "VIEWPOINT") {
      // sensor origin + orientation: wearmap clouds carry their frame in the pose, not the file
    } else if (key == "DATA") {
      if (tok.size() != 2) throw Error(where, "DATA needs one encoding");
      h.data = std::string(tok[1]);
      if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
        throw Error(where, "unknown DATA encoding '" + h.data + "' (ascii, binary, binary_compressed)");
      h.data_offset = pos;
      h.data_line = line_no;
      break;
    } else {
      throw Error(where, "unknown header keyword '" + key + "' (not a PCD file?)");
    }
  }
  if (h.data.empty()) throw Error(path, "no DATA line in the header (truncated, or not a PCD file)");
  const std::string where = path + ":" + std::to_string(h.data_line);
  if (names.empty()) throw Error(where, "header has no FIELDS");
  if (sizes.size() != names.size())
    throw Error(where, "SIZE lists " + std::to_string(sizes.size()) + " values for " + std::to_string(names.size()) + " FIELDS");
  if (types.empty()) types.assign(names.size(), 'F');  // PCD 0.5 and older: floats
  if (types.size() != names.size())
    throw Error(where, "TYPE lists " + std::to_string(types.size()) + " values for " + std::to_string(names.size()) + " FIELDS");
  if (counts.empty()) counts.assign(names.size(), 1);
  if (counts.size() != names.size())
    throw Error(where, "COUNT lists " + std::to_string(counts.size()) + " values for " + std::to_string(names.size()) + " FIELDS");
  for (size_t k = 0; k < names.size(); ++k) {
    PcdField f;
    f.name = names[k];
    if (sizes[k] > 8 || !num_type_from_pcd(types[k], static_cast<int>(sizes[k]), f.type))
      throw Error(where, "field '" + f.name + "' has unsupported TYPE " + std::string(1, types[k]) + " SIZE " + std::to_string(sizes[k]));
    f.count = counts[k];
    f.offset = h.point_size;
    h.point_size += f.bytes();
    h.fields.push_back(f);
  }
  if (!have_height) h.height = 1;
  if (!have_width) h.width = have_points ? h.points / (h.height ? h.height : 1) : 0;
  if (!have_points) h.points = h.width * h.height;
  const bool overflow = h.height != 0 && h.width > std::numeric_limits<size_t>::max() / h.height;
  if (overflow || h.width * h.height != h.points)
    throw Error(where, "POINTS " + std::to_string(h.points) + " differs from WIDTH " + std::to_string(h.width) +
                           " x HEIGHT " + std::to_string(h.height));
  return h;
}

}  // namespace wearmap::io
