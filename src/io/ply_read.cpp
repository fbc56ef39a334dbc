// PLY reader (Paul Bourke's format description): ascii, binary_little_endian and
// binary_big_endian; the 'vertex' element's scalar properties become columns, list properties
// and other elements (face, edge, ...) are skipped by walking their records.
#include <cstring>

#include "format_columns.hpp"
#include "format_readers.hpp"
#include "wearmap/core/error.hpp"

namespace wearmap::io {
namespace {

struct Prop {
  std::string name;
  NumType type = NumType::f32;  // scalar type, or list item type
  bool list = false;
  NumType count_type = NumType::u8;
  size_t offset = 0;  // in the packed scalar record
};
struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Prop> props;
  bool fixed() const {
    for (const auto& p : props) if (p.list) return false;
    return true;
  }
};

bool ply_type(std::string_view s, NumType& t) {
  using N = NumType;
  if (s == "char" || s == "int8") t = N::i8;
  else if (s == "uchar" || s == "uint8") t = N::u8;
  else if (s == "short" || s == "int16") t = N::i16;
  else if (s == "ushort" || s == "uint16") t = N::u16;
  else if (s == "int" || s == "int32") t = N::i32;
  else if (s == "uint" || s == "uint32") t = N::u32;
  else if (s == "float" || s == "float32") t = N::f32;
  else if (s == "double" || s == "float64") t = N::f64;
  else return false;
  return true;
}

// Reads an integer list count of type t at p.
size_t list_count(const uint8_t* p, NumType t, bool swap) {
  SourceColumn c;
  c.type = t;
  c.base = p;
  c.stride = 0;
  c.swap = swap;
  double v;
  decode_column<double>(c, 1, &v);
  return v < 0 ? static_cast<size_t>(-1) : static_cast<size_t>(v);
}

// Token stream over an ascii body, with line numbers for messages.
struct Tokens {
  std::string_view s;
  size_t pos;
  int line;
  bool next(std::string_view& out) {
    while (pos < s.size() && (s[pos] == ' ' || s[pos] == '\t' || s[pos] == '\r' || s[pos] == '\n')) {
      if (s[pos] == '\n') ++line;
      ++pos;
    }
    if (pos >= s.size()) return false;
    const size_t b = pos;
    while (pos < s.size() && s[pos] != ' ' && s[pos] != '\t' && s[pos] != '\r' && s[pos] != '\n') ++pos;
    out = std::string_view(s.data() + b, pos - b);
    return true;
  }
};

}  // namespace

