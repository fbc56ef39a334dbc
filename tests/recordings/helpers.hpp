#pragma once
// Test helpers for recordings: temp dirs, a tiny independent pcap writer (Ethernet / IPv4 / UDP)
// and a VLP-16 packet builder, so tests craft inputs with known contents.
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "wearmap/io/recording.hpp"

namespace rectest {
namespace fs = std::filesystem;

// Every sweep of a stream, in order.
inline std::vector<wearmap::Sweep> read_all(wearmap::SweepStream& s) {
  std::vector<wearmap::Sweep> out;
  wearmap::Sweep sw;
  while (s.next(sw)) out.push_back(std::move(sw));
  return out;
}

inline fs::path shared_pcap() { return fs::path(WEARMAP_SHARED_DATA) / "vlp16-indoor-static" / "vlp16-50frames.pcap"; }

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    static int counter = 0;
    path = fs::temp_directory_path() /
           ("wearmap-rec-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

inline void put16le(std::vector<uint8_t>& b, size_t at, uint16_t v) {
  b[at] = static_cast<uint8_t>(v);
  b[at + 1] = static_cast<uint8_t>(v >> 8);
}
inline void put32le(std::vector<uint8_t>& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(v >> (8 * i));
}

// A VLP-16 data packet: blocks[b] azimuth, returns [b][channel] = (distance raw, reflectivity).
struct PacketSpec {
  std::array<uint16_t, 12> azimuth{};
  std::array<std::array<std::pair<uint16_t, uint8_t>, 32>, 12> ret{};
  uint32_t toh_us = 0;
  uint8_t mode = 0x37, product = 0x22;
};

inline std::vector<uint8_t> build_packet(const PacketSpec& s) {
  std::vector<uint8_t> p(1206, 0);
  for (int b = 0; b < 12; ++b) {
    p[b * 100] = 0xFF;
    p[b * 100 + 1] = 0xEE;
    put16le(p, b * 100 + 2, s.azimuth[b]);
    for (int c = 0; c < 32; ++c) {
      put16le(p, b * 100 + 4 + 3 * c, s.ret[b][c].first);
      p[b * 100 + 6 + 3 * c] = s.ret[b][c].second;
    }
  }
  put32le(p, 1200, s.toh_us);
  p[1204] = s.mode;
  p[1205] = s.product;
  return p;
}

// Classic little-endian pcap (magic a1b2c3d4, microseconds), link type Ethernet.
class PcapWriter {
 public:
  explicit PcapWriter(const fs::path& path) : out_(path, std::ios::binary) {
    std::vector<uint8_t> h(24, 0);
    put32le(h, 0, 0xa1b2c3d4);
    put16le(h, 4, 2);
    put16le(h, 6, 4);
    put32le(h, 16, 65535);
    put32le(h, 20, 1);
    write(h);
  }
  void udp(const std::vector<uint8_t>& payload, uint16_t dst_port, double time, size_t cut_to = SIZE_MAX) {
    std::vector<uint8_t> f(14 + 20 + 8 + payload.size(), 0);
    f[12] = 0x08;  // IPv4
    f[14] = 0x45;
    const size_t ip_len = 20 + 8 + payload.size();
    f[16] = static_cast<uint8_t>(ip_len >> 8);
    f[17] = static_cast<uint8_t>(ip_len);
    f[22] = 64;
    f[23] = 17;  // UDP
    const size_t u = 34;
    f[u] = f[u + 2] = static_cast<uint8_t>(dst_port >> 8);
    f[u + 1] = f[u + 3] = static_cast<uint8_t>(dst_port);
    f[u + 4] = static_cast<uint8_t>((8 + payload.size()) >> 8);
    f[u + 5] = static_cast<uint8_t>(8 + payload.size());
    std::memcpy(f.data() + 42, payload.data(), payload.size());
    record(f, time, cut_to);
  }
  void raw(const std::vector<uint8_t>& frame, double time) { record(frame, time, SIZE_MAX); }

 private:
  void record(const std::vector<uint8_t>& frame, double time, size_t cut_to) {
    std::vector<uint8_t> h(16, 0);
    const auto sec = static_cast<uint32_t>(time);
    put32le(h, 0, sec);
    put32le(h, 4, static_cast<uint32_t>((time - sec) * 1e6 + 0.5));
    const size_t caplen = std::min(frame.size(), cut_to);
    put32le(h, 8, static_cast<uint32_t>(caplen));
    put32le(h, 12, static_cast<uint32_t>(frame.size()));
    write(h);
    out_.write(reinterpret_cast<const char*>(frame.data()), static_cast<std::streamsize>(caplen));
  }
  void write(const std::vector<uint8_t>& b) { out_.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size())); }
  std::ofstream out_;
};

inline std::vector<uint8_t> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
inline void write_bytes(const fs::path& p, const std::vector<uint8_t>& b, size_t n) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(std::min(n, b.size())));
}

}  // namespace rectest
