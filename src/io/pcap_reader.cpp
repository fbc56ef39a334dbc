// libpcap behind a small interface: records -> UDP datagrams (Ethernet / SLL / raw IP -> IPv4 -> UDP).
#include "pcap_reader.hpp"

#include <pcap/pcap.h>

#include <algorithm>

#include "wearmap/core/error.hpp"

namespace wearmap::detail {

namespace {
uint16_t be16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }
constexpr uint16_t kEtherIpv4 = 0x0800, kEtherVlan = 0x8100, kEtherQinQ = 0x88a8;

std::string link_name(int dlt) {
  const char* n = pcap_datalink_val_to_name(dlt);
  return n ? n : "DLT " + std::to_string(dlt);
}
}  // namespace

PcapReader::PcapReader(const std::filesystem::path& path) : path_(path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path.string(), "no such file");
  if (std::filesystem::is_directory(path, ec)) throw Error(path.string(), "is a directory, not a pcap file");
  char err[PCAP_ERRBUF_SIZE] = {0};
  handle_ = pcap_open_offline(path.c_str(), err);
  if (!handle_) {
    std::string why = err[0] ? err : "cannot open";
    if (std::filesystem::file_size(path, ec) == 0) why = "empty file (no pcap header)";
    throw Error(path.string(), "not a readable pcap/pcapng capture: " + why);
  }
  link_type_ = pcap_datalink(handle_);
  switch (link_type_) {
    case DLT_EN10MB: case DLT_LINUX_SLL: case DLT_LINUX_SLL2: case DLT_RAW: case DLT_IPV4:
    case DLT_NULL: case DLT_LOOP:
      break;
    default: {
      const std::string name = link_name(link_type_);
      pcap_close(handle_);
      handle_ = nullptr;
      throw Error(path.string(), "unsupported link layer " + name + " (Ethernet, Linux SLL or raw IPv4 expected)");
    }
  }
}

PcapReader::~PcapReader() {
  if (handle_) pcap_close(handle_);
}

bool PcapReader::next(UdpDatagram& out, RecordKind& kind) {
  if (done_) return false;
  pcap_pkthdr* hdr = nullptr;
  const u_char* data = nullptr;
  const int rc = pcap_next_ex(handle_, &hdr, &data);
  if (rc == PCAP_ERROR_BREAK || rc == 0) {  // -2: end of file
    done_ = true;
    return false;
  }
  if (rc == PCAP_ERROR) {
    // libpcap reports a file ending inside a record as "truncated dump file; tried to read N
    // captured bytes, only got M": the records before it are good, so this is a counted skip.
    done_ = true;
    ended_inside_record_ = true;
    end_message_ = pcap_geterr(handle_);
    kind = RecordKind::Truncated;
    out = UdpDatagram{};
    out.record = record_++;
    return true;
  }
  out = UdpDatagram{};
  out.record = record_++;
  out.time = static_cast<double>(hdr->ts.tv_sec) + static_cast<double>(hdr->ts.tv_usec) * 1e-6;
  kind = parse(data, hdr->caplen, hdr->len, out);
  return true;
}

RecordKind PcapReader::parse(const uint8_t* d, size_t caplen, size_t len, UdpDatagram& out) const {
  size_t off = 0;
  uint16_t proto = kEtherIpv4;
  switch (link_type_) {
    case DLT_EN10MB:
      if (caplen < 14) return RecordKind::Truncated;
      proto = be16(d + 12);
      off = 14;
      while ((proto == kEtherVlan || proto == kEtherQinQ) && caplen >= off + 4) {
        proto = be16(d + off + 2);
        off += 4;
      }
      break;
    case DLT_LINUX_SLL:
      if (caplen < 16) return RecordKind::Truncated;
      proto = be16(d + 14);
      off = 16;
      break;
    case DLT_LINUX_SLL2:
      if (caplen < 20) return RecordKind::Truncated;
      proto = be16(d);
      off = 20;
      break;
    case DLT_NULL: case DLT_LOOP:
      if (caplen < 4) return RecordKind::Truncated;
      off = 4;  // address family 2 (AF_INET) in host or network order; the IP version is checked below
      break;
    default:  // raw IP
      break;
  }
  if (proto != kEtherIpv4) return RecordKind::NotUdp;
  if (caplen < off + 20) return caplen < len ? RecordKind::Truncated : RecordKind::NotUdp;
  const uint8_t* ip = d + off;
  if ((ip[0] >> 4) != 4) return RecordKind::NotUdp;
  const size_t ihl = (ip[0] & 15u) * 4u;
  if (ihl < 20 || ip[9] != 17) return RecordKind::NotUdp;  // 17 = UDP
  if ((be16(ip + 6) & 0x3fff) != 0) return RecordKind::NotUdp;  // a fragment (MF set or offset)
  if (caplen < off + ihl + 8) return caplen < len ? RecordKind::Truncated : RecordKind::NotUdp;
  const uint8_t* udp = ip + ihl;
  out.src_port = be16(udp);
  out.dst_port = be16(udp + 2);
  const size_t udp_len = be16(udp + 4);
  if (udp_len < 8) return RecordKind::NotUdp;
  out.declared_size = udp_len - 8;
  out.payload = udp + 8;
  const size_t present = caplen - (off + ihl + 8);
  out.size = std::min(present, out.declared_size);
  if (present < out.declared_size) return RecordKind::Truncated;
  return RecordKind::Udp;
}

}  // namespace wearmap::detail
