#pragma once
// Internal: UDP datagrams of a pcap / pcapng capture through libpcap. Link layers: Ethernet (with
// 802.1Q tags), Linux cooked capture (SLL, SLL2), raw IPv4, BSD loopback. IPv4 only (Velodyne
// sensors send IPv4); fragments and other protocols are reported as non-UDP.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

struct pcap;

namespace wearmap::detail {

struct UdpDatagram {
  const uint8_t* payload = nullptr;
  size_t size = 0;           // payload bytes present in the record
  size_t declared_size = 0;  // payload bytes the UDP header announces
  uint16_t src_port = 0, dst_port = 0;
  double time = 0.0;         // pcap record time, seconds since epoch
  size_t record = 0;         // 0-based record number in the file
};

enum class RecordKind { Udp, NotUdp, Truncated };

class PcapReader {
 public:
  explicit PcapReader(const std::filesystem::path& path);  // throws wearmap::Error naming the file
  ~PcapReader();
  PcapReader(const PcapReader&) = delete;
  PcapReader& operator=(const PcapReader&) = delete;

  // Reads the next record; false at the end of the file. A record cut short (snap length shorter
  // than the packet, or the file ending inside it) is RecordKind::Truncated; after a file that ends
  // inside a record, ended_inside_record() is true and next() returns false.
  bool next(UdpDatagram& out, RecordKind& kind);
  bool ended_inside_record() const { return ended_inside_record_; }
  const std::string& end_message() const { return end_message_; }
  const std::filesystem::path& path() const { return path_; }
  int link_type() const { return link_type_; }

 private:
  RecordKind parse(const uint8_t* data, size_t caplen, size_t len, UdpDatagram& out) const;
  std::filesystem::path path_;
  pcap* handle_ = nullptr;
  int link_type_ = 0;
  size_t record_ = 0;
  bool ended_inside_record_ = false;
  bool done_ = false;
  std::string end_message_;
};

}  // namespace wearmap::detail
