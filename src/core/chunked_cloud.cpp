#include "wearmap/core/chunked_cloud.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include "wearmap/core/error.hpp"

namespace wearmap {
namespace {

// One point on disk, 40 bytes.
struct Record {
  double x, y, z, time;
  float intensity;
  uint32_t sweep;
};
static_assert(sizeof(Record) == 40);

std::string errno_text() { return std::strerror(errno); }

}  // namespace

int open_unnamed_file(const std::filesystem::path& dir) {
  std::string name = (dir / "wearmap-spill-XXXXXX").string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw Error(dir.string(), "cannot create a temporary file for the map: " + errno_text());
  ::unlink(name.c_str());  // nameless from here on: freed when the descriptor is closed
  return fd;
}

void write_all(int fd, const void* data, size_t n, const std::string& where) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw Error(where, "cannot write the map's temporary file: " + errno_text());
    p += w, n -= static_cast<size_t>(w);
  }
}

void read_all_at(int fd, void* data, size_t n, size_t offset, const std::string& where) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::pread(fd, p, n, static_cast<off_t>(offset));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw Error(where, "cannot read the map's temporary file: " + errno_text());
    if (r == 0) throw Error(where, "the map's temporary file ended early");
    p += r, n -= static_cast<size_t>(r), offset += static_cast<size_t>(r);
  }
}

struct ChunkedCloud::Storage {
  // In memory: `owned`, or a borrowed cloud.
  PointCloud owned;
  const PointCloud* cloud = nullptr;
  // On disk.
  int fd = -1;
  std::string where;  // the folder, for messages
  size_t count = 0, chunk_points = size_t{1} << 18;
  bool intensity = false;
  Eigen::AlignedBox3d box;
  ~Storage() {
    if (fd >= 0) ::close(fd);
  }
};

ChunkedCloud::ChunkedCloud() : ChunkedCloud(PointCloud{}) {}

ChunkedCloud::ChunkedCloud(PointCloud cloud) {
  auto s = std::make_shared<Storage>();
  s->owned = std::move(cloud);
  s->cloud = &s->owned;
  s_ = std::move(s);
}

ChunkedCloud ChunkedCloud::borrow(const PointCloud& cloud) {
  auto s = std::make_shared<Storage>();
  s->cloud = &cloud;
  return ChunkedCloud(std::shared_ptr<const Storage>(std::move(s)));
}

size_t ChunkedCloud::size() const { return s_->cloud ? s_->cloud->size() : s_->count; }
bool ChunkedCloud::in_memory() const { return s_->cloud != nullptr; }

const PointCloud& ChunkedCloud::memory() const {
  if (!s_->cloud) throw std::logic_error("ChunkedCloud::memory: the cloud is on disk");
  return *s_->cloud;
}

Eigen::AlignedBox3d ChunkedCloud::bounds() const {
  if (!s_->cloud) return s_->box;
  Eigen::AlignedBox3d box;
  for (const auto& p : s_->cloud->xyz) box.extend(p);
  return box;
}

PointCloud ChunkedCloud::prototype() const {
  PointCloud p;
  p.xyz.assign(1, Eigen::Vector3d::Zero());
  if (s_->cloud) {
    const PointCloud& c = *s_->cloud;
    if (c.has_intensity()) p.intensity.assign(1, 0.0f);
    if (c.has_ring()) p.ring.assign(1, 0);
    if (c.has_time()) p.time.assign(1, 0.0);
    if (c.has_sweep()) p.sweep.assign(1, 0);
    for (const auto& e : c.extra) p.extra.push_back({e.name, {0.0}});
  } else {
    if (s_->intensity) p.intensity.assign(1, 0.0f);
    p.time.assign(1, 0.0);
    p.sweep.assign(1, 0);
  }
  return p;
}

void ChunkedCloud::for_each_chunk(const std::function<void(const PointCloud&)>& f, size_t max_points) const {
  if (s_->cloud) {
    if (!s_->cloud->empty()) f(*s_->cloud);
    return;
  }
  const Storage& s = *s_;
  if (max_points == 0) max_points = std::max<size_t>(s.chunk_points, 1);
  std::vector<Record> buf(std::min(max_points, s.count));
  PointCloud chunk;
  for (size_t b = 0; b < s.count; b += max_points) {
    const size_t n = std::min(max_points, s.count - b);
    read_all_at(s.fd, buf.data(), n * sizeof(Record), b * sizeof(Record), s.where);
    chunk.xyz.resize(n);
    chunk.time.resize(n);
    chunk.sweep.resize(n);
    chunk.intensity.resize(s.intensity ? n : 0);
    for (size_t i = 0; i < n; ++i) {
      const Record& r = buf[i];
      chunk.xyz[i] = Eigen::Vector3d(r.x, r.y, r.z);
      chunk.time[i] = r.time;
      chunk.sweep[i] = r.sweep;
      if (s.intensity) chunk.intensity[i] = r.intensity;
    }
    f(chunk);
  }
}

PointCloud ChunkedCloud::load() const {
  if (s_->cloud) return *s_->cloud;
  PointCloud out;
  out.reserve(size());
  for_each_chunk([&out](const PointCloud& c) { out.append(c); });
  return out;
}

struct ChunkedCloud::Writer::State {
  std::shared_ptr<Storage> storage = std::make_shared<Storage>();
  std::vector<Record> buf;
};

ChunkedCloud::Writer::Writer(const std::filesystem::path& dir, bool with_intensity) : s_(std::make_unique<State>()) {
  Storage& st = *s_->storage;
  st.where = dir.string();
  st.intensity = with_intensity;
  st.fd = open_unnamed_file(dir);
  s_->buf.reserve(size_t{1} << 15);
}

ChunkedCloud::Writer::~Writer() = default;

void ChunkedCloud::Writer::append(const PointCloud& c) {
  Storage& st = *s_->storage;
  std::vector<Record>& buf = s_->buf;
  for (size_t i = 0; i < c.size(); ++i) {
    buf.push_back({c.xyz[i].x(), c.xyz[i].y(), c.xyz[i].z(), c.has_time() ? c.time[i] : 0.0,
                   c.has_intensity() ? c.intensity[i] : 0.0f, c.has_sweep() ? c.sweep[i] : 0u});
    st.box.extend(c.xyz[i]);
    if (buf.size() == buf.capacity()) write_all(st.fd, buf.data(), buf.size() * sizeof(Record), st.where), buf.clear();
  }
  st.count += c.size();
}

void ChunkedCloud::Writer::chunk_points(size_t n) { s_->storage->chunk_points = n; }

ChunkedCloud ChunkedCloud::Writer::finish() {
  Storage& st = *s_->storage;
  write_all(st.fd, s_->buf.data(), s_->buf.size() * sizeof(Record), st.where);
  s_->buf = {};
  ChunkedCloud out(std::shared_ptr<const Storage>(std::move(s_->storage)));
  s_->storage = std::make_shared<Storage>();
  return out;
}

}  // namespace wearmap