PointCloud read_ply(const std::string& path, std::string_view bytes, ReadStats& stats) {
  if (bytes.compare(0, 4, "ply\n") != 0 && bytes.compare(0, 5, "ply\r\n") != 0)
    throw Error(path + ":1", "does not start with 'ply' (not a PLY file)");
  std::vector<Element> elements;
  std::string format;
  size_t pos = 0, body = std::string::npos;
  int line_no = 0;
  std::vector<std::string_view> tok;
  while (pos < bytes.size()) {
    size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) break;
    std::string_view line(bytes.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no);
    split_ws(line, tok);
    if (tok.size() >= 3 && tok[0] == "comment" && tok[1] == "crs") {  // as wearmap writes it
      std::string_view rest = line.substr(line.find("crs") + 3);
      while (!rest.empty() && (rest.front() == ' ' || rest.front() == '\t')) rest.remove_prefix(1);
      while (!rest.empty() && (rest.back() == '\r' || rest.back() == ' ')) rest.remove_suffix(1);
      stats.crs_wkt = std::string(rest);
      continue;
    }
    if (tok.empty() || tok[0] == "ply" || tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "end_header") { body = pos; break; }
    if (tok[0] == "format") {
      if (tok.size() < 2) throw Error(where, "format line needs an encoding");
      format = std::string(tok[1]);
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        throw Error(where, "unknown PLY format '" + format + "'");
    } else if (tok[0] == "element") {
      Element e;
      double c;
      if (tok.size() != 3 || !parse_double(tok[2], c) || c < 0 || c != static_cast<double>(static_cast<size_t>(c)))
        throw Error(where, "element line needs a name and a count");
      e.name = std::string(tok[1]);
      e.count = static_cast<size_t>(c);
      elements.push_back(std::move(e));
    } else if (tok[0] == "property") {
      if (elements.empty()) throw Error(where, "property before any element");
      Prop p;
      const bool ok = tok.size() == 3   ? ply_type(tok[1], p.type)
                      : tok.size() == 5 ? (tok[1] == "list" && ply_type(tok[2], p.count_type) && ply_type(tok[3], p.type) &&
                                           !is_float(p.count_type))
                                        : false;
      if (!ok) throw Error(where, "unsupported property line '" + std::string(line) + "'");
      p.list = tok.size() == 5;
      p.name = std::string(tok.back());
      elements.back().props.push_back(p);
    } else {
      throw Error(where, "unknown header keyword '" + std::string(tok[0]) + "'");
    }
  }
  if (body == std::string::npos) throw Error(path, "no end_header line (truncated, or not a PLY file)");
  if (format.empty()) throw Error(path, "no format line in the header");
  stats.encoding = format;

  const bool ascii = format == "ascii", swap = format == "binary_big_endian";
  Tokens tokens{bytes, body, line_no + 1};
  size_t at = body;  // binary read position
  const uint8_t* raw = reinterpret_cast<const uint8_t*>(bytes.data());
  auto need = [&](size_t k, const Element& e) {
    if (at + k > bytes.size() || at + k < at)
      throw Error(path + " byte " + std::to_string(bytes.size()), "data ends inside element '" + e.name + "'");
  };
  std::string where_elem;
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex";
    size_t rec = 0;
    std::vector<Prop> props = e.props;
    for (auto& p : props) if (!p.list) { p.offset = rec; rec += size_of(p.type); }
    std::vector<uint8_t> packed;
    const uint8_t* vbase = nullptr;
    size_t stride = rec;
    if (is_vertex) {
      for (const auto& p : props) if (!p.list) stats.fields.push_back({p.name, pcd_type_name(p.type), 1});
    }
    if (e.count > bytes.size() && !e.props.empty())
      throw Error(path, "element '" + e.name + "' count " + std::to_string(e.count) + " exceeds the file size");
    if (!ascii && e.fixed()) {
      if (rec != 0 && e.count > (bytes.size() - at) / rec)
        throw Error(path + " byte " + std::to_string(bytes.size()),
                    "data is truncated: element '" + e.name + "' declares " + std::to_string(e.count) + " records of " +
                        std::to_string(rec) + " bytes, " + std::to_string(bytes.size() - at) + " bytes remain");
      vbase = raw + at;
      at += e.count * rec;
    } else {
      if (is_vertex) packed.resize(e.count * rec);
      for (size_t i = 0; i < e.count; ++i) {
        for (const auto& p : props) {
          if (ascii) {
            std::string_view t;
            if (!tokens.next(t)) throw Error(path + ":" + std::to_string(tokens.line), "data ends inside element '" + e.name + "'");
            const std::string w = path + ":" + std::to_string(tokens.line);
            if (!p.list) {
              uint8_t scratch[8];
              if (!store_text_value(t, p.type, is_vertex ? packed.data() + i * rec + p.offset : scratch))
                throw Error(w, "property '" + p.name + "': '" + std::string(t) + "' is not a valid value");
              continue;
            }
            double c;
            if (!parse_double(t, c) || c < 0) throw Error(w, "list count '" + std::string(t) + "' is not a count");
            for (size_t k = 0; k < static_cast<size_t>(c); ++k)
              if (!tokens.next(t)) throw Error(w, "data ends inside a list of element '" + e.name + "'");
          } else if (!p.list) {
            need(size_of(p.type), e);
            if (is_vertex) std::memcpy(packed.data() + i * rec + p.offset, raw + at, size_of(p.type));
            at += size_of(p.type);
          } else {
            need(size_of(p.count_type), e);
            const size_t c = list_count(raw + at, p.count_type, swap);
            at += size_of(p.count_type);
            if (c > bytes.size()) throw Error(path + " byte " + std::to_string(at), "list count " + std::to_string(c) + " is corrupt");
            need(c * size_of(p.type), e);
            at += c * size_of(p.type);
          }
        }
      }
      vbase = packed.data();
    }
    if (!is_vertex) continue;
    // Text values were stored natively; binary big-endian ones keep their byte order until decoded.
    std::vector<SourceColumn> cols;
    for (const auto& p : props) {
      if (p.list) continue;
      SourceColumn c;
      c.name = p.name;
      c.type = p.type;
      c.base = vbase + p.offset;
      c.stride = stride;
      c.swap = swap && !ascii;
      cols.push_back(c);
    }
    stats.points_in_file = e.count;
    stats.width = e.count;
    return assemble_cloud(cols, e.count, path, &stats.dropped_nonfinite);
  }
  throw Error(path, "no 'vertex' element");
}

}  // namespace wearmap::io
