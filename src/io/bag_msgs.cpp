// ROS1 serialization of PointCloud2 / Imu (wiki.ros.org/msg, "Serialization"): fields in
// declaration order, little endian, strings and arrays prefixed by a uint32 length.
#include "bag_msgs.hpp"

#include <cstring>

#include "wearmap/core/error.hpp"

namespace wearmap::detail {

namespace {
class Reader {
 public:
  explicit Reader(const std::vector<uint8_t>& b) : b_(b) {}
  template <typename T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string string() {
    const uint32_t n = get<uint32_t>();
    need(n);
    std::string s(reinterpret_cast<const char*>(b_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  // n bytes (a fixed-size uint8[n]) that stay in the buffer.
  const uint8_t* fixed_bytes(size_t n) {
    need(n);
    const uint8_t* p = b_.data() + pos_;
    pos_ += n;
    return p;
  }
  // A uint8[] whose bytes stay in the buffer.
  const uint8_t* bytes(size_t& n) {
    n = get<uint32_t>();
    need(n);
    const uint8_t* p = b_.data() + pos_;
    pos_ += n;
    return p;
  }
  void header(RosHeader& h) {
    h.seq = get<uint32_t>();
    h.sec = get<uint32_t>();
    h.nsec = get<uint32_t>();
    h.frame_id = string();
  }
  void finish(const char* type) const {
    if (pos_ != b_.size())
      throw Error("", std::string(type) + " message has " + std::to_string(b_.size() - pos_) + " trailing bytes");
  }

 private:
  void need(size_t n) const {
    if (n > b_.size() - pos_)
      throw Error("", "message ends at byte " + std::to_string(b_.size()) + ", needs " + std::to_string(pos_ + n));
  }
  const std::vector<uint8_t>& b_;
  size_t pos_ = 0;
};
}  // namespace

void parse_pointcloud2(const std::vector<uint8_t>& bytes, RosHeader& header, Cloud2View& v) {
  Reader r(bytes);
  r.header(header);
  v.height = r.get<uint32_t>();
  v.width = r.get<uint32_t>();
  const uint32_t nfields = r.get<uint32_t>();
  if (nfields > bytes.size()) throw Error("", "PointCloud2 declares " + std::to_string(nfields) + " fields");
  v.fields.clear();
  for (uint32_t i = 0; i < nfields; ++i) {
    Cloud2Field f;
    f.name = r.string();
    f.offset = r.get<uint32_t>();
    f.datatype = r.get<uint8_t>();
    f.count = r.get<uint32_t>();
    v.fields.push_back(std::move(f));
  }
  v.is_bigendian = r.get<uint8_t>() != 0;
  v.point_step = r.get<uint32_t>();
  v.row_step = r.get<uint32_t>();
  v.data = r.bytes(v.size);
  (void)r.get<uint8_t>();  // is_dense: NaN points are dropped either way
  r.finish("PointCloud2");
}

void parse_imu(const std::vector<uint8_t>& bytes, ImuMessage& m) {
  Reader r(bytes);
  r.header(m.header);
  for (int i = 0; i < 4; ++i) m.orientation_xyzw[i] = r.get<double>();
  for (double& c : m.orientation_covariance) c = r.get<double>();
  for (int i = 0; i < 3; ++i) m.angular_velocity[i] = r.get<double>();
  for (double& c : m.angular_velocity_covariance) c = r.get<double>();
  for (int i = 0; i < 3; ++i) m.linear_acceleration[i] = r.get<double>();
  for (double& c : m.linear_acceleration_covariance) c = r.get<double>();
  r.finish("Imu");
}

void parse_velodyne_scan(const std::vector<uint8_t>& bytes, RosHeader& header, std::vector<VelodynePacketRef>& packets) {
  Reader r(bytes);
  r.header(header);
  const uint32_t n = r.get<uint32_t>();
  // Each packet takes 8 + 1206 bytes: a count the message cannot hold is damage, not a reason to allocate.
  if (n > bytes.size() / (8 + kVelodyneScanPacketBytes))
    throw Error("", "VelodyneScan declares " + std::to_string(n) + " packets in " + std::to_string(bytes.size()) + " bytes");
  packets.resize(n);
  for (auto& p : packets) {
    const uint32_t sec = r.get<uint32_t>(), nsec = r.get<uint32_t>();
    p.stamp = sec + nsec * 1e-9;
    p.data = r.fixed_bytes(kVelodyneScanPacketBytes);
  }
  r.finish("VelodyneScan");
}

void parse_tf_message(const std::vector<uint8_t>& bytes, std::vector<TfTransform>& out) {
  Reader r(bytes);
  const uint32_t n = r.get<uint32_t>();
  if (n > bytes.size()) throw Error("", "TFMessage declares " + std::to_string(n) + " transforms");
  for (uint32_t i = 0; i < n; ++i) {
    RosHeader h;
    r.header(h);
    TfTransform t;
    t.parent = h.frame_id;
    t.child = r.string();
    for (int k = 0; k < 3; ++k) t.translation[k] = r.get<double>();
    for (int k = 0; k < 4; ++k) t.rotation_xyzw[k] = r.get<double>();
    out.push_back(std::move(t));
  }
  r.finish("TFMessage");
}

RosHeader parse_header(const std::vector<uint8_t>& bytes) {
  Reader r(bytes);
  RosHeader h;
  r.header(h);
  return h;
}

}  // namespace wearmap::detail
