// Walks the top-level records of a bag v2.0 file: <header_len><header><data_len><data>, header =
// fields <len>name=value. Chunks (op 0x05) carry "compression" and "size" (uncompressed bytes);
// their data is skipped with a seek, so this reads a few bytes per chunk.
#include "bag_scan.hpp"

#include <cstring>
#include <fstream>
#include <set>
#include <vector>

#include "wearmap/core/error.hpp"

namespace wearmap::detail {

namespace {
bool read_u32(std::ifstream& in, uint32_t& v) {
  unsigned char b[4];
  if (!in.read(reinterpret_cast<char*>(b), 4)) return false;
  v = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<uint32_t>(b[3]) << 24);
  return true;
}
}  // namespace

BagChunkSummary scan_bag_chunks(const std::filesystem::path& bag) {
  std::ifstream in(bag, std::ios::binary);
  if (!in) throw Error(bag.string(), "cannot open");
  std::string magic;
  std::getline(in, magic);
  if (magic.rfind("#ROSBAG V", 0) != 0) throw Error(bag.string(), "not a ROS bag (no '#ROSBAG V' line)");
  BagChunkSummary s;
  s.version = magic.substr(9);
  const uint64_t file_size = std::filesystem::file_size(bag);
  constexpr uint32_t kMaxHeader = 1u << 20;  // headers are small; larger means a damaged file
  // rosbag seeks to the bag header's index_pos and to each chunk info's chunk_pos and trusts what it
  // finds there: they must be record starts (chunks for chunk_pos), or it reads garbage lengths.
  std::set<uint64_t> starts, chunk_starts;
  std::vector<uint64_t> chunk_refs;
  uint64_t index_pos = 0;
  for (;;) {
    uint32_t header_len = 0, data_len = 0;
    const auto pos = static_cast<uint64_t>(in.tellg());
    if (pos >= file_size) break;
    if (!read_u32(in, header_len) || header_len > kMaxHeader) {
      s.complete = false;
      break;
    }
    std::string header(header_len, '\0');
    if (!in.read(header.data(), header_len) || !read_u32(in, data_len)) {
      s.complete = false;
      break;
    }
    uint8_t op = 0;
    std::string compression;
    uint32_t size = 0;
    size_t i = 0;
    for (; i + 4 <= header.size();) {
      uint32_t flen;
      std::memcpy(&flen, header.data() + i, 4);
      i += 4;
      if (flen > header.size() - i) {
        s.headers_ok = false;
        break;
      }
      const std::string field = header.substr(i, flen);
      i += flen;
      const size_t eq = field.find('=');
      if (eq == std::string::npos) continue;
      const std::string name = field.substr(0, eq), value = field.substr(eq + 1);
      if (name == "op" && value.size() == 1) op = static_cast<uint8_t>(value[0]);
      else if (name == "compression") compression = value;
      else if (name == "size" && value.size() == 4) std::memcpy(&size, value.data(), 4);
      else if (name == "index_pos" && value.size() == 8) std::memcpy(&index_pos, value.data(), 8);
      else if (name == "chunk_pos" && value.size() == 8) chunk_refs.push_back(0), std::memcpy(&chunk_refs.back(), value.data(), 8);
    }
    if (i != header.size()) s.headers_ok = false;  // 1-3 stray bytes: the parser reads a length past the end
    starts.insert(pos);
    if (op == 0x05) chunk_starts.insert(pos);
    if (op == 0x05) {
      ++s.chunks[compression.empty() ? "none" : compression];
      s.compressed_bytes += data_len;
      s.uncompressed_bytes += size;
    }
    if (pos + 8 + header_len + static_cast<uint64_t>(data_len) > file_size) {
      s.complete = false;
      break;
    }
    if (op == 0x07 && data_len <= kMaxHeader) {  // connection record: its data is a header too
      std::string data(data_len, '\0');
      in.read(data.data(), data_len);
      size_t j = 0;
      while (j + 4 <= data.size()) {
        uint32_t flen;
        std::memcpy(&flen, data.data() + j, 4);
        j += 4;
        if (flen > data.size() - j) break;
        j += flen;
      }
      if (j != data.size()) s.headers_ok = false;
      continue;
    }
    in.seekg(static_cast<std::streamoff>(data_len), std::ios::cur);
  }
  if (index_pos != 0 && !starts.count(index_pos)) s.headers_ok = false;
  for (uint64_t c : chunk_refs)
    if (!chunk_starts.count(c)) s.headers_ok = false;
  return s;
}

}  // namespace wearmap::detail
